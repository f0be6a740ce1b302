"""Two 3/2 fill solenoid valves and one PWM-driven 2/2 exhaust solenoid valve (seed 001, Table 1).

The layout of Thomas, Maul and Jayawiyanto (2005), Fig 1: each chamber has its own pressure
regulator behind a 3/2 fill valve. An energised fill valve connects its chamber to the regulator;
a released one connects it to a common exhaust line, which the exhaust valve opens to atmosphere.
Table 1's strategy: extend = blind fill on, rod fill off, exhaust on PWM; retract = the mirror;
stop = both fills on, exhaust off (each chamber held at its regulator pressure: the force balance
the regulators are set for, and the stiffness of eq 10).

Each valve is one part with three states (`vectors.SOL_*`, valve j): its coil current i, its
armature a (pulled in or released) and its flow opening y, driven by the coil command c (0/1):

- the current follows the coil's L/R lag, di/dt = (c - i)/tau_coil, advanced exactly;
- the armature pulls in when i reaches `pull_in` and drops out when i falls to `drop_out`
  (< pull_in: the magnetic hysteresis of a real solenoid);
- the opening follows the armature with the travel lag, dy/dt = (a - y)/tau_travel.

So a pulse shorter than the pull-in time tau_coil*ln(1/(1 - pull_in)) never opens the valve: seed
001's "no air flow when the duty cycle fell below 25 % at 50 Hz" is a 5 ms pull-in time
(docs/plant.md, plant/seed001_rig.yaml). A short off-time inside a long pulse train does not
release the armature (the current stays above drop-out), so the flow rises smoothly to the full
opening at 100 % duty.

Flows (seed 002 eqs 1-6's compressible orifice, `valve_pair.orifice_mass_flow`, here with a fixed
effective area): a fill valve passes A_fill*y between regulator and chamber, in either direction
(relieving regulators); a chamber whose fill valve is released vents through the fill valve's
exhaust port and the exhaust valve in series, A_vent = series(A_fill*(1 - y_fill), A_exh*y_exh),
series(a, b) = a*b/sqrt(a^2 + b^2) (two orifices with no volume between them). The exhaust line
is shared; with both fills released at once each chamber is taken to vent on its own (Table 1
never does that).
"""

from __future__ import annotations

import math

from softplc.core.numeric import jitable
from softplc.plant.valve_pair import orifice_mass_flow
from softplc.plant.vectors import (
    FLOW_FACTOR,
    P_ATM,
    SCFM_PER_MASS,
    SOL_ARMATURE,
    SOL_COIL,
    SOL_CURRENT,
    SOL_DROP_OUT,
    SOL_EXHAUST,
    SOL_EXHAUST_AREA,
    SOL_FILL_AREA,
    SOL_FILL_BLIND,
    SOL_FILL_ROD,
    SOL_OPEN,
    SOL_PULL_IN,
    SOL_REG_BLIND,
    SOL_REG_ROD,
    SOL_TAU_COIL,
    SOL_TAU_TRAVEL,
)


@jitable
def series_area(a: float, b: float) -> float:
    """The effective area of two orifices in series with no volume between them."""
    if a <= 0.0 or b <= 0.0:
        return 0.0
    return a * b / math.sqrt(a * a + b * b)


@jitable
def signed_orifice_flow(p_from: float, p_to: float, area_in2: float, p) -> float:
    """Mass flow from p_from to p_to (negative when it runs the other way)."""
    if p_from >= p_to:
        return orifice_mass_flow(p_from, p_to, area_in2, p)
    return -orifice_mass_flow(p_to, p_from, area_in2, p)


@jitable
def chamber_flow(p_chamber: float, p_regulator: float, y_fill: float, y_exhaust: float, p) -> float:
    """Mass flow into one chamber: from its regulator through the fill valve, out through the
    fill valve's exhaust port and the exhaust valve in series."""
    a_fill = p[SOL_FILL_AREA]
    m = signed_orifice_flow(p_regulator, p_chamber, a_fill * y_fill, p)
    vent = series_area(a_fill * (1.0 - y_fill), p[SOL_EXHAUST_AREA] * y_exhaust)
    return m - signed_orifice_flow(p_chamber, p[P_ATM], vent, p)


@jitable
def solenoid_flows_scfm(p1: float, p2: float, state, p) -> tuple:
    """(Q1, Q2): flows into chambers 1 and 2 (SCFM, flow factor applied) at the valves' openings."""
    y_exh = state[SOL_OPEN + SOL_EXHAUST]
    m1 = chamber_flow(p1, p[SOL_REG_BLIND], state[SOL_OPEN + SOL_FILL_BLIND], y_exh, p)
    m2 = chamber_flow(p2, p[SOL_REG_ROD], state[SOL_OPEN + SOL_FILL_ROD], y_exh, p)
    scale = p[SCFM_PER_MASS] * p[FLOW_FACTOR]
    return m1 * scale, m2 * scale


@jitable
def solenoid_advance(state, p, h_s: float) -> None:
    """Advance the three valves' current, armature and opening by h_s under their coil commands."""
    k_coil = 1.0 - math.exp(-h_s / p[SOL_TAU_COIL])
    k_travel = 1.0 - math.exp(-h_s / p[SOL_TAU_TRAVEL])
    for j in range(3):
        i = state[SOL_CURRENT + j]
        i += (state[SOL_COIL + j] - i) * k_coil
        state[SOL_CURRENT + j] = i
        if i >= p[SOL_PULL_IN]:
            state[SOL_ARMATURE + j] = 1.0
        elif i <= p[SOL_DROP_OUT]:
            state[SOL_ARMATURE + j] = 0.0
        y = state[SOL_OPEN + j]
        state[SOL_OPEN + j] = y + (state[SOL_ARMATURE + j] - y) * k_travel


def solenoid_rest(state, fill_blind: float, fill_rod: float, exhaust: float) -> None:
    """Every valve settled under the given coil commands (current, armature, opening = command)."""
    for j, c in ((SOL_FILL_BLIND, fill_blind), (SOL_FILL_ROD, fill_rod), (SOL_EXHAUST, exhaust)):
        state[SOL_COIL + j] = state[SOL_CURRENT + j] = state[SOL_ARMATURE + j] = state[SOL_OPEN + j] = c
