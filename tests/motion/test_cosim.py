"""The co-simulation: M02AE servo + simulated cylinder + Blue Ox encoder on one 50 µs grid.

Determinism, the numba kernel against the pure-Python one, what the controller sees (encoder
counts, 2 ms encoder delay, the report delay), the output stage (16-bit DAC, ±10 V), axis
faults (position error, a plant that turns non-finite) and the comparison with the pure-Python
SIM8 port (benchmarks/sim8_baseline.py, Appendix A).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import softplc
from softplc.motion import AxisConfig, ServoAxis
from softplc.motion import axis_vectors as L
from softplc.motion.axis import (
    AXIS_FAULTED,
    AXIS_READY,
    ERR_AXIS_FAULTED,
    FAULT_BIT_PLANT,
    FAULT_BIT_POSITION_ERROR,
    SERVO_CONTROL,
)
from softplc.motion.addon import setup_of
from softplc.motion.axis_config import build_module
from softplc.plant import load_plant_params
from softplc.plant.vectors import P1
from softplc.project.spec import load_project

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "closed_loop_pi.yaml"
MI = "MOTION_INSTRUCTION"
COL = {name: i for i, name in enumerate(L.TRACE_COLUMNS)}
LSB_16 = 20.0 / 65536


def run_axis(axis: ServoAxis, control, seconds: float, chunk_s: float = 0.003, actions=()):
    """Drive an axis like a controller would: MSO at 0, then `actions` [(t_s, fn(axis, mc, t_us))],
    advancing in scan-sized chunks."""
    axis.execute_mso(control(), 0.0)
    pending = sorted(actions, key=lambda a: a[0])
    n = math.ceil(seconds / chunk_s - 1e-9)
    for k in range(n + 1):
        t_s = min(k * chunk_s, seconds)
        while pending and pending[0][0] <= t_s:
            _, fn = pending.pop(0)
            fn(axis, control(), t_s * 1e6 + 17.0)  # "17 µs into the scan"
        axis.advance(round(t_s * 1e9))
    return axis.trace()


def ramp_at(t_s, speed=10.0):
    return (t_s, lambda ax, mc, t_us: ax.execute_mtrj(mc, t_us, "RAMP", speed, 1))


# ---- determinism and the two kernels -----------------------------------------------------------

def test_two_runs_of_a_project_are_bit_identical():
    runs = []
    for _ in range(2):
        ctl = softplc.load(EXAMPLE)  # PI on the 10 in/s ramp, with seeded scan jitter
        ctl.run_for(1.2)
        task = ctl.task()
        runs.append((ctl.module("M02AE").axis("Axis1").trace(), list(task.log_start_ns), ctl.read("Xact"), ctl.read("Vout")))
    (a, sa, xa, va), (b, sb, xb, vb) = runs
    assert a.shape == (1200, len(L.TRACE_COLUMNS))
    assert np.array_equal(a, b) and sa == sb and (xa, va) == (xb, vb)
    assert a[:, COL["x"]].max() > 3.5  # it really ran the ramp


@pytest.mark.parametrize("plant_file", ["festo_dng50_mpye5_sim8.yaml", "festo_dng50_mpye5.yaml"])
def test_numba_and_python_kernels_agree(plant_file, control):
    # SIM8's plant and the default (issue 12: overlap/leakage valve, Stribeck, pressure-balance start)
    plant_params = load_plant_params(Path(__file__).resolve().parents[2] / "plant" / plant_file)
    cfg = AxisConfig("Axis1", report_delay_s=0.05)
    actions = [
        ramp_at(0.010),
        (0.400, lambda ax, mc, t_us: ax.write_gain("PositionProportionalGain", 0.0012, t_us)),
        (0.700, lambda ax, mc, t_us: ax.write_gain("OutputOffset", 0.3, t_us)),
    ]
    traces = [run_axis(ServoAxis(cfg, plant_params, use_numba=nb), control, 1.0, actions=actions) for nb in (True, False)]
    fast, slow = traces
    assert fast.shape == slow.shape == (1000, len(L.TRACE_COLUMNS))
    assert np.abs(fast[:, COL["x"]] - 0.5).max() > 3.0
    np.testing.assert_allclose(fast, slow, rtol=1e-9, atol=1e-12)


def test_a_gain_write_stored_by_the_kernel_is_the_write_between_two_runs(plant_params, control, monkeypatch):
    """`advance` lets the kernel store a lone queued gain write at its step (one run instead of
    two): state, trace, gains and motion bits are bit-identical to running up to the write, the
    write, and on - during a ramp (the motion ends and the position error faults the axis
    mid-run), with a write every 1 ms scan as a periodic task's SSV."""
    cfg = AxisConfig("Axis1", report_delay_s=0.0)
    gains = ("OutputOffset", "PositionProportionalGain", "PositionErrorTolerance", "MaximumSpeed", "OutputFilterBandwidth")

    folded = []
    real = ServoAxis._run_gain_write

    def scans(fold: bool):
        monkeypatch.setattr(ServoAxis, "_run_gain_write", (lambda self, n: folded.append(real(self, n)) or folded[-1]) if fold else (lambda self, n: False))
        ax, mc = ServoAxis(cfg, plant_params), control()
        ax.execute_mso(control(), 0.0)
        ax.execute_mam(mc, 10.0, 0, 3.0, 5.0, 50.0, 50.0)
        seen = []
        for k in range(1, 2400):
            t_ns = k * 1_000_000
            ax.advance(t_ns)
            name = gains[k % len(gains)]
            value = {"PositionErrorTolerance": 1e-4 if k > 2000 else 3.5, "OutputOffset": 0.01 * (k % 7)}.get(name, ax.gains[name])
            ax.write_gain(name, value, t_ns / 1000 + 350.0 + (k % 5) * 25.0)
            ax.advance(t_ns + 490_000)
            seen.append((ax.state, ax.fault_bits, dict(ax.gains), list(mc.bools), mc.bools[mc.bits["PC"]]))
        monkeypatch.undo()
        return ax.trace(), ax.S.copy(), seen

    (trace_a, s_a, seen_a), (trace_b, s_b, seen_b) = scans(True), scans(False)
    assert np.array_equal(trace_a, trace_b) and np.array_equal(s_a, s_b) and seen_a == seen_b
    assert 1000 < folded.count(True) < len(folded)  # most writes stored by the kernel; not the filter's, MaximumSpeed
    assert [k for k, (*_, pc) in enumerate(seen_a) if pc][:1] == [599] and seen_a[-1][:2] == (AXIS_FAULTED, FAULT_BIT_POSITION_ERROR)


def test_modules_can_be_passed_explicitly(motion_project, plant_file):
    path = motion_project(["MSO(Axis1,S);", "XIC(S.DN)MTRJ(Axis1,R,RAMP,10.0,1);"], {"S": MI, "R": MI})
    spec = load_project(path)
    traces = []
    for use_numba in (False, None):
        module = build_module(setup_of(spec).axes, plant_file, use_numba=use_numba)
        ctl = softplc.load(path, modules=[module])
        assert ctl.module("M02AE") is module
        ctl.run_for(0.3)
        traces.append(module.axis("Axis1").trace())
    np.testing.assert_allclose(traces[0], traces[1], rtol=1e-9, atol=1e-12)


# ---- what the controller sees ------------------------------------------------------------------

def test_report_delay_and_encoder(plant_params, control):
    axes = [ServoAxis(AxisConfig("Axis1", report_delay_s=d), plant_params) for d in (0.0, 0.1)]
    now, late = (run_axis(ax, control, 1.5, actions=[ramp_at(0.0)]) for ax in axes)
    # the report delay is only what the PLC sees: the loop (on the undelayed encoder) is the same
    assert np.array_equal(now[:, :COL["x_plc"]], late[:, :COL["x_plc"]])
    x_plc_now, x_plc_late = now[:, COL["x_plc"]], late[:, COL["x_plc"]]
    assert np.array_equal(x_plc_late[100:], x_plc_now[:-100])  # 0.1 s = 100 rows later
    assert np.all(x_plc_late[:100] == 0.5)
    # GSV ActualPosition is that delayed value
    actual = {a.name: a for a in axes[1].attributes()}["ActualPosition"]
    assert actual.get() == x_plc_late[-1] and axes[1].t_s == pytest.approx(late[-1, COL["t"]])
    # Blue Ox: 0.001 in counts ...
    counts = x_plc_now * 1000.0
    assert np.abs(counts - np.rint(counts)).max() < 1e-9
    # ... 2 ms late: x_plc(t) = x(t - 2 ms) to half a count plus the motion in the 50 µs the
    # interpolating buffer is behind (the rod peaks near 28 in/s in this stick-slip run)
    x = now[:, COL["x"]]
    resid = {lag: np.abs(x_plc_now[lag:] - x[: len(x) - lag]).max() for lag in range(5)}
    assert resid[2] < 0.0005 + 30.0 * 50e-6
    assert all(resid[lag] > 5 * resid[2] for lag in (0, 1, 3, 4))


@pytest.mark.parametrize("bits, lsb", [(16, LSB_16), (12, 20.0 / 4096)])
def test_dac_quantises_the_output(plant_params, control, bits, lsb):
    ax = ServoAxis(AxisConfig("Axis1", dac_bits=bits), plant_params)
    v = run_axis(ax, control, 0.6, actions=[ramp_at(0.0)])[:, COL["V_com"]]
    codes = v / lsb
    assert np.abs(codes - np.rint(codes)).max() < 1e-6
    assert len(np.unique(codes)) > 50 and np.abs(v).max() <= 10.0


def test_ideal_output_is_not_quantised(plant_params, control):
    ax = ServoAxis(AxisConfig("Axis1", dac_bits=0), plant_params)
    v = run_axis(ax, control, 0.3, actions=[ramp_at(0.0)])[:, COL["V_com"]]
    codes = v / LSB_16
    assert np.abs(codes - np.rint(codes)).max() > 0.01


@pytest.mark.parametrize("offset, bits, expected", [(12.0, 16, 10.0 - LSB_16), (-12.0, 16, -10.0), (12.0, 0, 10.0), (-25.0, 0, -10.0)])
def test_output_is_clamped_to_10_v(plant_params, control, offset, bits, expected):
    gains = dict(AxisConfig("Axis1").gains, OutputOffset=offset)
    ax = ServoAxis(AxisConfig("Axis1", dac_bits=bits, gains=gains), plant_params)
    v = run_axis(ax, control, 0.02)[:, COL["V_com"]]
    assert np.all(v[1:] == expected)  # 16 bits: +full scale is one LSB short of +10 V


# ---- axis faults -------------------------------------------------------------------------------

FAULT_RUNGS = [
    "XIC(On)MSO(Axis1,S);",
    "XIC(S.DN)XIC(Go)MAM(Axis1,M,0,3.0,5.0,50.0,50.0);",
    "XIC(Reset)MAFR(Axis1,R);",
    "GSV(AXIS,Axis1,AxisState,St)GSV(AXIS,Axis1,AxisFault,F)GSV(AXIS,Axis1,ServoOutputLevel,Vo);",
]
FAULT_TAGS = {"S": MI, "M": MI, "R": MI, "St": "DINT", "F": "DINT", "Vo": "REAL", "On": "BOOL", "Go": "BOOL", "Reset": "BOOL"}


def _position_error_fault(motion_plc):
    ctl = motion_plc(FAULT_RUNGS, FAULT_TAGS, axis={"report_delay_s": 0, "attributes": {"PositionErrorTolerance": 0.01}})
    ctl.write("On", 1)
    ctl.run_for(0.05)
    assert ctl.read("St") == SERVO_CONTROL and ctl.read("F") == 0  # holding is well inside 0.01 in
    ctl.write("Go", 1)
    t_go = ctl.time_s
    ctl.run_for(0.2)
    return ctl, t_go


def test_position_error_fault_disables_the_servo(motion_plc):
    ctl, t_go = _position_error_fault(motion_plc)
    assert ctl.read("St") == AXIS_FAULTED
    assert ctl.read("F") & FAULT_BIT_POSITION_ERROR
    assert ctl.read("M.IP") == 0 and ctl.read("M.PC") == 0  # the move was aborted
    assert ctl.mode == "run" and ctl.faults.records == []  # an axis fault, not a controller fault
    tr = ctl.module("M02AE").axis("Axis1").trace()
    after = tr[tr[:, COL["t"]] > t_go]
    last_drive = np.flatnonzero(after[:, COL["V_com"]] != 0.0)[-1]
    assert after[last_drive, COL["t"]] - t_go < 0.1  # tripped early in the move ...
    assert len(after) - last_drive > 100  # ... and 0 V ever since
    assert ctl.read("Vo") == 0.0
    # what tripped it: command - feedback crossed 0.01 in between the last driven sample and the next
    err = np.abs(after[:, COL["x_com"]] - after[:, COL["x_plc"]])
    assert err[: last_drive + 1].max() <= 0.01 + 1e-9 < err[last_drive + 1]


def test_mafr_resets_the_axis_fault(motion_plc):
    ctl, _ = _position_error_fault(motion_plc)
    ctl.write("On", 0)
    ctl.write("Go", 0)
    ctl.write("Reset", 1)
    ctl.run_for(0.02)
    assert ctl.read("R.DN") == 1 and ctl.read("R.ER") == 0
    assert ctl.read("St") == AXIS_READY and ctl.read("F") == 0


def test_mso_after_mafr_servos_again(motion_plc):
    ctl, _ = _position_error_fault(motion_plc)
    ctl.write("On", 0)
    ctl.write("Go", 0)
    ctl.write("Reset", 1)
    ctl.run_for(0.02)
    ctl.write("On", 1)
    ctl.run_for(0.05)
    assert ctl.read("S.DN") == 1
    assert ctl.read("St") == SERVO_CONTROL and ctl.read("F") == 0


PLANT_RUNGS = [
    "MSO(Axis1,S);",
    "XIC(S.DN)MTRJ(Axis1,R,RAMP,10.0,1);",
    "GSV(AXIS,Axis1,AxisState,St)GSV(AXIS,Axis1,ServoOutputLevel,Vo);",
    "OTE(Lamp);",
]
PLANT_TAGS = {"S": MI, "R": MI, "St": "DINT", "Vo": "REAL", "Lamp": "BOOL"}


def _assert_plant_major_fault(ctl):
    assert ctl.mode == "faulted"
    (rec,) = [r for r in ctl.faults.records if r.major]
    assert (rec.type, rec.code) == (3, 16)
    assert "M02AE" in rec.message and "non-finite" in rec.message
    ax = ctl.module("M02AE").axis("Axis1")
    assert ax.state == AXIS_FAULTED and ax.fault_bits & FAULT_BIT_PLANT
    t = ctl.time_s
    ctl.run_for(0.05)  # a faulted controller keeps its clock; nothing escapes
    assert ctl.time_s == pytest.approx(t + 0.05) and len(ctl.faults.records) == 1
    return ax


def test_plant_nan_is_a_major_fault(motion_plc, control):
    ctl = motion_plc(PLANT_RUNGS, PLANT_TAGS)
    ctl.run_for(0.3)
    assert ctl.read("St") == SERVO_CONTROL
    ax = ctl.module("M02AE").axis("Axis1")
    ax.S[P1] = math.nan  # the chamber pressure turns NaN: the next plant step cannot be taken
    ctl.run_for(0.1)
    ax = _assert_plant_major_fault(ctl)
    assert ax.plant_fault and "t = 0.3" in ax.plant_fault
    mc = control()
    ax.execute_mafr(mc, ctl.time_s * 1e6)  # a numerical blow-up cannot be reset
    assert mc.bools[mc.bits["ER"]] == 1 and mc.dints[mc.err] == ERR_AXIS_FAULTED


def test_absurd_plant_parameters_blow_up_into_a_major_fault(motion_plc, plant_file, tmp_path):
    # a 1 ns spool time constant: the explicit Euler spool (h/tau = 5e4) diverges within ms
    text = plant_file.read_text()
    bad = text.replace("spool_time_constant: {value: 0.00096", "spool_time_constant: {value: 1.0e-9")
    assert bad != text
    (tmp_path / "stiff_valve.yaml").write_text(bad)
    ctl = motion_plc(PLANT_RUNGS, PLANT_TAGS, plant="stiff_valve.yaml")
    ctl.run_for(0.5)
    _assert_plant_major_fault(ctl)
    assert ctl.faults.records[0].time_s < 0.05


def test_plant_fault_leaves_the_output_at_0_v(motion_plc):
    ctl = motion_plc(PLANT_RUNGS, {**PLANT_TAGS, "Vcom": {"type": "REAL", "alias": "Axis1.V_com"}})
    ctl.run_for(0.3)
    ax = ctl.module("M02AE").axis("Axis1")
    assert ax.S[L.V_OUT_V] != 0.0  # it is working hard on the ramp
    ax.S[P1] = math.nan
    ctl.run_for(0.1)
    assert ctl.mode == "faulted"
    level = {a.name: a for a in ax.attributes()}["ServoOutputLevel"]
    point = ctl.image.values[ctl.image.find("Axis1.V_com").index]
    assert level.get() == 0.0 and point == 0.0


# ---- against SIM8 ------------------------------------------------------------------------------

SIM8_AXIS = {"coarse_update_us": 200, "output_filter": "euler", "dac_bits": 0, "report_delay_s": 0.0, "stop_in": 4.6}
COMPARED = ("x", "dx", "x_com", "dx_com", "P1", "P2", "V_com")  # SIM8's x_PLC is a 3 ms PLC copy, its Q the previous step's


@pytest.fixture(scope="module")
def sim8_table(sim8, plant_params):
    """SIM8's own PI ramp (pure Python, ~2 s): the reference of both tests below, computed once
    (deterministic; the tests only read it)."""
    base = sim8.simulate("pid", "ramp", 10.0, params=plant_params)  # t_max = 7/10 + 1.8 = 2.5 s
    return {c: np.asarray(base[c]) for c in ("t",) + COMPARED}


@pytest.mark.slow  # the SIM8 port side by side (system test)
def test_sim8_pi_ramp_same_instants(sim8_table, plant_params, control):
    """The axis configured as SIM8's M02AE (coarse = servo = 200 µs, SIM8's Euler output filter,
    ideal DAC, no report delay, the 4.6 in short-stroke stop, Table 10 gains), servo on and the
    ramp started at t = 0 exactly as SIM8 does.

    Everything but the valve-flow solve is then the same arithmetic in the same order.  SIM8
    bisects the flow 20 times (resolved to ~1e-3 relative near the null band, see
    test_sim8_baseline.py) where softplc solves it exactly; in closed loop that leaves, over the
    whole 2.5 s, |dx| ~ 2e-7 in, |d(dx)| ~ 6e-6 in/s, |dP| ~ 1e-5 psi, and identical encoder
    counts, hence identical commands and volts (to 1e-14 V).  The bounds keep a ~50x margin and
    still sit far below what a modelling difference makes: one stick/slip decision taken a step
    apart moves x by ~1e-4 in and the output by a DAC-sized 1e-3 V.
    """
    ref = sim8_table
    cfg = AxisConfig("Axis1", **SIM8_AXIS)
    ax = ServoAxis(cfg, plant_params)
    tr = run_axis(ax, control, 2.5, actions=[(0.0, lambda a, mc, t_us: a.execute_mtrj(mc, 0.0, "RAMP", 10.0, 1))])
    assert tr.shape[0] == len(ref["t"]) - 1  # SIM8 also records t = 0
    assert np.array_equal(tr[:, COL["t"]], ref["t"][1:])
    tol = {"x": 1e-5, "dx": 3e-4, "x_com": 1e-12, "dx_com": 1e-12, "P1": 5e-4, "P2": 5e-4, "V_com": 1e-9}
    for c in COMPARED:
        diff = np.abs(tr[:, COL[c]] - ref[c][1:]).max()
        assert diff < tol[c], f"{c}: max |softplc - SIM8| = {diff:g}"
    assert np.abs(ref["x_com"] - ref["x"]).max() > 0.5  # a real tracking transient, not a trivial agreement


@pytest.mark.slow  # the SIM8 port side by side (system test)
def test_sim8_pi_ramp_through_the_controller(sim8_table, motion_plc):
    """The same loop run by ladder: MSO and MTRJ in the first scan.  The ramp now starts at the
    MTRJ's emulated instant t0 = the MSO's cost (100 µs), half a servo period off SIM8's start,
    so the softplc run is compared at t + t0 (sampled every 50 µs).  The residual difference is
    the servo sampling phase: the loop samples the ramp at 200 µs instants that now fall 100 µs
    into SIM8's, i.e. a command up to 10 in/s x 100 µs = 0.001 in apart at any servo update.
    Measured: |dx| <= 4e-4 in, RMS 1e-4 in; tracking-error RMS equal to 0.2 %.  The bounds are
    the command's own phase difference (1e-3 in) for x, and 1 % for the RMS error.
    """
    ref = sim8_table
    ctl = motion_plc(["MSO(Axis1,S)MTRJ(Axis1,R,RAMP,10.0,1);"], {"S": MI, "R": MI}, axis={**SIM8_AXIS, "sample_period_us": 50})
    t0_us = next(s.cost.true_us for s in ctl.sites if s.mnemonic == "MSO")
    ax = ctl.module("M02AE").axis("Axis1")
    ctl.run_for(2.5 + 2 * t0_us * 1e-6)
    assert ctl.read("R.PC") == 1
    moving = next(s for s in ax.plan.segments if s.a_in_s2 != 0.0)
    assert moving.t0_s == pytest.approx(t0_us * 1e-6, abs=1e-12)  # the ramp started at the MTRJ's instant
    tr = ax.trace()
    rows = np.rint((ref["t"][1:] + t0_us * 1e-6) / 50e-6).astype(int) - 1
    shifted = tr[rows]
    assert np.allclose(shifted[:, COL["t"]] - t0_us * 1e-6, ref["t"][1:], atol=1e-12)
    dx = np.abs(shifted[:, COL["x"]] - ref["x"][1:])
    assert dx.max() < 1e-3 and np.sqrt(np.mean(dx**2)) < 3e-4
    rms = lambda e: np.sqrt(np.mean(e**2))  # noqa: E731
    e_soft = rms(shifted[:, COL["x_com"]] - shifted[:, COL["x"]])
    e_sim8 = rms(ref["x_com"][1:] - ref["x"][1:])
    assert e_soft == pytest.approx(e_sim8, rel=0.01)
    # the overall shape: both reach the 4.0 in plateau and come back to 0.5 in
    for sel in (slice(600, 1000), slice(2200, 2500)):
        assert np.abs(shifted[sel, COL["x"]] - ref["x"][1:][sel]).max() < 1e-3
