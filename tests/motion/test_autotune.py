"""MRAT / MAAT, the M02AE's auto-tune (softplc.motion.autotune): the tuning move's measurements
against the simulated plant's own trace, the gain formulas and their damping-factor dependence,
the control bits across scans, the unhappy paths' error codes and TuneStatus, determinism; the
axis polarity (ServoPolarityBits) MRAT detects, and its effect on the positions and the loop."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import softplc
from softplc.motion import autotune
from softplc.motion.axis import (
    AXIS_FAULTED,
    AXIS_READY,
    DEFAULT_GAINS,
    ERR_AXIS_FAULTED,
    ERR_EXECUTION_COLLISION,
    ERR_SERVO_OFF,
    ERR_SERVO_ON,
    ERR_TUNE,
    FAULT_BIT_POSITION_ERROR,
    SERVO_CONTROL,
    AxisConfig,
    ServoAxis,
)
from softplc.motion.axis_vectors import COL

ROOT = Path(__file__).resolve().parents[2]
MS = 1_000_000  # ns


@pytest.fixture(scope="module")
def plant():
    from softplc.plant import load_plant_params

    return load_plant_params(ROOT / "plant" / "festo_dng50_mpye5.yaml")  # the examples' plant


def make_axis(plant, x0_in: float = 1.3, **attributes: float) -> ServoAxis:
    """An axis whose AXIS attributes start as `attributes` (the project's `attributes:`)."""
    return ServoAxis(AxisConfig("Axis1", x0_in=x0_in, gains=DEFAULT_GAINS | attributes), plant)


def run_until_tuned(ax: ServoAxis, step_ms: int = 1, limit_ms: int = 3000) -> int:
    """Advance in step_ms spans until the tuning ends; the ms reached."""
    t = 0
    while ax.tune_mc is not None and t < limit_ms:
        t += step_ms
        ax.advance(t * MS)
    return t


def tuned(plant, control, **inputs):
    ax, mc = make_axis(plant, **inputs), control()
    ax.execute_mrat(mc, 0.0)
    run_until_tuned(ax)
    return ax, mc


def bits(mc) -> dict:
    return {b: mc.bools[mc.bits[b]] for b in ("DN", "ER", "PC", "IP")} | {"ERR": mc.dints[mc.err]}


# ---- the tuning move on the plant -----------------------------------------------------------------

def test_tuning_move_measures_the_plant(plant, control):
    ax, mc = tuned(plant, control)  # 3 V forward to 10 in/s, within 3 in
    assert ax.tune_status == autotune.TUNE_SUCCESS and ax.state == AXIS_READY
    assert bits(mc) == {"DN": 1, "ER": 0, "PC": 1, "IP": 0, "ERR": 0}
    r = ax.tune_results
    tr = ax.trace()
    t, v, volts = tr[:, COL["t"]], tr[:, COL["dx"]], tr[:, COL["V_com"]]
    # the output: +3 V, then -3 V, then 0 (16-bit DAC)
    on = np.flatnonzero(volts > 2.99)
    off = np.flatnonzero(volts < -2.99)
    assert on[0] == 0 and off[0] == on[-1] + 1 and np.all(volts[off[-1] + 1:] == 0.0)
    # the acceleration time: the plant's velocity reaches 10 in/s, seen later by the module: its 4 ms
    # encoder difference is the mean velocity 2 ms ago, the encoder 1-2 ms late (docs/motion.md)
    plant_reach = t[np.flatnonzero(v >= 10.0)[0]]
    assert plant_reach < r["TuneAccelerationTime"] <= plant_reach + 0.005
    assert r["TuneAcceleration"] == pytest.approx(10.0 / r["TuneAccelerationTime"])
    # the speed scaling: 3 V over the plant's mean velocity on the cruise (from the accel's end to the reversal)
    cruise = (t > r["TuneAccelerationTime"]) & (t <= t[off[0]])
    assert r["TuneSpeedScaling"] == pytest.approx(3000.0 / v[cruise].mean(), rel=0.05)
    # the deceleration: the reversal to rest
    assert t[off[-1]] - t[off[0]] == pytest.approx(r["TuneDecelerationTime"], abs=0.002)
    stopped = off[0] + np.flatnonzero(v[off[0]:] <= 0.0)[0]  # the plant at rest: the module sees it up to 5 ms later
    assert 0 <= off[-1] - stopped <= 5
    # the rise time: 63.2 % of the mean cruise speed
    v_mean = 3000.0 / r["TuneSpeedScaling"]
    assert t[np.flatnonzero(v >= 0.632 * v_mean)[0]] == pytest.approx(r["TuneRiseTime"], abs=0.004)
    assert r["TuneVelocityBandwidth"] == pytest.approx(1.0 / (2.0 * math.pi * r["TuneRiseTime"]))
    assert ax.gains["PositionServoBandwidth"] == pytest.approx(0.25 / 0.8**2 * r["TuneVelocityBandwidth"])
    # the travel: half the limit and the stop, within the limit; the axis at rest, servo off
    travel = tr[-1, COL["x"]] - 1.3
    assert 1.5 < travel < 3.0


def test_reverse_direction(plant, control):
    ax, _ = tuned(plant, control, x0_in=4.0, TuningDirection=1.0)
    assert ax.tune_status == autotune.TUNE_SUCCESS
    tr = ax.trace()
    assert tr[0, COL["V_com"]] < -2.99 and tr[-1, COL["x"]] < 4.0 - 1.5
    assert ax.tune_results["TuneSpeedScaling"] > 0.0 and ax.tune_results["TuneAcceleration"] > 0.0


# ---- the gains --------------------------------------------------------------------------------

def test_gain_formulas():
    results = {"TuneSpeedScaling": 300.0, "TuneAcceleration": 200.0, "TuneDeceleration": 300.0}
    gains = {"OutputScaling": 1000.0, "DampingFactor": 0.8, "PositionServoBandwidth": 1.5, "TuningSpeed": 10.0}
    g = autotune.tuned_gains(results, gains, integrator_ratio=0.25)
    s, ks = 0.3, 1000.0  # V per in/s; eq 31: V = Ks·(4·Kp·e + 4·Ki·∫e + Kvf/100·v/250)
    assert 4.0 * g["PositionProportionalGain"] * ks / s == pytest.approx(2.0 * math.pi * 1.5)  # the loop's crossover
    assert g["PositionIntegralGain"] / g["PositionProportionalGain"] == pytest.approx(2.0 * math.pi * 0.25 / 0.64 * 1.5)
    assert g["VelocityFeedforwardGain"] / 100.0 * ks / 250.0 == pytest.approx(s)  # 100 % of the drive's scaling
    assert (g["MaximumSpeed"], g["MaximumAcceleration"], g["MaximumDeceleration"]) == (10.0, 200.0, 300.0)
    assert autotune.tuned_gains(results, gains, integrator_ratio=0.0)["PositionIntegralGain"] == 0.0
    # the output is the same whatever OutputScaling: the gains scale by 1 / Ks
    g2 = autotune.tuned_gains(results, gains | {"OutputScaling": 250.0}, integrator_ratio=0.25)
    for name in ("PositionProportionalGain", "PositionIntegralGain", "VelocityFeedforwardGain"):
        assert g2[name] * 250.0 == pytest.approx(g[name] * 1000.0)


@pytest.mark.parametrize("name, value", [("TuningTravelLimit", 0.0), ("TuningSpeed", -1.0), ("TuningTorque", 0.0),
                                         ("TuningTorque", 101.0), ("TuningDirection", 2.0), ("DampingFactor", 0.4),
                                         ("DampingFactor", 2.5), ("DampingFactor", math.nan)])
def test_inputs_out_of_range_are_a_configuration_fault(plant, control, name, value):
    ax, mc = make_axis(plant, **{name: value}), control()
    ax.execute_mrat(mc, 0.0)
    assert ax.tune_status == autotune.TUNE_CONFIGURATION and ax.state == AXIS_READY
    assert bits(mc) == {"DN": 0, "ER": 1, "PC": 0, "IP": 0, "ERR": ERR_TUNE}


def test_damping_factor_dependence(plant, control):
    """The same move measures the same plant; the bandwidth falls as 1/Z², Kp with it, Ki as 1/Z⁶
    (Kp times the integrator bandwidth, itself 0.25/Z² of the position bandwidth)."""
    runs = {}
    for z in (0.8, 1.0):
        ax, _ = tuned(plant, control, DampingFactor=z)
        mc = control()
        ax.execute_maat(mc, ax.t_s * 1e6)
        ax.advance(ax.t_ns + MS)
        assert bits(mc) == {"DN": 1, "ER": 0, "PC": 1, "IP": 0, "ERR": 0}
        runs[z] = (dict(ax.tune_results), dict(ax.gains))
    (r8, g8), (r1, g1) = runs[0.8], runs[1.0]
    assert r8 == r1
    assert g1["PositionServoBandwidth"] / g8["PositionServoBandwidth"] == pytest.approx(0.64)
    assert g1["PositionProportionalGain"] / g8["PositionProportionalGain"] == pytest.approx(0.64)
    assert g1["PositionIntegralGain"] / g8["PositionIntegralGain"] == pytest.approx(0.64**3)
    assert g1["VelocityFeedforwardGain"] == g8["VelocityFeedforwardGain"]


def test_a_softened_bandwidth_gives_softer_gains(plant, control):
    ax, _ = tuned(plant, control)
    full = autotune.tuned_gains(ax.tune_results, ax.gains, 0.25)
    ax.gains["PositionServoBandwidth"] /= 2.0  # an SSV before MAAT (1784-UM003A p347)
    ax.execute_maat(control(), ax.t_s * 1e6)
    ax.advance(ax.t_ns + MS)
    assert ax.gains["PositionProportionalGain"] == pytest.approx(full["PositionProportionalGain"] / 2.0)


# ---- unhappy paths ----------------------------------------------------------------------------

def test_mrat_and_maat_need_the_servo_off(plant, control):
    ax = make_axis(plant)
    ax.execute_mso(control(), 0.0)
    for method in (ax.execute_mrat, ax.execute_maat):
        mc = control()
        method(mc, 1000.0)
        assert bits(mc)["ER"] == 1 and bits(mc)["ERR"] == ERR_SERVO_ON
    ax.execute_msf(control(), 2000.0)
    ax.execute_mdo(control(), 3000.0, 1.0)  # a direct drive is on too
    mc = control()
    ax.execute_mrat(mc, 4000.0)
    assert bits(mc)["ERR"] == ERR_SERVO_ON
    ax.state = AXIS_FAULTED
    ax.execute_mrat(mc, 5000.0)
    assert bits(mc)["ERR"] == ERR_AXIS_FAULTED


def test_maat_without_a_successful_tune(plant, control):
    ax, mc = make_axis(plant), control()
    ax.execute_maat(mc, 0.0)
    assert bits(mc) == {"DN": 0, "ER": 1, "PC": 0, "IP": 0, "ERR": ERR_TUNE}
    before = dict(ax.gains)
    ax, _ = tuned(plant, control, TuningTravelLimit=0.3)  # a failed tune leaves nothing to apply
    ax.execute_maat(mc, ax.t_s * 1e6)
    assert bits(mc)["ERR"] == ERR_TUNE and ax.gains["PositionProportionalGain"] == before["PositionProportionalGain"]


@pytest.mark.parametrize("limit_in", [0.1, 0.3])
def test_travel_limit(plant, control, limit_in):
    """0.1 in: 10 in/s is not reached within half the limit, the move ends there; 0.3 in: it is,
    but the stop overruns the limit."""
    ax, mc = tuned(plant, control, TuningTravelLimit=limit_in)
    assert ax.tune_status == autotune.TUNE_TRAVEL_LIMIT and ax.state == AXIS_READY
    assert bits(mc) == {"DN": 0, "ER": 1, "PC": 0, "IP": 0, "ERR": ERR_TUNE}
    assert ax.tune_results["TuneSpeedScaling"] == 0.0
    tr = ax.trace()
    travel, volts = tr[:, COL["x"]] - 1.3, tr[:, COL["V_com"]]
    last_on = np.flatnonzero(volts != 0.0)[-1]
    reached = np.flatnonzero(travel >= (limit_in / 2 if limit_in == 0.1 else limit_in))[0]
    assert 0 <= last_on - reached <= 3  # off at the sample that sees it (the encoder: 1-2 ms late)
    assert (volts[last_on] > 0.0) == (limit_in == 0.1)  # accelerating, or stopping


def test_timeout(plant, control):
    ax, mc = make_axis(plant, TuningTorque=5.0), control()  # 0.5 V: inside the valve's null band, no motion
    ax.config = replace(ax.config, tune_timeout_s=0.2)
    ax.execute_mrat(mc, 0.0)
    assert run_until_tuned(ax) == 201
    assert ax.tune_status == autotune.TUNE_TIMEOUT and bits(mc)["ERR"] == ERR_TUNE


@pytest.mark.parametrize("stop", ["MAS", "MSF", "MDF"])
def test_aborted(plant, control, stop):
    ax, mc = make_axis(plant), control()
    ax.execute_mrat(mc, 0.0)
    ax.advance(30 * MS)
    assert ax.tune_status == autotune.TUNE_IN_PROGRESS and bits(mc) == {"DN": 1, "ER": 0, "PC": 0, "IP": 1, "ERR": 0}
    other = control()
    ax.execute_mso(other, 30_000.0)  # the tuning move owns the output
    assert bits(other)["ERR"] == ERR_EXECUTION_COLLISION
    mam = control()
    ax.execute_mam(mam, 30_000.0, 0, 2.0, 1.0, 10.0, 10.0)
    assert bits(mam)["ERR"] == ERR_SERVO_OFF
    ss = control()
    {"MAS": lambda: ax.execute_mas(ss, 40_500.0, 0.0), "MSF": lambda: ax.execute_msf(ss, 40_500.0),
     "MDF": lambda: ax.execute_mdf(ss, 40_500.0)}[stop]()
    assert bits(ss)["DN"] == 1 and bits(ss)["PC"] == 1
    ax.advance(100 * MS)
    assert ax.tune_status == autotune.TUNE_ABORTED and ax.state == AXIS_READY
    assert bits(mc) == {"DN": 0, "ER": 1, "PC": 0, "IP": 0, "ERR": ERR_TUNE}
    tr = ax.trace()
    assert np.all(tr[tr[:, COL["t"]] > 0.041, COL["V_com"]] == 0.0) and tr[39, COL["V_com"]] > 2.99
    ax.execute_mrat(control(), 100_000.0)  # a new tune may start
    assert ax.tune_status == autotune.TUNE_IN_PROGRESS


def test_a_fault_ends_the_tune(plant, control):
    ax = ServoAxis(AxisConfig("Axis1", x0_in=1.3, stop_in=1.5, overtravel_fault=True), plant)
    mc = control()
    ax.execute_mrat(mc, 0.0)
    run_until_tuned(ax)
    assert ax.state == AXIS_FAULTED and ax.tune_status == autotune.TUNE_DRIVE_FAULT
    assert bits(mc)["ER"] == 1 and bits(mc)["ERR"] == ERR_TUNE


# ---- axis polarity (ServoPolarityBits) ---------------------------------------------------------------

def attribute(ax: ServoAxis, name: str) -> float:
    """What a GSV of the axis's attribute reads now."""
    return next(a for a in ax.attributes() if a.name == name).get()


@pytest.mark.parametrize("polarity", [1, 2])
def test_a_wrong_polarity_ends_the_tune(plant, control, polarity):
    """Bit 0 alone (the counts inverted) or bit 1 alone (the output inverted): the module's +3 V
    moves the axis back as the module sees it; the move ends at the sample that sees it 0.01 in
    back: TuneStatus 6, ER with ERR 14, no results, and MAAT has nothing to apply."""
    ax, mc = tuned(plant, control, ServoPolarityBits=polarity)
    assert ax.tune_status == autotune.TUNE_POLARITY and ax.state == AXIS_READY
    assert bits(mc) == {"DN": 0, "ER": 1, "PC": 0, "IP": 0, "ERR": ERR_TUNE}
    assert set(ax.tune_results.values()) == {0.0}
    tr = ax.trace()
    x, volts = tr[:, COL["x"]], tr[:, COL["V_com"]]
    on = np.flatnonzero(volts != 0.0)
    drive_sign = -1.0 if polarity == 2 else 1.0  # what the drive gets: -3 V with the output inverted
    assert np.all(volts[on] * drive_sign > 2.99) and np.all(volts[on[-1] + 1:] == 0.0)
    seen = (-1.0 if polarity == 1 else 1.0) * (x - 1.3)  # the travel as the module's feedback has it
    reached = np.flatnonzero(np.abs(x - 1.3) >= autotune.POLARITY_TRAVEL_IN)[0]
    assert np.all(np.sign(x[reached:] - 1.3) == drive_sign) and np.all(seen[reached:] < 0.0)  # the plant follows the drive
    assert 0 <= on[-1] - reached <= 3  # off at the sample that sees it (the encoder: 1-2 ms late)
    before = ax.gains["PositionProportionalGain"]
    maat = control()
    ax.execute_maat(maat, ax.t_s * 1e6)
    ax.advance(ax.t_ns + MS)
    assert bits(maat)["ERR"] == ERR_TUNE and ax.gains["PositionProportionalGain"] == before


def test_both_polarities_inverted_cancel(plant, control):
    """ServoPolarityBits 3: the module's forward move is the plant's reverse one, sample for sample:
    the same output, travel and results as a reverse tune with the polarity normal; the positions
    the module reports are the negated ones."""
    inverted, _ = tuned(plant, control, x0_in=4.0, ServoPolarityBits=3)
    normal, _ = tuned(plant, control, x0_in=4.0, TuningDirection=1.0)
    assert inverted.tune_status == normal.tune_status == autotune.TUNE_SUCCESS
    assert inverted.tune_results == normal.tune_results
    assert inverted.gains["PositionServoBandwidth"] == normal.gains["PositionServoBandwidth"]
    a, b = inverted.trace(), normal.trace()
    for col in ("x", "V_com"):
        assert np.array_equal(a[:, COL[col]], b[:, COL[col]])
    assert np.array_equal(a[:, COL["x_plc"]], -b[:, COL["x_plc"]])
    assert b[-1, COL["x"]] < 4.0 - 1.5


def test_the_feedback_polarity_negates_the_positions(plant, control):
    """Bit 0: the plant moves as before (the same output), what the module sees is negated."""
    runs = {}
    for polarity in (0, 1):
        ax = make_axis(plant, ServoPolarityBits=polarity)
        at_rest = attribute(ax, "ActualPosition")
        ax.execute_mdo(control(), 0.0, 2.0)
        ax.advance(300 * MS)
        runs[polarity] = (at_rest, attribute(ax, "ActualPosition"), attribute(ax, "AverageVelocity"), ax.trace())
    (rest0, x0, v0, tr0), (rest1, x1, v1, tr1) = runs[0], runs[1]
    assert (rest0, rest1) == (1.3, -1.3) and x0 > 1.3 and v0 > 0.0
    assert (x1, v1) == (-x0, -v0)
    for col in ("x", "V_com"):
        assert np.array_equal(tr0[:, COL[col]], tr1[:, COL[col]])
    assert np.array_equal(tr0[:, COL["x_plc"]], -tr1[:, COL["x_plc"]])


def closed_loop(plant, control, polarity: int) -> ServoAxis:
    """Servo on at 1.3 in, an incremental move of +1 in at 10 in/s, 2 s."""
    ax = make_axis(plant, ServoPolarityBits=polarity)
    ax.execute_mso(control(), 0.0)
    ax.execute_mam(control(), 10_000.0, 1, 1.0, 10.0, 50.0, 50.0)
    for t_ms in range(1, 2001):
        ax.advance(t_ms * MS)
    return ax


def test_the_polarity_in_the_closed_loop(plant, control):
    """0 follows the move; 2 (the output inverted) sends the drive the negated output and the axis
    goes the other way, to the retract stop; 1 (the feedback inverted) runs away to a position error
    fault; 3 follows the move, physically mirrored (the module's +1 in is the rod's -1 in)."""
    axes = {polarity: closed_loop(plant, control, polarity) for polarity in range(4)}
    traces = {polarity: ax.trace() for polarity, ax in axes.items()}
    x = {polarity: tr[:, COL["x"]] for polarity, tr in traces.items()}
    assert axes[0].state == SERVO_CONTROL and x[0][-1] > 2.1
    v0, v2 = traces[0][:, COL["V_com"]], traces[2][:, COL["V_com"]]
    first = np.flatnonzero(v0 != 0.0)[0]
    assert np.array_equal(x[0][: first + 1], x[2][: first + 1]) and np.array_equal(v2[: first + 1], -v0[: first + 1])
    assert v0[first] > 0.0 and axes[2].state == SERVO_CONTROL and x[2][-1] == 0.0 and x[2].max() == 1.3
    assert axes[1].state == AXIS_FAULTED and axes[1].fault_bits & FAULT_BIT_POSITION_ERROR and x[1][-1] > 2.3
    assert axes[3].state == SERVO_CONTROL and x[3][-1] < 0.5 and x[3].max() == 1.3
    assert attribute(axes[3], "ActualPosition") == pytest.approx(-x[3][-1], abs=0.01)
    assert attribute(axes[3], "ServoOutputLevel") == traces[3][-1, COL["V_com"]]


def test_ladder_polarity(motion_plc):
    """The project's ServoPolarityBits 2: MRAT ends with TuneStatus 6 and ER (ERR 14), MAAT then
    errors; an SSV of 3 before a second MRAT (the axis, at 4 in, has room for the rod's reverse
    move) and it succeeds. GSV reads the attribute as a DINT."""
    rungs = ["XIC(Fix)SSV(AXIS,Axis1,ServoPolarityBits,Bits3);",
             "XIC(Go)MRAT(Axis1,Tune);",
             "XIC(Tune.ER)MAAT(Axis1,Apply);",
             "GSV(AXIS,Axis1,TuneStatus,Status)GSV(AXIS,Axis1,ServoPolarityBits,Bits)GSV(AXIS,Axis1,PositionProportionalGain,Kp);"]
    tags = {"Go": {"type": "BOOL", "value": 1}, "Fix": "BOOL", "Bits3": {"type": "DINT", "value": 3},
            "Tune": "MOTION_INSTRUCTION", "Apply": "MOTION_INSTRUCTION", "Status": "DINT", "Bits": "DINT", "Kp": "REAL"}
    ctl = motion_plc(rungs, tags, axis={"x0_in": 4.0, "attributes": {"ServoPolarityBits": 2}})
    ctl.run_for(0.2)
    assert ctl.read("Status") == autotune.TUNE_POLARITY and ctl.read("Bits") == 2
    assert (ctl.read("Tune.ER"), ctl.read("Tune.ERR")) == (1, ERR_TUNE)
    assert (ctl.read("Apply.ER"), ctl.read("Apply.ERR")) == (1, ERR_TUNE)
    assert ctl.read("Kp") == pytest.approx(DEFAULT_GAINS["PositionProportionalGain"])
    ctl.write("Go", 0)
    ctl.write("Fix", 1)
    ctl.run_for(0.01)
    ctl.write("Go", 1)
    ctl.run_for(0.6)
    assert ctl.read("Bits") == 3 and ctl.read("Status") == autotune.TUNE_SUCCESS and ctl.read("Tune.PC") == 1


# ---- determinism ----------------------------------------------------------------------------------

def test_the_same_tune_however_the_module_is_advanced(plant, control):
    """The move acts on encoder samples at fixed steps: advancing per ms, per 7 ms or at once
    gives the same results and the same trace, bit for bit."""
    outcomes = []
    for step_ms in (1, 7, 400):
        ax, mc = make_axis(plant), control()
        ax.execute_mrat(mc, 250.0)  # mid-step: the move starts at its instant
        run_until_tuned(ax, step_ms)
        ax.advance(400 * MS)
        outcomes.append((dict(ax.tune_results), ax.gains["PositionServoBandwidth"], ax.trace()))
    for results, bandwidth, trace in outcomes[1:]:
        assert results == outcomes[0][0] and bandwidth == outcomes[0][1]
        assert np.array_equal(trace, outcomes[0][2])


# ---- in ladder ------------------------------------------------------------------------------------

def test_ladder_sequence_across_scans(motion_plc):
    rungs = ["XIC(Go)MRAT(Axis1,Tune);",
             "XIC(Tune.PC)MAAT(Axis1,Apply);",
             ("GSV(AXIS,Axis1,TuneStatus,Status)GSV(AXIS,Axis1,PositionProportionalGain,Kp)"
              "GSV(AXIS,Axis1,TuneSpeedScaling,Scaling)GSV(AXIS,Axis1,AxisState,St);")]
    tags = {"Go": "BOOL", "Tune": "MOTION_INSTRUCTION", "Apply": "MOTION_INSTRUCTION", "Status": "DINT", "St": "DINT",
            "Kp": "REAL", "Scaling": "REAL"}
    ctl = motion_plc(rungs, tags, axis={"x0_in": 1.3, "tune_integrator_ratio": 0.0,
                                        "attributes": {"DampingFactor": 0.8, "TuningSpeed": 10.0}})
    ctl.run_for(0.01)
    assert ctl.read("Tune.DN") == 0 and ctl.read("Status") == 0
    ctl.write("Go", 1)
    ctl.run_for(0.01)
    assert [ctl.read(f"Tune.{b}") for b in ("EN", "DN", "IP", "PC", "ER")] == [1, 1, 1, 0, 0]
    assert ctl.read("Status") == autotune.TUNE_IN_PROGRESS and ctl.read("St") == 1  # the module drives the output
    ctl.write("Go", 0)
    ctl.run_for(0.5)
    assert [ctl.read(f"Tune.{b}") for b in ("EN", "DN", "IP", "PC", "ER")] == [0, 1, 0, 1, 0]
    assert ctl.read("Apply.DN") == 1 and ctl.read("Apply.PC") == 1 and ctl.read("Status") == 0
    ax = ctl.module("M02AE").axis("Axis1")
    expected = autotune.tuned_gains(ax.tune_results, ax.gains, 0.0)["PositionProportionalGain"]
    assert ctl.read("Kp") == pytest.approx(expected, rel=1e-6) and ctl.read("Scaling") > 0.0
    assert ax.gains["PositionIntegralGain"] == 0.0  # the project's tune_integrator_ratio: Logix's velocity-drive MAAT
    assert ctl.read("St") == AXIS_READY


def test_example_runs_the_tune_and_the_move():
    traces = []
    for _ in range(2):  # bit-identical runs
        ctl = softplc.load(ROOT / "examples" / "autotune.yaml")
        ctl.run_for(1.0)
        ax = ctl.module("M02AE").axis("Axis1")
        traces.append(ax.trace())
    assert np.array_equal(traces[0], traces[1])
    assert ctl.read("TuneStatus") == 0 and ax.state == 2  # servo on, on the tuned gains, moving home
    for tag, name in (("Kp", "PositionProportionalGain"), ("Ki", "PositionIntegralGain"), ("Kvf", "VelocityFeedforwardGain")):
        assert ctl.read(tag) == pytest.approx(ax.gains[name], rel=1e-6)
    assert ctl.read("Kp") != 0.00086 and ctl.read("Bandwidth") == pytest.approx(ax.gains["PositionServoBandwidth"], rel=1e-6)
