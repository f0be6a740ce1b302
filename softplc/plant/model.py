"""`PneumaticPlant`: the simulated cylinder + valve on its own, stepped under a held valve command.

`advance(u_volts, n_steps)` holds the valve command over a stretch of plant steps; `x_in`,
`dx_in_s`, `p1_psia`, `p2_psia`, `spool_v`, `q1_scfm`, `q2_scfm` read the state. A state that
would turn non-finite raises `PlantFault` (the state stays at the last finite step), and every
further `advance` raises it again until `reset`. The open-loop experiment (SIM8 Volt mode) and
the validation tests use it; in closed loop the M02AE steps the same equations inside its fused
co-simulation kernel (`softplc.motion.cosim`).
"""

from __future__ import annotations

import math

import numpy as np

from softplc.core.errors import SoftPLCError
from softplc.plant.equilibrium import rest_state
from softplc.plant.params import PlantParams
from softplc.plant.stepping import PY_KERNEL, numba_kernel
from softplc.plant.valve_solenoid import solenoid_rest
from softplc.plant.vectors import (
    DX,
    FILM,
    P1,
    P2,
    SOL_COIL,
    SOL_OPEN,
    SPOOL,
    STATE_SIZE,
    Z_BRISTLE,
    X,
    pack_params,
)


class PlantFault(SoftPLCError):
    """The plant state stopped being finite (or the command was not): a fault for the engine."""

    def __init__(self, message: str, time_s: float, state: tuple[float, ...]):
        super().__init__(f"plant fault at t = {time_s:.6f} s: {message}")
        self.time_s = time_s
        self.state = state  # (x in, dx in/s, P1 psia, P2 psia, spool V): the last finite state


class PneumaticPlant:
    """Festo DNG-50-200 cylinder with a vertical payload and an MPYE-5 valve (Thomas 2003, SIM8).

    `stop_in` is the extension hard stop: the stroke by default, or e.g.
    `params.short_stroke_stop_in` (4.6 in) for the short-stroke runs.  `use_numba=False` steps
    the pure-Python kernel instead of the numba one; both run the same code.
    """

    def __init__(self, params: PlantParams, *, x0_in: float = 0.5, stop_in: float | None = None,
                 use_numba: bool | None = None):
        self.params = params
        self.stop_in = params.stroke_in if stop_in is None else float(stop_in)
        if not 0.0 < self.stop_in <= params.stroke_in:
            raise ValueError(f"stop_in must be in (0, {params.stroke_in}] in")
        self._numba = use_numba is not False  # compiled (or loaded from its cache) on first use
        self._kernel_ns = None if self._numba else PY_KERNEL
        self._p = pack_params(params, self.stop_in)
        self._state = np.zeros(STATE_SIZE)
        self._steps = 0
        self._fault: PlantFault | None = None
        self.reset(x0_in)

    # ---- control ----

    @property
    def uses_numba(self) -> bool:
        return self._numba

    @property
    def _kernel(self):
        if self._kernel_ns is None:
            self._kernel_ns = numba_kernel()
        return self._kernel_ns

    @property
    def dt_s(self) -> float:
        """The plant step (s); every `advance` moves time by whole steps."""
        return self.params.dt_s

    def reset(self, x0_in: float, spool_v: float | None = None) -> None:
        """Put the cylinder at rest at x0_in in perfect pressure balance (see `equilibrium`).

        The spool starts at the balance position (no flow at all) unless `spool_v` is given.
        Time restarts at 0 and any fault is cleared; the LuGre bristles and film start at 0;
        solenoid valves start settled in the stop state (both fills on, exhaust off).
        """
        if not 0.0 <= x0_in <= self.stop_in:
            raise ValueError(f"x0_in = {x0_in} is outside the stroke [0, {self.stop_in}] in")
        rest = rest_state(self.params)
        spool = rest.balance_spool_v if spool_v is None else float(spool_v)
        self._state[:] = 0.0
        self._state[:5] = (x0_in, 0.0, rest.p1_psia, rest.p2_psia, spool)
        if self.params.valve_model == "solenoid_fill_exhaust":  # Table 1's stop: both fills open
            solenoid_rest(self._state, 1.0, 1.0, 0.0)
        self._steps = 0
        self._fault = None

    def set_state(self, state: tuple[float, ...]) -> None:
        """Restore a state as returned by `state` (x in, dx in/s, P1 psia, P2 psia, spool V), or
        by `full_state` (those five, then the LuGre bristle deflection z in and film h); the
        five-value form leaves z and h as they are."""
        values = tuple(float(v) for v in state)
        if len(values) not in (5, STATE_SIZE):
            raise ValueError(f"a plant state has 5 or {STATE_SIZE} values")
        x, _, p1, p2, _ = values[:5]
        if not all(math.isfinite(v) for v in values):
            raise ValueError("a plant state must be finite")
        if not 0.0 <= x <= self.stop_in or p1 < 0.0 or p2 < 0.0:
            raise ValueError("x must lie in the stroke and pressures must be >= 0")
        self._state[: len(values)] = values

    def set_coils(self, fill_blind: bool, fill_rod: bool, exhaust: bool) -> None:
        """The solenoid valves' coil commands from now on (valve model solenoid_fill_exhaust)."""
        self._state[SOL_COIL:SOL_COIL + 3] = (float(fill_blind), float(fill_rod), float(exhaust))

    @property
    def coils(self) -> tuple[bool, bool, bool]:
        """The coil commands (fill blind, fill rod, exhaust)."""
        return tuple(bool(c) for c in self._state[SOL_COIL:SOL_COIL + 3])

    @property
    def valve_openings(self) -> tuple[float, float, float]:
        """The solenoid valves' flow openings (0..1): fill blind, fill rod, exhaust."""
        return tuple(float(y) for y in self._state[SOL_OPEN:SOL_OPEN + 3])

    def advance(self, u_volts: float, n_steps: int = 1) -> None:
        """Run n_steps plant steps (n_steps*dt_s seconds) under the constant valve command u_volts."""
        self._check_can_run(u_volts, n_steps)
        done = self._kernel.advance(self._state, self._p, float(u_volts), n_steps, self.dt_s,
                                    self.params.substeps)
        self._finish(done, n_steps)

    def trace(self, u_volts: float, n_steps: int) -> np.ndarray:
        """Like `advance`, returning the state after each step: rows (x, dx, P1, P2, spool, z, h)."""
        self._check_can_run(u_volts, n_steps)
        out = np.empty((n_steps, STATE_SIZE))
        done = self._kernel.advance_record(self._state, self._p, float(u_volts), n_steps,
                                           self.dt_s, self.params.substeps, out)
        self._finish(done, n_steps)
        return out

    def _check_can_run(self, u_volts: float, n_steps: int) -> None:
        if self._fault is not None:
            raise self._fault
        if n_steps < 0:
            raise ValueError("n_steps must be >= 0")
        if not math.isfinite(u_volts):
            self._fault = PlantFault(f"valve command {u_volts} V is not finite", self.time_s,
                                     self.state)
            raise self._fault

    def _finish(self, done: int, n_steps: int) -> None:
        self._steps += done
        if done < n_steps:
            self._fault = PlantFault("the state would become non-finite (NaN/inf)", self.time_s,
                                     self.state)
            raise self._fault

    # ---- readings ----

    @property
    def faulted(self) -> bool:
        return self._fault is not None

    @property
    def time_s(self) -> float:
        """Simulated time since the last reset (s)."""
        return self._steps * self.dt_s

    @property
    def state(self) -> tuple[float, float, float, float, float]:
        """(x in, dx in/s, P1 psia, P2 psia, spool V)."""
        s = self._state
        return float(s[X]), float(s[DX]), float(s[P1]), float(s[P2]), float(s[SPOOL])

    @property
    def full_state(self) -> tuple[float, ...]:
        """`state`, then the LuGre bristle deflection z (in) and film thickness h (both 0 otherwise)."""
        return tuple(float(v) for v in self._state)

    @property
    def friction_state(self) -> tuple[float, float]:
        """(z in, h): the LuGre bristle deflection and dimensionless film thickness."""
        return float(self._state[Z_BRISTLE]), float(self._state[FILM])

    @property
    def x_in(self) -> float:
        """Rod extension (in), 0 = retracted, positive downwards."""
        return float(self._state[X])

    @property
    def dx_in_s(self) -> float:
        """Rod velocity (in/s)."""
        return float(self._state[DX])

    @property
    def p1_psia(self) -> float:
        """Blind-end (chamber 1) pressure (psia)."""
        return float(self._state[P1])

    @property
    def p2_psia(self) -> float:
        """Rod-end (chamber 2) pressure (psia)."""
        return float(self._state[P2])

    @property
    def spool_v(self) -> float:
        """Spool position in volts of steady-state command (eq 39)."""
        return float(self._state[SPOOL])

    @property
    def flows_scfm(self) -> tuple[float, float]:
        """(Q1, Q2): flows into chambers 1 and 2 at the current state (SCFM, 6.3 factor applied)."""
        s = self._state
        q1, q2 = self._kernel.valve_flows_scfm(s, self._p)
        return float(q1), float(q2)

    @property
    def q1_scfm(self) -> float:
        return self.flows_scfm[0]

    @property
    def q2_scfm(self) -> float:
        return self.flows_scfm[1]
