"""`PWMOutput`: a digital output module with per-point pulse-width modulation (1756-OB16IEF style).

Modelled on the ControlLogix 1756-OB16IEF (1756-UM058, Appendix B): each point `PtN` has the
output points

- `PWM1.PtN.Data` (BOOL): the point is on; with PWM enabled the output then follows the pulse
  train, and a 0 -> 1 transition starts a new cycle with a rising edge;
- `PWM1.PtN.PWMCycleTime` (REAL, s): the cycle, 0.001..3600 s;
- `PWM1.PtN.PWMOnTime` (REAL): the pulse, in s, or in % of the cycle when the point is configured
  `on_time_in_percent` (the module's PWMOnTimeInPercent);

and the input point `PWM1.PtN.Output` (BOOL): the physical output state, as the module's input
`Pt[x].Data` reports it. PWM is a per-point configuration (`pwm_enable`, PWMEnable); a point
without it is a plain digital output. A cycle latches its cycle and on time when it starts, so a
new value takes effect at the next cycle, as on the real module. Out-of-range values are clamped
to the module's ranges (cycle 1 ms..3600 s, on time 0..cycle); a non-finite cycle is the shortest, a
non-finite on time no pulse at all. Not modelled: PWMMinimumOnTime,
PWMExtendCycle, PWMCycleLimit and output staggering.

Timing is exact in simulated nanoseconds: `advance(t)` walks every edge up to t and hands it to
the point's listeners (`listen`), e.g. a rig module whose valve coil the point drives; a listener
that is advanced first calls `advance` itself, so the order of the modules does not matter. A
fieldbus map sees `Output` only at its exchanges; for hardware-in-the-loop, map `Data`,
`PWMCycleTime` and `PWMOnTime` to a remote module with PWM of its own instead.
"""

from __future__ import annotations

from collections.abc import Callable
import math
from dataclasses import dataclass, field

from softplc.core.io_image import IOImage
from softplc.core.module import Module
from softplc.core.system_objects import SystemObjects

CYCLE_RANGE_S = (0.001, 3600.0)  # the 1756-OB16IEF's PWMCycleTime range
MAX_POINTS = 16

Listener = Callable[[int, bool], None]  # (t_ns, level)


@dataclass
class PWMPoint:
    """One output point: its configuration, its I/O image slots and the state of its pulse train."""

    name: str  # "Pt0"
    pwm_enable: bool = False
    on_time_in_percent: bool = False
    data: int = -1  # I/O image indices (set by `attach`)
    cycle: int = -1
    on: int = -1
    output: int = -1
    level: bool = False  # the physical output now
    start_ns: int | None = None  # start of the current cycle (None: not pulsing)
    cycle_ns: int = 0  # the current cycle's latched cycle and on time
    on_ns: int = 0
    listeners: list[Listener] = field(default_factory=list)

    def latch(self, values: list) -> None:
        lo, hi = CYCLE_RANGE_S
        cycle, on = float(values[self.cycle]), float(values[self.on])
        cycle_s = min(max(cycle, lo), hi) if math.isfinite(cycle) else lo  # NaN/inf: the shortest cycle ...
        if not math.isfinite(on):
            on = 0.0  # ... and no pulse: a value a program computed badly switches nothing on
        on_s = cycle_s * on / 100.0 if self.on_time_in_percent else on
        self.cycle_ns = round(cycle_s * 1e9)
        self.on_ns = min(max(round(on_s * 1e9), 0), self.cycle_ns)

    def set_level(self, t_ns: int, level: bool) -> None:
        if level != self.level:
            self.level = level
            for listen in self.listeners:
                listen(t_ns, level)

    def run(self, t_from: int, t_to: int, values: list) -> None:
        """Every edge in [t_from, t_to]; the image's Data/cycle/on are those written at t_from."""
        if not values[self.data]:
            self.start_ns = None
            self.set_level(t_from, False)
            return
        if not self.pwm_enable:
            self.set_level(t_from, True)
            return
        if self.start_ns is None:  # Data's rising edge: a cycle starts now
            self.start_ns = t_from
            self.latch(values)
        t = t_from
        while True:
            cycle_end = self.start_ns + self.cycle_ns
            on_end = min(self.start_ns + self.on_ns, cycle_end)
            self.set_level(t, t < on_end)
            t = on_end if t < on_end else cycle_end
            if t > t_to:
                return
            if t == cycle_end:  # the next cycle latches the values written by now
                self.start_ns = cycle_end
                self.latch(values)


class PWMOutput(Module):
    """A PWM-capable digital output module (module doc); `points` are its `PWMPoint`s."""

    def __init__(self, name: str, points: list[PWMPoint]):
        super().__init__()
        self.name = name
        self.points = {p.name.casefold(): p for p in points}
        self._image: IOImage | None = None

    def point(self, name: str) -> PWMPoint | None:
        return self.points.get(name.casefold())

    def listen(self, point: str, listener: Listener) -> None:
        """Call `listener(t_ns, level)` at every change of `point`'s output."""
        self.points[point.casefold()].listeners.append(listener)

    def attach(self, image: IOImage, objects: SystemObjects) -> None:
        self._image = image
        for p in self.points.values():
            unit = "% of the cycle" if p.on_time_in_percent else "s"
            p.data = image.add(self.name, f"{p.name}.Data", "output", "BOOL",
                               description="point on (PWM: pulse train while on)").index
            p.cycle = image.add(self.name, f"{p.name}.PWMCycleTime", "output", "REAL", safe_value=0.02,
                                description="PWM cycle, s").index
            p.on = image.add(self.name, f"{p.name}.PWMOnTime", "output", "REAL",
                             description=f"PWM on time, {unit}").index
            p.output = image.add(self.name, f"{p.name}.Output", "input", "BOOL",
                                 description="the physical output state").index

    def reset(self, t_ns: int = 0) -> None:
        super().reset(t_ns)
        for p in self.points.values():
            p.level, p.start_ns = False, None
        self._publish()

    def advance(self, t_ns: int) -> None:
        if t_ns < self.t_ns or self._image is None:
            return
        values = self._image.values
        for p in self.points.values():
            p.run(self.t_ns, t_ns, values)
        self.t_ns = t_ns
        self._publish()

    def _publish(self) -> None:
        if self._image is not None:
            for p in self.points.values():
                self._image.values[p.output] = 1 if p.level else 0
