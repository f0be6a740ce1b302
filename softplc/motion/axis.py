"""One servo axis of the M02AE: its configuration, attributes, motion state and kernel arrays.

The controller side (what ladder sees) and the module side (what the kernel runs) meet here:

- GSV/SSV attributes (`attributes()`): positions and velocities the module reports reach the
  controller `report_delay_s` late (Fig 64: about 100 ms); gains and offsets written by SSV take
  effect at the servo update after the SSV's emulated instant in the scan;
- motion instructions (`execute_*`, called by `motion.instructions`) check the axis state, set
  their control tag's DN / ER at once, and re-plan the command (`planner`) from the commanded
  state at their instant; IP / PC follow the motion as the module runs;
- `advance(t_ns)` runs the co-simulation kernel (`kernel`) up to t, applying queued writes on the
  way, and collects the trace rows and axis faults.

Units: inches, in/s, in/s², volts, seconds.
"""

from __future__ import annotations

import bisect
import functools
import math
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from softplc.core.datatypes import DINT, REAL
from softplc.core.system_objects import Attribute
from softplc.motion import autotune, cam, planner, profiles
from softplc.motion import axis_vectors as L
from softplc.motion.cosim import PY_COSIM, numba_cosim
from softplc.plant.encoder import encoder_reset
from softplc.plant.equilibrium import rest_state
from softplc.plant.params import PlantParams
from softplc.plant.potentiometer import pot_reset
from softplc.plant.vectors import DX, P1, P2, SPOOL, X, pack_params

# AxisState values (MRM2-p576)
AXIS_READY, DIRECT_DRIVE, SERVO_CONTROL, AXIS_FAULTED, AXIS_SHUTDOWN = range(5)
# AxisFault bits
FAULT_BIT_POSITION_ERROR, FAULT_BIT_PLANT, FAULT_BIT_OVERTRAVEL = 1, 2, 4
FAULT_BIT_CONNECTION = 8  # a networked drive's connection was lost (softplc.drive)
# motion instruction ERR codes (names after the Logix motion error list)
ERR_EXECUTION_COLLISION, ERR_SERVO_OFF, ERR_SERVO_ON, ERR_AXIS_FAULTED, ERR_PARAMETER = 3, 5, 6, 7, 13
ERR_ILLEGAL_DYNAMIC_CHANGE = 23  # e.g. MATC Immediate on an axis already time camming (M2-p201)
ERR_TUNE = 14  # MRAT / MAAT: the tuning did not complete, or MAAT has no result (TuneStatus says why; softplc's number)
# MAM's enumerated operands (MOTION-RM002H p120, p538, p383; shared/notes §1): the codes softplc runs
MOVE_ABSOLUTE, MOVE_INCREMENTAL = 0, 1
UNITS_PER_SEC, PERCENT_OF_MAXIMUM = 0, 1
PROFILE_TRAPEZOIDAL = 0
MERGE_DISABLED, MERGE_ENABLED = 0, 1
MERGE_PROGRAMMED, MERGE_CURRENT = 0, 1
# MATC (M2-p191, p174)
CAM_SAME, CAM_OPPOSITE, CAM_REVERSE, CAM_UNCHANGED = range(4)
CAM_ONCE, CAM_CONTINUOUS = 0, 1
CAM_IMMEDIATE, CAM_PENDING = 0, 1

TRACE_ROWS = 4096
_FAULT, _FAULT_NONE, _RING_POS = L.FAULT, L.FAULT_NONE, L.RING_POS  # (read after every kernel call / GSV)

#: AXIS attributes an SSV can write, with their default (Table 10: the dissertation's PI tuning)
DEFAULT_GAINS: dict[str, float] = {
    "PositionProportionalGain": 0.00086,
    "PositionIntegralGain": 0.0006,
    "VelocityFeedforwardGain": 4.0,  # %, 100 % = 1.0 in eq 31
    "OutputScaling": 1000.0,
    "OutputOffset": 0.0,  # V
    "FrictionCompensation": 0.0,  # V
    "OutputFilterBandwidth": 1000.0,  # Hz
    "PositionErrorTolerance": 3.5,  # in; 0 = no check
    "MaximumSpeed": 50.0,  # in/s: MAH/MAS defaults
    "MaximumAcceleration": 500.0,  # in/s²
    "MaximumDeceleration": 500.0,  # in/s²
    "AverageVelocityTimebase": 0.25,  # s
    "ServoPolarityBits": 0.0,  # DINT: bit 0 feedback, bit 1 servo output polarity negative (POLARITY_*)
    **autotune.INPUTS,  # MRAT's tuning move and MAAT's damping factor
}


@dataclass
class AxisConfig:
    """An `axes:` entry of a project (docs/project-format.md)."""

    name: str
    x0_in: float = 0.5
    stop_in: float | None = None  # extension hard stop; None = the plant's stroke
    servo_period_us: int = 200
    coarse_update_us: int = 2000
    sample_period_us: int = 1000
    report_delay_s: float = 0.1
    velocity_window_s: float = 0.001
    output_filter: str = "exact"  # "exact" (zero-order hold) or "euler" (SIM8, unstable above 1/(pi*T))
    dac_bits: int = 16  # 0 = ideal output
    overtravel_fault: bool = False  # a hard-stop arrival with the drive enabled faults the axis
    output_limit_v: float = 10.0
    home_position_in: float = 0.5
    home_speed_in_s: float = 1.0
    tune_position_ratio: float = 0.25  # MRAT: PositionServoBandwidth = ratio / Z² · TuneVelocityBandwidth (autotune)
    tune_integrator_ratio: float = 0.25  # MAAT: integrator bandwidth = ratio / Z² · PositionServoBandwidth; 0: no I
    tune_timeout_s: float = 2.0  # MRAT: a tuning move longer than this ends with TuneStatus 3
    gains: dict[str, float] = field(default_factory=lambda: dict(DEFAULT_GAINS))
    backend: tuple[str, dict] | None = None  # (axis key, settings) of an add-on that runs the axis (axis_config.AXIS_BACKENDS), e.g. ("drive", {"modbus": "127.0.0.1:5021"})
    loc: Any = None  # where the project file defines it (SourceLocation), for build errors
    value_locs: dict = field(default_factory=dict)  # key -> SourceLocation of its value


def _time_then_seq(entry: tuple) -> tuple:
    return entry[0], entry[1]


class GainWrite(tuple):
    """A queued SSV of a gain (`ServoAxis.write_gain`), (axis, name, value): calling it applies it.
    (A tuple: made without a Python-level __init__, once per SSV.)"""

    __slots__ = ()

    def __call__(self) -> None:
        self[0]._apply_gain(self[1], self[2])


#: ServoPolarityBits (1784-UM003A, AXIS_SERVO): the encoder's counts inverted, the servo output voltage inverted
POLARITY_FEEDBACK_NEGATIVE, POLARITY_SERVO_NEGATIVE = 1, 2
DINT_GAINS = {"ServoPolarityBits"}  # GSV / SSV as DINT (the other gains are REAL)

#: gains stored in the kernel state as written (`ServoAxis._apply_gain`), by their state slot
_DIRECT_GAIN_SLOTS = {
    "PositionProportionalGain": L.KP,
    "PositionIntegralGain": L.KI,
    "OutputScaling": L.KS,
    "OutputOffset": L.OFFSET_V,
    "FrictionCompensation": L.FRICTION_V,
    "PositionErrorTolerance": L.PE_TOL_IN,
}


class MotionControl:
    """A MOTION_INSTRUCTION tag's bits and ERR, as the axis updates them between instructions.

    An execution ends in `done()` (DN; ER and ERR cleared) or `error(code)` (ER and ERR; DN
    cleared); either clears the PC and IP of a previous execution. EN belongs to the rung
    (`motion.instructions`); DN, ER and ERR stay until the next execution (docs/motion.md)."""

    def __init__(self, bools, bit_offsets: dict[str, int], dints, err_offset: int, exerr_offset: int | None = None):
        self.bools, self.bits, self.dints, self.err, self.exerr = bools, bit_offsets, dints, err_offset, exerr_offset

    def set(self, **bits: int) -> None:
        for name, v in bits.items():
            self.bools[self.bits[name]] = v

    def done(self) -> None:
        self.set(DN=1, ER=0, PC=0, IP=0)
        self.dints[self.err] = 0
        if self.exerr is not None:
            self.dints[self.exerr] = 0

    def error(self, code: int, operand: int = 0) -> None:
        """ER with ERR `code`; EXERR the zero-based index of the operand at fault (ERR 13, M2-p255)."""
        self.set(DN=0, ER=1, PC=0, IP=0)
        self.dints[self.err] = code
        if self.exerr is not None:
            self.dints[self.exerr] = operand


def polarity_bits(value: float) -> int:
    """A ServoPolarityBits write as the DINT it sets: a REAL rounds to the nearest even integer
    (a Logix integer store); a non-finite one is 0."""
    return round(value) if math.isfinite(value) else 0


def filter_alpha(bandwidth_hz: float, period_s: float, kind: str) -> float:
    """Per-update gain of the first-order output filter."""
    w = 2.0 * math.pi * bandwidth_hz
    return w * period_s if kind == "euler" else 1.0 - math.exp(-w * period_s)


class ServoAxis:
    #: in process: SSV writes and motion instructions are queued with their emulated instants and
    #: nothing reads the output points (`M02AE.advance_before_output_scan`); a networked drive: True
    advance_before_output_scan = False
    runs_tuning_move = True  # MRAT's move runs in `advance` (a networked drive's axis: False)

    def __init__(self, config: AxisConfig, plant: PlantParams, use_numba: bool | None = None):
        if plant.valve_model == "solenoid_fill_exhaust":
            raise ValueError("plant: the solenoid valves take coil commands, not a servo axis's voltage: "
                             "put this plant in a `rigs:` entry with a `pwm:` module (docs/project-format.md)")
        self.config = config
        self.name = config.name
        self.plant = plant
        self._kernel = PY_COSIM if use_numba is False else None  # None: numba_cosim() at the first step
        dt_ns = round(plant.dt_s * 1e9)
        self.dt_ns = dt_ns
        self.servo_steps = self._steps(config.servo_period_us * 1000, "servo_period_us")
        self.coarse_steps = self._steps(config.coarse_update_us * 1000, "coarse_update_us")
        if self.coarse_steps % self.servo_steps:
            raise ValueError("coarse_update_us must be a whole number of servo periods")
        self.sample_steps = self._steps(config.sample_period_us * 1000, "sample_period_us")
        self.servo_period_s = self.servo_steps * plant.dt_s
        stop = plant.stroke_in if config.stop_in is None else config.stop_in
        self.P = np.zeros(L.PARAM_SIZE)
        self._P_view = memoryview(self.P)  # fast scalar reads (GSV)
        self.P[: L.PLANT_PARAM_SIZE] = pack_params(plant, stop)
        self.P[L.DT_S], self.P[L.SUBSTEPS] = plant.dt_s, plant.substeps
        self.P[L.SERVO_STEPS], self.P[L.COARSE_STEPS], self.P[L.SAMPLE_STEPS] = self.servo_steps, self.coarse_steps, self.sample_steps
        self.P[L.ENC_STEPS] = self._steps(1_000_000, "encoder update")
        self.P[L.COUNTS_PER_IN] = 1000.0
        self.P[L.DAC_LSB_V] = 2.0 * config.output_limit_v / 2**config.dac_bits if config.dac_bits else 0.0
        self.P[L.OUT_LIMIT_V] = config.output_limit_v
        self.delay_updates = round(config.report_delay_s / self.servo_period_s)
        self.P[L.REPORT_DELAY_UPDATES] = self.delay_updates
        self.P[L.VEL_WINDOW_UPDATES] = max(1, round(config.velocity_window_s / self.servo_period_s))
        self.P[L.OVERTRAVEL_FAULTS] = 1.0 if config.overtravel_fault else 0.0
        self.S = np.zeros(L.STATE_SIZE)
        self.trace_buffer = np.zeros((TRACE_ROWS, L.TRACE_WIDTH))
        self._writes = np.zeros((1, 3))  # a queued gain write for the kernel to store: (step, slot, value)
        self._writes_flat = memoryview(self._writes.reshape(-1))
        self.trace_chunks: list[np.ndarray] = []
        self.recording = True  # keep the 1 ms trace rows (88 bytes per simulated ms)
        self.reset(0)

    def _steps(self, period_ns: int, what: str) -> int:
        n = period_ns // self.dt_ns
        if n < 1 or n * self.dt_ns != period_ns:
            raise ValueError(f"{what} must be a whole number of {self.dt_ns / 1000:g} µs plant steps")
        return n

    # ---- state -------------------------------------------------------------------------------
    def reset(self, t_ns: int = 0) -> None:
        cfg, S = self.config, self.S
        S[:] = 0.0
        rest = rest_state(self.plant)
        S[X], S[DX], S[P1], S[P2], S[SPOOL] = cfg.x0_in, 0.0, rest.p1_psia, rest.p2_psia, rest.balance_spool_v
        if self.plant.sensor_model == "potentiometer":  # the plant file's A/D sensor
            pot_reset(S, L.ENC, cfg.x0_in, t_ns // self.dt_ns, self.P)
        else:
            encoder_reset(S, L.ENC, cfg.x0_in, self.P[L.COUNTS_PER_IN])
        self.gains = dict(cfg.gains)  # SSV writes do not survive a reset
        for name, v in self.gains.items():
            self._apply_gain(name, v)
        x_counts = self._feedback_in()
        S[L.X_CMD_IN] = S[L.C_X_PREV_IN] = S[L.C_X_NEXT_IN] = x_counts  # until the first coarse update
        ring_len = self.delay_updates + max(int(self.P[L.VEL_WINDOW_UPDATES]), self._avg_updates(60.0)) + 2
        self.ring = np.zeros((ring_len, 2))  # per servo update: feedback position (in), position error (in)
        self.ring[:, 0] = x_counts
        self._ring_view, self._S_view = memoryview(self.ring), memoryview(S)  # fast scalar reads (GSV)
        self._ring_len = ring_len
        self.n = t_ns // self.dt_ns
        self.state = AXIS_READY
        self.fault_bits = 0
        self.plant_fault = ""
        self.pending: list[tuple[int, int, Callable[[], None]]] = []
        self._seq = 0
        self.active: MotionControl | None = None  # the instruction whose motion is in process
        self.active_done_s = math.inf
        self.motion_start_s = math.nan  # when the latest motion instruction's motion started
        self.camming = False  # the active motion is a time cam (MATC)
        self.queued_cam: tuple[MotionControl, float, tuple | None] | None = None  # a Pending MATC: (its tag, its end s, its repeat)
        self.cam_repeat: tuple[Callable[[float, float], planner.Plan], float] | None = None  # a Continuous cam: (next cycle's plan from (t, x), cycle s)
        self.cam_direction = 1.0  # of the last time cam (MATC's Reverse and Unchanged)
        self.trace_chunks = []
        self._rows = 0
        self._set_plan(planner.Plan([planner.hold(0.0, x_counts)], 0.0))
        self.tuning: autotune.TuningMove | None = None  # MRAT's move in process
        self.tune_mc: MotionControl | None = None
        self.tune_status = autotune.TUNE_SUCCESS
        self.tune_results: dict[str, float] = dict.fromkeys(autotune.RESULTS, 0.0)  # all 0: no MRAT yet

    def _feedback_in(self) -> float:
        """The position feedback the module sees now: the encoder's output, negated by
        ServoPolarityBits bit 0 (as the kernel's x_fb)."""
        return float(self.S[L.ENC_POS_IN]) * self._P_view[L.FEEDBACK_SIGN]

    def _avg_updates(self, timebase_s: float) -> int:
        return max(1, round(timebase_s / self.servo_period_s))

    @property
    def t_ns(self) -> int:
        return self.n * self.dt_ns

    @property
    def t_s(self) -> float:
        return self.n * self.plant.dt_s

    def _set_plan(self, plan: planner.Plan) -> None:
        # drop segments over before the last coarse instant the kernel may still evaluate
        keep_from = self.t_s - 2 * self.coarse_steps * self.plant.dt_s
        segs = plan.segments
        first = 0
        while first + 1 < len(segs) and segs[first + 1].t0_s <= keep_from:
            first += 1
        plan = planner.Plan(segs[first:], plan.done_s)
        self.plan = plan
        self.segs = plan.table()
        self.S[L.SEG_CURSOR] = 0.0

    # ---- gains (SSV) -------------------------------------------------------------------------
    def _apply_gain(self, name: str, value: float) -> None:
        self.gains[name] = value
        S = self.S
        if name == "PositionProportionalGain":
            S[L.KP] = value
        elif name == "PositionIntegralGain":
            S[L.KI] = value
        elif name == "VelocityFeedforwardGain":
            S[L.KVF] = value / 100.0
        elif name == "OutputScaling":
            S[L.KS] = value
        elif name == "OutputOffset":
            S[L.OFFSET_V] = value
        elif name == "FrictionCompensation":
            S[L.FRICTION_V] = value
        elif name == "OutputFilterBandwidth":
            S[L.FILTER_ALPHA] = filter_alpha(value, self.servo_period_s, self.config.output_filter)
        elif name == "PositionErrorTolerance":
            S[L.PE_TOL_IN] = value
        elif name == "AverageVelocityTimebase":  # at most 60 s: the ring holds that much
            self._avg_window = self._avg_updates(min(value, 60.0))
        elif name == "ServoPolarityBits":  # the kernel's signs (x·1 is x: the default costs nothing)
            bits = polarity_bits(value)
            self.gains[name] = float(bits)
            self.P[L.FEEDBACK_SIGN] = -1.0 if bits & POLARITY_FEEDBACK_NEGATIVE else 1.0
            self.P[L.SERVO_SIGN] = -1.0 if bits & POLARITY_SERVO_NEGATIVE else 1.0

    def _at(self, t_us: float, action: Callable[[], None]) -> None:
        """Queue an effect for the emulated instant t_us (applied in time order, then FIFO)."""
        t_ns = round(t_us * 1000)
        if not t_ns > (done_ns := self.n * self.dt_ns):  # (max(done_ns, t_ns) without the call)
            t_ns = done_ns
        self._seq += 1
        pending = self.pending
        if not pending or pending[-1][0] <= t_ns:  # the usual case: later than everything queued
            pending.append((t_ns, self._seq, action))
        else:
            bisect.insort(pending, (t_ns, self._seq, action), key=_time_then_seq)

    def write_gain(self, name: str, value: float, t_us: float) -> None:
        self._at(t_us, GainWrite((self, name, float(value))))

    # ---- running -----------------------------------------------------------------------------
    def advance(self, t_ns: int) -> None:
        """Run the kernel up to the last plant step at or before t_ns."""
        if self.plant_fault:
            return
        dt_ns, pending = self.dt_ns, self.pending
        if not pending or pending[0][0] > t_ns:  # the usual call: nothing queued by t_ns
            self._run_to(t_ns // dt_ns)
            return
        if len(pending) == 1 and type(pending[0][2]) is GainWrite and self._run_gain_write(t_ns // dt_ns):
            return
        while pending and pending[0][0] <= t_ns:
            when, _, action = pending.pop(0)
            self._run_to(when // dt_ns)
            if self.plant_fault:
                return
            action()
        self._run_to(t_ns // dt_ns)

    def _run_gain_write(self, n_target: int) -> bool:
        """The one queued effect, a gain write due by step n_target, stored by the kernel at its
        plant step within one run to n_target: the same state, step for step, as a run to the
        write's step, the write, a run on (the usual SSV of a periodic task). False (nothing done)
        for a gain the kernel cannot store as it is, a write due at a step already run, or one at
        or after the end of the motion in process (a run per write would see that end before a
        fault later in the run)."""
        when, _, (_, name, value) = self.pending[0]
        slot = _DIRECT_GAIN_SLOTS.get(name, -1)
        step = when // self.dt_ns
        if slot < 0 or self.tuning is not None or step <= self.n or (self.active is not None and step * self.plant.dt_s >= self.active_done_s):
            return False
        del self.pending[0]
        w = self._writes_flat
        w[0], w[1], w[2] = step, slot, value
        self._run_to(n_target, self._writes, 1)
        if self.n >= step:
            self.gains[name] = value  # the controller side; the kernel stored the slot
        return True

    def _run_to(self, n_target: int, writes: np.ndarray | None = None, n_writes: int = 0) -> None:
        if self.tuning is not None:
            self._tune_to(n_target)
        self._kernel_to(n_target, writes, n_writes)

    def _tune_to(self, n_target: int) -> None:
        """Run MRAT's tuning move up to n_target: it acts on each encoder sample (1 ms), at the
        same steps however the run is split."""
        enc_steps = int(self.P[L.ENC_STEPS])
        while self.tuning is not None and self.n < n_target:
            sample = (self.n // enc_steps + 1) * enc_steps
            self._kernel_to(min(sample, n_target))
            if self.state == AXIS_FAULTED:
                self._end_tuning(autotune.TUNE_DRIVE_FAULT)
            elif self.n == sample:
                volts, status = self.tuning.sample(self.t_s, self._feedback_in())
                self.S[L.DIRECT_V] = volts
                if status is not None:
                    self._end_tuning(status)

    def _kernel_to(self, n_target: int, writes: np.ndarray | None = None, n_writes: int = 0) -> None:
        if writes is None:
            writes = self._writes
        n = self.n
        if n < n_target:
            kernel = self._kernel
            if kernel is None:
                kernel = self._kernel = numba_cosim()
            S = self.S
            while n < n_target:  # (one pass, usually: the trace buffer has room)
                # whole samples' worth of steps, so the trace buffer cannot fill inside a call
                rows0 = self._rows
                want = (TRACE_ROWS - rows0) * self.sample_steps
                if n_target - n < want:
                    want = n_target - n
                steps, rows = kernel.run(S, self.P, self.segs, self.ring, self.trace_buffer, n, want, rows0, writes, n_writes)
                n += steps
                self.n = n
                self._rows = rows0 + rows
                if rows0 + rows >= TRACE_ROWS // 2:
                    self._flush()
                if steps < want:
                    self.plant_fault = f"axis {self.name}: the plant state would become non-finite (NaN/inf) at t = {self.t_s:.6f} s"
                    self.state = AXIS_FAULTED
                    self.fault_bits |= FAULT_BIT_PLANT
                    S[L.MODE] = L.MODE_OFF
                    S[L.V_OUT_V] = 0.0  # safe output: the valve at its null command
                    self._end_motion(done=False)
                    return
        if self._S_view[_FAULT] != _FAULT_NONE or self.active is not None:
            self._after_run()  # (nothing to do otherwise)

    def _flush(self) -> None:
        if self._rows and self.recording:
            self.trace_chunks.append(self.trace_buffer[: self._rows].copy())
        self._rows = 0

    def trace(self) -> np.ndarray:
        """Every trace row so far (columns `axis_vectors.TRACE_COLUMNS`)."""
        self._flush()
        return np.concatenate(self.trace_chunks) if self.trace_chunks else np.zeros((0, L.TRACE_WIDTH))

    def _after_run(self) -> None:
        fault = self._S_view[_FAULT]
        if fault != _FAULT_NONE and self.state in (SERVO_CONTROL, DIRECT_DRIVE):
            self.state = AXIS_FAULTED
            self.fault_bits |= FAULT_BIT_POSITION_ERROR if fault == L.FAULT_POSITION_ERROR else FAULT_BIT_OVERTRAVEL
            self._end_motion(done=False)
        if self.active is not None and self.t_s >= self.active_done_s:
            self._end_motion(done=True)

    def _end_motion(self, done: bool) -> None:
        if done and self.cam_repeat is not None and self.queued_cam is None and self.active is not None:
            # a Continuous cam's cycle ended: the next one, planned ahead, goes on; plan the one after it
            make_cycle, cycle_s = self.cam_repeat
            self.active_done_s += cycle_s
            nxt = make_cycle(self.active_done_s, self.plan.segments[-1].x0_in)
            self._set_plan(planner.Plan(self.plan.segments[:-1] + nxt.segments, self.active_done_s))
            return
        if self.active is not None:
            self.active.set(IP=0, PC=1 if done else 0)
            self.active = None
        self.active_done_s = math.inf
        self.camming = False
        self.cam_repeat = None
        queued, self.queued_cam = self.queued_cam, None
        if queued is not None and done:  # a Pending MATC starts where the cam before it ended (its plan is joined)
            self.active, self.active_done_s, self.cam_repeat = queued
            self.active.set(IP=1)
            self.camming = True

    # ---- reported values (GSV) ---------------------------------------------------------------
    def _reported(self, column: int = 0, ago_updates: int = 0) -> float:
        """What the controller sees: feedback position (column 0) or position error (1),
        `report_delay` (+ ago) servo updates old."""
        return self._ring_view[(int(self._S_view[_RING_POS]) - 1 - self.delay_updates - ago_updates) % self._ring_len, column]

    def _reported_velocity(self, window: int) -> float:
        """(now's reported position - that of `window` servo updates before) / the window's s."""
        last = self._ring_len - self.delay_updates - 2
        if window > last:
            window = last
        i, ring, size = int(self._S_view[_RING_POS]) - 1 - self.delay_updates, self._ring_view, self._ring_len
        return (ring[i % size, 0] - ring[(i - window) % size, 0]) / (window * self.servo_period_s)  # (two _reported in one)

    def _average_velocity(self) -> float:
        return self._reported_velocity(self._avg_window)

    def command_at(self, t_s: float) -> tuple[float, float]:
        return self.plan.at(t_s) if self.state == SERVO_CONTROL else (self._reported(), 0.0)

    # ---- links (a networked drive's connection; `softplc.drive.remote_axis` overrides) ---------
    def attach_status(self, image, objects) -> None:
        """Declare status points and objects of the axis's connection (none in-process)."""

    def start_links(self) -> None:
        """Start connecting to the axis's drive (none in-process)."""

    def links(self) -> list:
        """`core.links.LinkStatus` of the axis's connection: none in-process."""
        return []

    def link_events(self) -> list:
        """`core.links.LinkEvent`s of the axis's connection: none in-process."""
        return []

    def attributes(self) -> list[Attribute]:
        reads = [
            Attribute("ActualPosition", REAL, get=self._reported),
            Attribute("ActualVelocity", REAL, get=lambda: self._reported_velocity(int(self._P_view[L.VEL_WINDOW_UPDATES]))),
            Attribute("AverageVelocity", REAL, get=self._average_velocity),
            Attribute("CommandPosition", REAL, get=lambda: self.command_at(self.t_s)[0]),
            Attribute("CommandVelocity", REAL, get=lambda: self.command_at(self.t_s)[1]),
            Attribute("PositionError", REAL, get=lambda: self._reported(1) if self.state == SERVO_CONTROL else 0.0),
            Attribute("PositionIntegratorError", REAL, get=lambda: self._S_view[L.ERR_INT_IN_S]),
            Attribute("ServoOutputLevel", REAL, get=lambda: self._S_view[L.V_OUT_V]),
            Attribute("AxisState", DINT, get=lambda: self.state),
            Attribute("AxisFault", DINT, get=lambda: self.fault_bits),
            Attribute("ServoActionStatus", DINT, get=lambda: int(self.state == SERVO_CONTROL)),
            Attribute("MoveStatus", DINT, get=lambda: int(self.active is not None)),
            Attribute("HardStopHits", DINT, get=lambda: int(self._S_view[L.STOP_HITS])),
            Attribute("TuneStatus", DINT, get=lambda: self.tune_status),
            *(Attribute(name, REAL, get=lambda n=name: self.tune_results[n]) for name in autotune.RESULTS),
        ]
        return reads + [self._gain_attribute(name) for name in DEFAULT_GAINS]

    def _gain_attribute(self, name: str) -> Attribute:
        """An SSV-writable gain's attribute (DINT for DINT_GAINS, else REAL)."""
        if name in DINT_GAINS:
            kind, get = DINT, (lambda n=name: int(self.gains[n]))
        else:
            kind, get = REAL, (lambda n=name: self.gains[n])
        return Attribute(name, kind, get=get, set=functools.partial(self.write_gain, name), timed=True)

    # ---- motion instructions -----------------------------------------------------------------
    def _check(self, mc: MotionControl, need_servo: bool) -> bool:
        if self.state in (AXIS_FAULTED, AXIS_SHUTDOWN):
            mc.error(ERR_AXIS_FAULTED)
            return False
        if need_servo and self.state != SERVO_CONTROL:
            mc.error(ERR_SERVO_OFF)
            return False
        return True

    def _set_mode(self, t_us: float, mode: float, volts: float = 0.0, hold_in: float = 0.0) -> None:
        def apply() -> None:
            S = self.S
            S[L.MODE] = mode
            S[L.DIRECT_V] = volts
            if mode == L.MODE_SERVO:  # the loop closes on the hold: no stale coarse samples
                S[L.ERR_INT_IN_S] = S[L.V_FILT_V] = 0.0
                S[L.X_CMD_IN] = S[L.C_X_PREV_IN] = S[L.C_X_NEXT_IN] = hold_in
                S[L.V_CMD_IN_S] = S[L.C_V_PREV_IN_S] = S[L.C_V_NEXT_IN_S] = 0.0
        self._at(t_us, apply)

    def _start_motion(self, mc: MotionControl, t_us: float, make: Callable[[float, float, float], planner.Plan]) -> None:
        """Re-plan from the commanded state at t_us; `mc` owns the motion until it ends."""
        t_s = t_us / 1e6
        x, v = self.plan.at(t_s)
        new = make(t_s, x, v)
        self._set_plan(planner.join(self.plan, t_s, new))
        if self.active is not None and self.active is not mc:
            self.active.set(IP=0)
        self.queued_cam = None  # a new motion cancels a Pending cam
        self.camming = False
        self.cam_repeat = None
        self.motion_start_s = t_s
        mc.done()
        mc.set(IP=1)
        self.active, self.active_done_s = mc, new.done_s

    def execute_mso(self, mc: MotionControl, t_us: float) -> None:
        if not self._check(mc, need_servo=False) or not self._not_tuning(mc):
            return
        if self.state == SERVO_CONTROL:
            mc.done()
            return
        self.state = SERVO_CONTROL
        x_hold = self._feedback_in()
        self._set_plan(planner.Plan([planner.hold(t_us / 1e6, x_hold)], 0.0))
        self._set_mode(t_us, L.MODE_SERVO, hold_in=x_hold)
        mc.done()
        mc.set(PC=1)

    def _off(self, t_us: float) -> None:
        self._abort_tuning(t_us)
        self._end_motion(done=False)
        self.state = AXIS_READY if self.state != AXIS_FAULTED else AXIS_FAULTED
        self._set_mode(t_us, L.MODE_OFF)

    def execute_msf(self, mc: MotionControl, t_us: float) -> None:
        self._off(t_us)
        mc.done()
        mc.set(PC=1)

    def execute_mafr(self, mc: MotionControl, t_us: float) -> None:
        if self.plant_fault:
            mc.error(ERR_AXIS_FAULTED)  # a numerical blow-up is not resettable
            return
        self.fault_bits = 0
        self.S[L.FAULT] = L.FAULT_NONE
        if self.state == AXIS_FAULTED:
            self.state = AXIS_READY
            self._set_mode(t_us, L.MODE_OFF)
        mc.done()
        mc.set(PC=1)

    def execute_mdo(self, mc: MotionControl, t_us: float, volts: float) -> None:
        if not self._check(mc, need_servo=False) or not self._not_tuning(mc):
            return
        if self.state == SERVO_CONTROL:
            mc.error(ERR_SERVO_ON)
            return
        self.state = DIRECT_DRIVE
        self._set_mode(t_us, L.MODE_DIRECT, max(-self.config.output_limit_v, min(self.config.output_limit_v, float(volts))))
        mc.done()
        mc.set(PC=1)

    # ---- auto-tune (softplc.motion.autotune) ----------------------------------------------------
    def _not_tuning(self, mc: MotionControl) -> bool:
        if self.tuning is None and self.tune_mc is None:
            return True
        mc.error(ERR_EXECUTION_COLLISION)  # the tuning move drives the output
        return False

    def execute_mrat(self, mc: MotionControl, t_us: float) -> None:
        """MRAT(Axis, MC): run the tuning move (autotune.TuningMove) from the axis at rest, servo off
        (Logix: Axis Ready, servo action off; ERR 6 with the loop closed or a direct drive on, 7
        faulted, 3 while a tuning move runs). DN and IP at once, TuneStatus 1; PC when the move ends
        with TuneStatus 0 and the results stored; ER with ERR 14 when it ends otherwise (TuneStatus
        2 aborted by MAS / MSF / MDF, 3 time-out, 4 an axis fault, 5 the travel limit, 7 a
        measurement fault, 6 the axis moved against the tuning direction: ServoPolarityBits set
        incorrectly) or the inputs are out of range, or a networked drive runs the axis (8, at once)."""
        if not self._check(mc, need_servo=False) or not self._not_tuning(mc):
            return
        if self.state != AXIS_READY:
            mc.error(ERR_SERVO_ON)
            return
        cfg = self.config
        setup = autotune.settings(self.gains, cfg.output_limit_v, cfg.tune_timeout_s)
        if setup is None or not self.runs_tuning_move:
            self.tune_status = autotune.TUNE_CONFIGURATION
            mc.error(ERR_TUNE)
            return

        def start() -> None:
            if self.tune_mc is not mc:  # aborted before its instant
                return
            self.tuning = autotune.TuningMove(setup, self.t_s, self._feedback_in())
            self.S[L.MODE], self.S[L.DIRECT_V] = L.MODE_DIRECT, setup.volts

        self.state = DIRECT_DRIVE  # the module drives the output, loop open
        self.tune_status, self.tune_mc = autotune.TUNE_IN_PROGRESS, mc
        self._at(t_us, start)
        mc.done()
        mc.set(IP=1)

    def _end_tuning(self, status: int) -> None:
        mc, move = self.tune_mc, self.tuning
        self.tuning = self.tune_mc = None
        self.S[L.MODE], self.S[L.DIRECT_V] = L.MODE_OFF, 0.0  # (MSO is refused while MRAT runs)
        if self.state == DIRECT_DRIVE:
            self.state = AXIS_READY
        self.tune_status = status
        if mc is None:
            return
        if status == autotune.TUNE_SUCCESS and move is not None:
            results = move.results(self.config.tune_position_ratio)
            self.gains["PositionServoBandwidth"] = results.pop("PositionServoBandwidth")
            self.tune_results.update(results)
            mc.set(IP=0, PC=1)
        else:
            mc.error(ERR_TUNE)

    def _abort_tuning(self, t_us: float) -> None:
        """MAS / MSF / MDF during MRAT: the move stops at their instant, TuneStatus 2."""
        mc = self.tune_mc
        if mc is not None:
            self._at(t_us, lambda: self._end_tuning(autotune.TUNE_ABORTED) if self.tune_mc is mc else None)

    def execute_maat(self, mc: MotionControl, t_us: float) -> None:
        """MAAT(Axis, MC): compute and apply the gains from the last successful MRAT
        (autotune.tuned_gains), at its instant; Axis Ready with the servo off (ERR 6, 7 as MRAT),
        ERR 14 without a result (no MRAT, or the last one failed). DN and PC at once."""
        if not self._check(mc, need_servo=False) or not self._not_tuning(mc):
            return
        if self.state != AXIS_READY:
            mc.error(ERR_SERVO_ON)
            return
        if self.tune_status != autotune.TUNE_SUCCESS or self.tune_results["TuneSpeedScaling"] <= 0.0 \
                or self.gains["PositionServoBandwidth"] <= 0.0:
            mc.error(ERR_TUNE)
            return
        for name, value in autotune.tuned_gains(self.tune_results, self.gains, self.config.tune_integrator_ratio).items():
            self.write_gain(name, value, t_us)
        mc.done()
        mc.set(PC=1)

    def execute_mdf(self, mc: MotionControl, t_us: float) -> None:
        if self.state == DIRECT_DRIVE:  # (a direct drive or MRAT's move)
            self._off(t_us)
        mc.done()
        mc.set(PC=1)

    def _positive(self, mc: MotionControl, *values: float) -> bool:
        if all(math.isfinite(v) and v > 0.0 for v in values):
            return True
        mc.error(ERR_PARAMETER)
        return False

    def execute_mas(self, mc: MotionControl, t_us: float, decel: float) -> None:
        if not self._check(mc, need_servo=False):
            return
        decel = decel if decel > 0.0 else self.gains["MaximumDeceleration"]
        if not self._positive(mc, decel):
            return
        if self.tuning is not None:  # MAS stops the tuning move (TuneStatus 2) and the drive's output
            self._off(t_us)
        if self.state != SERVO_CONTROL:
            mc.done()
            mc.set(PC=1)
            return
        self._start_motion(mc, t_us, lambda t, x, v: planner.stop(t, x, v, decel))

    def execute_maj(self, mc: MotionControl, t_us: float, direction: float, speed: float, accel: float, decel: float) -> None:
        if not self._check(mc, need_servo=True) or not self._positive(mc, speed, accel, decel):
            return
        signed = -speed if 1 <= direction < 2 else speed  # Logix: 0 forward, 1 reverse (as int(), but NaN-safe)
        self._start_motion(mc, t_us, lambda t, x, v: planner.jog(t, x, v, signed, accel, decel))

    def execute_mam(self, mc: MotionControl, t_us: float, move_type: float, position: float, speed: float, accel: float, decel: float) -> None:
        """The short form MAM(Axis, MC, MoveType, Position, Speed, Accel, Decel), in/s and in/s²;
        ERR 13 with EXERR the operand's index for a value out of range."""
        if not self._check(mc, need_servo=True):
            return
        for index, ok in ((2, -1 < move_type < 2), (3, math.isfinite(position)),  # int(): 0 absolute, 1 incremental; NaN-safe
                          *((i, math.isfinite(v) and v > 0.0) for i, v in ((4, speed), (5, accel), (6, decel)))):
            if not ok:
                mc.error(ERR_PARAMETER, index)  # (not "ER still set": that may be the previous execution's)
                return
        self._move(mc, t_us, move_type >= 1, position, speed, accel, decel)

    def execute_mam_logix(self, mc: MotionControl, t_us: float, move_type: float, position: float, speed: float, speed_units: float,
                          accel: float, accel_units: float, decel: float, decel_units: float, profile: float,
                          merge: float, merge_speed: float, merge_index: int) -> None:
        """MAM with its Logix operands (the jerk operands of the long form are ignored: the profile is
        trapezoidal). An operand softplc cannot run is ERR 13 with EXERR its index: MoveType other than
        Absolute / Incremental (2), speed units other than Units per sec / % of Maximum (5; Seconds and the
        master-driven units), the same for the accel (7) and decel (9) units, an S-Curve profile (10).
        Merge Disabled and Enabled both re-plan from the commanded state (a move supersedes the motion in
        process; Logix's superposition of an unmerged move onto a jog is not modelled); MergeSpeed
        Current moves at the commanded speed of that instant."""
        if not self._check(mc, need_servo=True):
            return
        checks = ((2, move_type, (MOVE_ABSOLUTE, MOVE_INCREMENTAL)), (5, speed_units, (UNITS_PER_SEC, PERCENT_OF_MAXIMUM)),
                  (7, accel_units, (UNITS_PER_SEC, PERCENT_OF_MAXIMUM)), (9, decel_units, (UNITS_PER_SEC, PERCENT_OF_MAXIMUM)),
                  (10, profile, (PROFILE_TRAPEZOIDAL,)), (merge_index, merge, (MERGE_DISABLED, MERGE_ENABLED)),
                  (merge_index + 1, merge_speed, (MERGE_PROGRAMMED, MERGE_CURRENT)))
        for index, value, allowed in checks:
            if value not in allowed:
                mc.error(ERR_PARAMETER, index)
                return
        g = self.gains
        speed = speed * g["MaximumSpeed"] / 100.0 if speed_units == PERCENT_OF_MAXIMUM else speed
        accel = accel * g["MaximumAcceleration"] / 100.0 if accel_units == PERCENT_OF_MAXIMUM else accel
        decel = decel * g["MaximumDeceleration"] / 100.0 if decel_units == PERCENT_OF_MAXIMUM else decel
        if merge == MERGE_ENABLED and merge_speed == MERGE_CURRENT:
            speed = abs(self.plan.at(t_us / 1e6)[1]) or speed
        for index, value in ((3, position), (4, speed), (6, accel), (8, decel)):
            if not math.isfinite(value) or (index != 3 and value <= 0.0):
                mc.error(ERR_PARAMETER, index)
                return
        self._move(mc, t_us, move_type == MOVE_INCREMENTAL, position, speed, accel, decel)

    def _move(self, mc: MotionControl, t_us: float, incremental: bool, position: float, speed: float, accel: float, decel: float) -> None:
        def make(t: float, x: float, v: float) -> planner.Plan:
            # an incremental move counts from where the current motion would end
            base = self.plan.segments[-1].x0_in if incremental else 0.0
            return planner.move(t, x, v, base + position, speed, accel, decel)

        self._start_motion(mc, t_us, make)

    def execute_matc(self, mc: MotionControl, t_us: float, direction: float, profile: cam.ArrayView, distance_scaling: float,
                     time_scaling: float, mode: float, schedule: float) -> None:
        """MATC: cam the axis against time along a calculated CAM_PROFILE (softplc.motion.cam).

        ERR 13 with EXERR the operand: Direction not 0-3 (2), an uncalculated profile (3),
        DistanceScaling not finite (4), TimeScaling not > 0 (5), ExecutionMode other than Once /
        Continuous (6), ExecutionSchedule not Immediate / Pending (7). ERR 23 (Illegal Dynamic Change)
        for an Immediate MATC while the axis time cams, or a Pending one while another is pending
        (M2-p201). A Pending MATC on an axis that is not camming starts at once; else it gets DN at
        once and starts (IP) where the cam in process ends - a Continuous one at the end of its
        current cycle - which then reports PC. A Continuous cam repeats, each cycle from where the
        last ended, with IP and without PC until another motion or a pending cam ends it; the next
        cycle is always planned ahead, so the kernel never waits for it."""
        if not self._check(mc, need_servo=True):
            return
        for index, value, ok in ((2, direction, direction in (CAM_SAME, CAM_OPPOSITE, CAM_REVERSE, CAM_UNCHANGED)),
                                 (4, distance_scaling, math.isfinite(distance_scaling)),
                                 (5, time_scaling, math.isfinite(time_scaling) and time_scaling > 0.0),
                                 (6, mode, mode in (CAM_ONCE, CAM_CONTINUOUS)),
                                 (7, schedule, schedule in (CAM_IMMEDIATE, CAM_PENDING))):
            if not ok:
                mc.error(ERR_PARAMETER, index)
                return
        try:
            segs = cam.segments_of(profile)
        except cam.CamError as exc:
            mc.error(ERR_PARAMETER, exc.operand)
            return
        if self.camming and (schedule == CAM_IMMEDIATE or self.queued_cam is not None):
            mc.error(ERR_ILLEGAL_DYNAMIC_CHANGE)
            return
        sign = {CAM_SAME: 1.0, CAM_OPPOSITE: -1.0, CAM_REVERSE: -self.cam_direction, CAM_UNCHANGED: self.cam_direction}[direction]
        self.cam_direction = sign
        piece_s = self.coarse_steps * self.plant.dt_s

        def cycle(t: float, x: float) -> planner.Plan:
            return cam.time_cam(t, x, segs, sign * distance_scaling, time_scaling, piece_s)

        repeat = (cycle, (segs[-1, 0] - segs[0, 0]) * time_scaling) if mode == CAM_CONTINUOUS else None

        def make(t: float, x: float, v: float) -> planner.Plan:
            first = cycle(t, x)
            if repeat is None:
                return first
            ahead = cycle(first.done_s, first.segments[-1].x0_in)  # a Continuous cam's next cycle, planned ahead
            return planner.Plan(first.segments[:-1] + ahead.segments, first.done_s)

        if not self.camming:
            self._start_motion(mc, t_us, make)
            self.camming, self.cam_repeat = True, repeat
            return
        start = self.active_done_s  # Pending: the cam follows the one in process (its cycle), from where it ends
        new = make(start, self.plan.at(start)[0], 0.0)
        self._set_plan(planner.join(self.plan, start, new))
        mc.done()
        self.queued_cam = (mc, new.done_s, repeat)

    def execute_mah(self, mc: MotionControl, t_us: float) -> None:
        """Absolute feedback (the Blue Ox is magnetostrictive): homing moves to the home position."""
        if not self._check(mc, need_servo=True):
            return
        cfg, a = self.config, self.gains["MaximumAcceleration"]
        self._start_motion(mc, t_us, lambda t, x, v: planner.move(t, x, v, cfg.home_position_in, cfg.home_speed_in_s, a, a))

    def execute_mcd(self, mc: MotionControl, t_us: float, motion_type: float, speed: float, accel: float, decel: float) -> None:
        """Change the speed / acceleration / deceleration of the jog (0) or move (1) in process."""
        if not self._check(mc, need_servo=True) or not self._positive(mc, speed, accel, decel):
            return
        owner = self.active
        if owner is None:
            mc.done()
            return
        end = self.plan.segments[-1]
        t0 = t_us / 1e6
        if -1 < motion_type < 1 and end.v0_in_s != 0.0:  # int(motion_type) 0, NaN-safe
            new = planner.jog(t0, *self.plan.at(t0), math.copysign(speed, end.v0_in_s), accel, decel)
        elif 1 <= motion_type < 2 and end.v0_in_s == 0.0:
            new = planner.move(t0, *self.plan.at(t0), end.x0_in, speed, accel, decel)
        else:
            mc.error(ERR_PARAMETER)
            return
        self._set_plan(planner.join(self.plan, t0, new))
        self.active_done_s = new.done_s
        mc.done()
        mc.set(PC=1)

    def execute_mtrj(self, mc: MotionControl, t_us: float, profile: str, param: float, cycles: float) -> None:
        """Run a dissertation trajectory; an axis not at its start point first moves there at
        the profile's own acceleration (1 in/s), then waits 0.5 s."""
        if not self._check(mc, need_servo=True):
            return
        if math.isinf(cycles):
            mc.error(ERR_PARAMETER)
            return
        n_cycles = int(cycles) if cycles >= 1 else 1
        start = profiles.start_position_in(profile)
        t0 = t_us / 1e6
        x, v = self.plan.at(t0)
        try:
            legs: list[planner.Segment] = []
            if abs(x - start) > 1e-6 or v != 0.0:
                approach = planner.move(t0, x, v, start, 1.0, profiles.RAMP_ACCEL_IN_S2, profiles.RAMP_ACCEL_IN_S2)
                legs = approach.segments
                t0 = approach.done_s + profiles.RAMP_HOLD_S
            plan = profiles.build(profile, t0, param, n_cycles)
        except ValueError:
            mc.error(ERR_PARAMETER)
            return
        whole = planner.Plan(legs + plan.segments, plan.done_s)
        self._start_motion(mc, t_us, lambda t, x_, v_: whole)
