"""`SolenoidRig`: a cylinder on solenoid valves, as a module on the I/O image (seed 001's rig).

The plant (`plant.model.PneumaticPlant` on a plant file with valve model solenoid_fill_exhaust)
has three valve coils, each wired to a point of a `PWMOutput` module (`coils`: fill_blind,
fill_rod, exhaust). Every edge of those points reaches the coil at its instant, rounded up to the
plant's step (50 µs: a 50 Hz duty cycle resolves to 0.25 %). The position comes back through the
plant file's potentiometer (`plant.potentiometer`). Input points, for tags that alias them:

- `<rig>.Position` (DINT): the A/D counts of the latest conversion;
- `<rig>.x` (in), `<rig>.dx` (in/s), `<rig>.P1`, `<rig>.P2` (psia): the plant's true state at
  that conversion, for trends and tests (a real rig would need more sensors for them).

A plant that blows up numerically raises `ModuleFault` once (a major fault; the outputs go safe,
all coils off) and stays frozen at its last finite state. With `record=True` every conversion is
kept in `trace` (rows `TRACE_COLUMNS`), for experiments.
"""

from __future__ import annotations

from functools import partial

from softplc.core.io_image import IOImage
from softplc.core.module import Module, ModuleFault
from softplc.core.system_objects import SystemObjects
from softplc.plant.model import PlantFault, PneumaticPlant
from softplc.plant.params import PlantParams
from softplc.plant.potentiometer import Potentiometer
from softplc.rig.pwm import PWMOutput

COIL_ROLES = ("fill_blind", "fill_rod", "exhaust")  # the order of `PneumaticPlant.set_coils`
TRACE_COLUMNS = ("t", "x", "dx", "P1", "P2", "counts", "fill_blind", "fill_rod", "exhaust",
                 "exhaust_open")
_POINTS = (("Position", "DINT", "A/D counts of the potentiometer"), ("x", "REAL", "rod extension, in"),
           ("dx", "REAL", "rod velocity, in/s"), ("P1", "REAL", "blind-end pressure, psia"),
           ("P2", "REAL", "rod-end pressure, psia"))


class SolenoidRig(Module):
    """Seed 001's cylinder, solenoid valves and potentiometer (module doc)."""

    def __init__(self, name: str, params: PlantParams, coils: dict[str, tuple[PWMOutput, str]], *,
                 x0_in: float = 0.0, use_numba: bool | None = None, record: bool = False):
        super().__init__()
        if params.valve_model != "solenoid_fill_exhaust":
            raise ValueError(f"a solenoid rig needs valve model solenoid_fill_exhaust, not {params.valve_model}")
        self.name = name
        self.x0_in = x0_in
        self.plant = PneumaticPlant(params, x0_in=x0_in, use_numba=use_numba)
        self.sensor = Potentiometer(params)
        self.dt_ns = round(params.dt_s * 1e9)
        if self.sensor.sample_ns % self.dt_ns:
            raise ValueError("the potentiometer's sample period must be a whole number of plant steps")
        self.period_ns = self.sensor.sample_ns
        self._sources: list[PWMOutput] = []
        for j, role in enumerate(COIL_ROLES):
            module, point = coils[role]
            module.listen(point, partial(self._edge, j))
            if module not in self._sources:
                self._sources.append(module)
        self.record = record
        self.trace: list[tuple] = []
        self._edges: list[tuple[int, int, int, bool]] = []  # (t_ns, arrival, coil, level)
        self._levels = [False, False, False]
        self._n = 0  # plant steps done
        self._reading: tuple = (0, 0.0, 0.0, 0.0, 0.0)
        self._image: IOImage | None = None
        self._points: list[int] = []
        self.fault: str | None = None

    def _edge(self, coil: int, t_ns: int, level: bool) -> None:
        self._edges.append((t_ns, len(self._edges), coil, level))

    def attach(self, image: IOImage, objects: SystemObjects) -> None:
        self._image = image
        self._points = [image.add(self.name, name, "input", kind, description=text).index
                        for name, kind, text in _POINTS]

    def reset(self, t_ns: int = 0) -> None:
        super().reset(t_ns)
        self.plant.reset(self.x0_in)
        self._edges.clear()
        self._levels = [False, False, False]
        self.plant.set_coils(*self._levels)
        self._n = t_ns // self.dt_ns
        self.fault = None
        self.trace.clear()
        self._sample(self._n * self.dt_ns)
        self._publish()

    def advance(self, t_ns: int) -> None:
        for source in self._sources:
            source.advance(t_ns)
        if t_ns <= self.t_ns:
            return
        last_sample = self.sensor.last_sample_ns(t_ns)
        edges, self._edges = sorted(self._edges), []
        try:
            for te, _, coil, level in edges:
                self._step_to(-(-te // self.dt_ns), last_sample)
                self._levels[coil] = level
                self.plant.set_coils(*self._levels)
            self._step_to(t_ns // self.dt_ns, last_sample)
        except PlantFault as exc:
            if self.fault is None:
                self.fault = str(exc)
                self.t_ns = t_ns
                raise ModuleFault(self.fault) from None
        self.t_ns = t_ns
        self._publish()

    def _step_to(self, n_target: int, last_sample_ns: int) -> None:
        """Step the plant to step n_target, stopping at each conversion when recording (else only
        at the last one before the advance's end, the reading it publishes)."""
        if self.fault is not None:
            return
        per = self.sensor.sample_ns // self.dt_ns
        while self._n < n_target:
            if self.record:
                stop = min(n_target, (self._n // per + 1) * per)
            else:
                n_last = last_sample_ns // self.dt_ns
                stop = n_last if self._n < n_last <= n_target else n_target
            self.plant.advance(0.0, stop - self._n)
            self._n = stop
            if stop % per == 0:
                self._sample(stop * self.dt_ns)

    def _sample(self, t_ns: int) -> None:
        p = self.plant
        counts = self.sensor.counts(p.x_in, t_ns)
        self._reading = (counts, p.x_in, p.dx_in_s, p.p1_psia, p.p2_psia)
        if self.record:
            self.trace.append((t_ns / 1e9, p.x_in, p.dx_in_s, p.p1_psia, p.p2_psia, counts,
                               *(float(c) for c in self._levels), p.valve_openings[2]))

    def summary(self) -> str:
        p = self.plant
        return (f"{self.name}: rod at {p.x_in * 25.4:.3f} mm (the potentiometer reads {self._reading[0]} counts, "
                f"{self._reading[0] * self.sensor.in_per_count * 25.4:.3f} mm), P1 {p.p1_psia:.1f} psia, P2 {p.p2_psia:.1f} psia"
                + (f"; {self.fault}" if self.fault else ""))

    def _publish(self) -> None:
        if self._image is not None:
            for index, value in zip(self._points, self._reading):
                self._image.values[index] = value
