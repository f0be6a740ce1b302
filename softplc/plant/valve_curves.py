"""Spool flow curves for the 3/2-pair valve model run as one 5/3 spool (`valve.flow_curve`,
docs/plant.md "Valve flow curves").

With a curve the pair's two 3/2 valves are one proportional 5/3 spool at the signal
U = centre + u, as the MPYE-5 is: chamber 1 fills and chamber 2 exhausts for U > centre, the
reverse below. Each open path's flow area is its linear law's full opening (gain x (signal_max -
centre)) times the curve's flow share at U. The linear law (the default, `linear`) opens in
proportion to |U - centre| from the centre on; a measured curve has the valve's null region
instead: near the centre the MPYE-5 passes far less than the linear law (0.2 % of its nominal
flow at 0.1 V off centre, not 2 %), which seed 003 calls the valve's "median dead zone" (§5.1).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class FlowCurve:
    """A spool's flow against its signal: `points` (signal V, flow % of the nominal flow), linear
    between points, the signal range and centre it was measured over."""

    signal_min_v: float
    signal_centre_v: float
    signal_max_v: float
    points: tuple[tuple[float, float], ...]
    source: str


#: Festo MPYE-5-...-010-B, catalogue MPYE 2006/03 p. 1.5-5, "flow q at 6 > 5 bar against the setpoint
#: voltage U" in % of the nominal flow (below 5 V 1 -> 2, above 5 V 1 -> 4), read from the catalogue
#: figure's vector paths in Birger90/qelectrotech-eplan sources/simulation/simulationmodel.cpp
#: (`MPYE_Q`); the figure has no points between 5.58 V and 7.0 V (the curve is linear there). Its
#: lowest point, (5.006 V, 0.002 %), is taken as the flow null at the 5 V centre, (5.0 V, 0 %): 6 mV
#: and 0.002 % are the reading's resolution, and a spool at its centre must pass nothing (the
#: model's rest state is a pressure balance with no flow).
FESTO_MPYE_2006 = FlowCurve(
    0.0, 5.0, 10.0,
    ((0.0, 102.904), (0.36, 97.488), (1.056, 86.269), (1.38, 80.66), (1.704, 74.664), (2.005, 68.668),
     (2.317, 62.672), (2.605, 56.482), (2.881, 50.099), (3.157, 43.523), (3.421, 36.946), (3.673, 30.176),
     (4.202, 13.542), (4.285, 10.834), (4.37, 7.933), (4.466, 5.225), (4.49, 4.451), (4.514, 3.484),
     (4.562, 2.71), (4.658, 1.55), (4.754, 0.776), (4.814, 0.486), (4.91, 0.196), (5.0, 0.0),
     (5.21, 0.196), (5.426, 0.583), (5.462, 0.776), (5.486, 0.776), (5.558, 1.55), (5.582, 2.226),
     (6.999, 42.169), (7.107, 45.263), (7.215, 48.165), (7.335, 50.873), (7.551, 56.095), (7.779, 61.318),
     (8.019, 66.347), (8.523, 76.792), (9.075, 87.236), (9.364, 92.265), (9.676, 97.488), (10.0, 102.904)),
    "Festo catalogue MPYE 2006/03 p. 1.5-5, via qelectrotech-eplan simulationmodel.cpp MPYE_Q",
)

#: valve.flow_curve's words: None is the linear law; the others' index in the kernel is their order here
FLOW_CURVES: dict[str, FlowCurve | None] = {"linear": None, "festo_mpye_2006": FESTO_MPYE_2006}
