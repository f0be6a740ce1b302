"""The co-simulation inner loop: plant, encoder and M02AE servo on one 50 µs step grid.

`run(S, P, segs, ring, trace, n0, n_steps, row0, writes, n_writes) -> (steps, rows)` works on the plant's own
`euler_step`; `PY_COSIM` runs it as Python, `numba_cosim()` compiled (`softplc.core.numeric`). Global
plant step `n` runs, in SIM8's order (Appendix A main loop):

1. one plant step (valve spool, chambers, payload, stops) under the held servo output;
2. every SERVO_STEPS (200 µs) the M02AE update - coarse command sampled from the plan every
   COARSE_STEPS, interpolated to the fine command, then eq 31:
       V = (4·Kp·(x_cmd - x_fb) + 4·Ki·∫(x_cmd - x_fb)dt + Kvf·ẋ_cmd/250)·Ks → low-pass
           + OutputOffset + FrictionCompensation·sign(ẋ_cmd), clamped ±10 V, 16-bit DAC;
   Kvf is a fraction here (the AXIS attribute is in %); x_fb is the encoder output of the
   previous step, as in SIM8, times FEEDBACK_SIGN; the output (this or MDO's) is times
   SERVO_SIGN before the clamp (ServoPolarityBits: both 1 by default, and x·1 is x bit for bit);
3. the position sensor step: the Blue Ox encoder (1 ms sample, interpolation over the next ms,
   0.001 in counts), or the plant file's A/D sensor (`plant.potentiometer`: conversions held);
4. every SAMPLE_STEPS a trace row (axis_vectors.TRACE_COLUMNS; Q1, Q2 are the flows of the step just
   taken, as SIM8 records dm1, dm2).

Every servo update also pushes (x_fb, position error) into `ring`, from which the controller sees positions
REPORT_DELAY_UPDATES late. It stops early (fewer steps) when the plant state would turn
non-finite or the trace buffer is full.
"""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

from softplc.core import numeric
from softplc.core.numeric import compile_kernel, jitable, round_half_away
from softplc.motion.axis_vectors import (
    AT_STOP,
    C_V_NEXT_IN_S,
    C_V_PREV_IN_S,
    C_X_NEXT_IN,
    C_X_PREV_IN,
    COARSE_STEPS,
    COUNTS_PER_IN,
    DAC_LSB_V,
    DIRECT_V,
    DT_S,
    ENC,
    ENC_POS_IN,
    ENC_STEPS,
    ERR_INT_IN_S,
    FAULT,
    FAULT_OVERTRAVEL,
    FAULT_POSITION_ERROR,
    FEEDBACK_SIGN,
    FILTER_ALPHA,
    FRICTION_V,
    KI,
    KP,
    KS,
    KVF,
    MODE,
    MODE_DIRECT,
    MODE_OFF,
    MODE_SERVO,
    OFFSET_V,
    OUT_LIMIT_V,
    OVERTRAVEL_FAULTS,
    PE_TOL_IN,
    POS_ERR_IN,
    Q1_SCFM,
    Q2_SCFM,
    REPORT_DELAY_UPDATES,
    RING_POS,
    SAMPLE_STEPS,
    SEG_CURSOR,
    SERVO_SIGN,
    SERVO_STEPS,
    STOP_HITS,
    SUBSTEPS,
    TR_DX,
    TR_DX_COM,
    TR_P1,
    TR_P2,
    TR_Q1,
    TR_Q2,
    TR_T,
    TR_V_COM,
    TR_X,
    TR_X_COM,
    TR_X_PLC,
    V_CMD_IN_S,
    V_FILT_V,
    V_OUT_V,
    X_CMD_IN,
)
from softplc.motion.planner import A0, T0, V0, X0
from softplc.plant import cylinder
from softplc.plant.cylinder import euler_step
from softplc.plant.encoder import encoder_step
from softplc.plant.potentiometer import pot_step
from softplc.plant.vectors import (
    DX,
    P1,
    P2,
    SENSOR_MODEL,
    SENSOR_POTENTIOMETER,
    STOP,
    X,
)


@jitable
def plan_at(segs, cursor: int, t_s: float):
    """(x, v) of the plan at t_s, searching forward from `cursor`; also the segment index."""
    k = cursor
    while k + 1 < segs.shape[0] and segs[k + 1, T0] <= t_s:
        k += 1
    tau = t_s - segs[k, T0]
    return segs[k, X0] + segs[k, V0] * tau + 0.5 * segs[k, A0] * tau * tau, segs[k, V0] + segs[k, A0] * tau, k


@jitable
def servo_update(S, P, segs, ring, n: int, dt_s: float) -> None:
    coarse = int(P[COARSE_STEPS])
    phase = n % coarse
    if phase == 0:  # coarse update: the planner's command now and one coarse period ahead
        t_c = n * dt_s
        x_now, v_now, k = plan_at(segs, int(S[SEG_CURSOR]), t_c)
        S[SEG_CURSOR] = k
        x_nxt, v_nxt, _ = plan_at(segs, k, t_c + coarse * dt_s)
        S[C_X_PREV_IN], S[C_V_PREV_IN_S], S[C_X_NEXT_IN], S[C_V_NEXT_IN_S] = x_now, v_now, x_nxt, v_nxt
    frac = phase / coarse
    x_cmd = S[C_X_PREV_IN] + frac * (S[C_X_NEXT_IN] - S[C_X_PREV_IN])
    v_cmd = S[C_V_PREV_IN_S] + frac * (S[C_V_NEXT_IN_S] - S[C_V_PREV_IN_S])
    S[X_CMD_IN], S[V_CMD_IN_S] = x_cmd, v_cmd
    x_fb = S[ENC_POS_IN] * P[FEEDBACK_SIGN]
    err = x_cmd - x_fb
    S[POS_ERR_IN] = err
    pos = int(S[RING_POS])
    ring[pos, 0] = x_fb
    ring[pos, 1] = err
    S[RING_POS] = (pos + 1) % ring.shape[0]
    mode = S[MODE]
    volts = 0.0
    if mode == MODE_SERVO:
        if S[PE_TOL_IN] > 0.0 and abs(err) > S[PE_TOL_IN]:
            S[FAULT] = FAULT_POSITION_ERROR  # the axis side disables the servo (Logix default action)
            S[MODE] = 0.0
        else:
            t_servo = int(P[SERVO_STEPS]) * dt_s
            raw = (4.0 * S[KP] * err + 4.0 * S[KI] * S[ERR_INT_IN_S] + S[KVF] * v_cmd / 250.0) * S[KS]
            S[V_FILT_V] += S[FILTER_ALPHA] * (raw - S[V_FILT_V])
            volts = S[V_FILT_V] + S[OFFSET_V]
            if v_cmd > 0.0:
                volts += S[FRICTION_V]
            elif v_cmd < 0.0:
                volts -= S[FRICTION_V]
            volts *= P[SERVO_SIGN]
            S[ERR_INT_IN_S] += err * t_servo
    elif mode == MODE_DIRECT:
        volts = S[DIRECT_V] * P[SERVO_SIGN]
    limit = P[OUT_LIMIT_V]
    if volts > limit:
        volts = limit
    elif volts < -limit:
        volts = -limit
    lsb = P[DAC_LSB_V]
    if lsb > 0.0:
        code = round_half_away(volts / lsb)
        top = round_half_away(limit / lsb)
        volts = (top - 1.0 if code >= top else code) * lsb  # 16-bit two's complement: +full scale is one LSB short
    S[V_OUT_V] = volts


@jitable
def record(S, P, ring, trace, row: int, t_s: float) -> None:
    delay = int(P[REPORT_DELAY_UPDATES])
    size = ring.shape[0]
    x_plc = ring[(int(S[RING_POS]) - 1 - delay) % size, 0]
    trace[row, TR_T] = t_s
    trace[row, TR_X] = S[X]
    trace[row, TR_DX] = S[DX]
    trace[row, TR_X_COM] = S[X_CMD_IN]
    trace[row, TR_DX_COM] = S[V_CMD_IN_S]
    trace[row, TR_P1] = S[P1]
    trace[row, TR_P2] = S[P2]
    trace[row, TR_Q1] = S[Q1_SCFM]
    trace[row, TR_Q2] = S[Q2_SCFM]
    trace[row, TR_V_COM] = S[V_OUT_V]
    trace[row, TR_X_PLC] = x_plc


def run(S, P, segs, ring, trace, n0: int, n_steps: int, row0: int, writes, n_writes: int):
    """Run plant steps n0+1 .. n0+n_steps; returns (steps done, trace rows written). `writes[:n_writes]`
    are queued state writes (step, slot, value), by step: each is stored once its step is done
    (those of steps up to n0 are skipped: already applied)."""
    dt_s, substeps = P[DT_S], int(P[SUBSTEPS])
    h_s = dt_s / substeps
    servo, sample = int(P[SERVO_STEPS]), int(P[SAMPLE_STEPS])
    enc_steps, cpi = P[ENC_STEPS], P[COUNTS_PER_IN]
    analog = P[SENSOR_MODEL] == SENSOR_POTENTIOMETER
    row = row0
    rows = trace.shape[0]
    w = 0
    while w < n_writes and writes[w, 0] <= n0:
        w += 1
    for k in range(n_steps):
        n = n0 + k + 1
        if n % sample == 0 and row >= rows:
            return k, row - row0
        for _ in range(substeps):
            ok, q1, q2 = euler_step(S, P, S[V_OUT_V], h_s)
            if not ok:
                return k, row - row0
        S[Q1_SCFM], S[Q2_SCFM] = q1, q2
        x = S[X]
        if x <= 0.0 or x >= P[STOP]:
            if S[AT_STOP] == 0.0:
                S[STOP_HITS] += 1.0
                S[AT_STOP] = 1.0
                if P[OVERTRAVEL_FAULTS] > 0.0 and S[MODE] != MODE_OFF:
                    S[FAULT] = FAULT_OVERTRAVEL  # hardware overtravel: the drive is disabled
                    S[MODE] = MODE_OFF
                    S[V_OUT_V] = 0.0
        else:
            S[AT_STOP] = 0.0
        if n % servo == 0:
            servo_update(S, P, segs, ring, n, dt_s)
        if analog:
            pot_step(S, ENC, S[X], n, P)
        else:
            encoder_step(S, ENC, S[X], enc_steps, cpi)
        if n % sample == 0:
            record(S, P, ring, trace, row, n * dt_s)
            row += 1
        while w < n_writes and writes[w, 0] == n:  # an SSV's gain, between two kernel steps
            S[int(writes[w, 1])] = writes[w, 2]
            w += 1
    return n_steps, row - row0


_ENTRIES = {"run": run, "plan_at": plan_at}
PY_COSIM = SimpleNamespace(**_ENTRIES)
_numba_cosim: SimpleNamespace | None = None


def numba_cosim() -> SimpleNamespace:
    """The entry points compiled by numba (the first call compiles or loads them)."""
    global _numba_cosim
    if _numba_cosim is None:
        folders = (Path(__file__).parent, Path(cylinder.__file__).parent, Path(numeric.__file__).parent)
        _numba_cosim = compile_kernel(_ENTRIES, "co-simulation kernel", folders)
    return _numba_cosim
