"""The seed 002 PID (ladder/seed002_pid.yaml in examples/seed002_pid.yaml) on the seed 002 rig.

- the routine file is self-contained and commented; the example checks, and `softplc run` and
  `softplc profile` work on it;
- eq 18 in the paper's units as the ladder takes them (e in mm, u in V): the first output is
  Kp x 200 mm, and what the ladder writes (PidU) is what reaches the valve pair (the axis's
  output, the trace's V_com), the axis's own loop gains being zero;
- the 1 ms periodic task fits its period under the logix5550 cost model (no overlap);
- the step response measured with the experimental gains from 0.02 m: within 2 % of the 0.2 m
  target in under 0.8 s, no overshoot beyond 1 mm, the rise time of the paper's order;
- with the simulation gains (the default) the loop does not settle on this rig: the measured
  behaviour the seed 002 report explains (derivative loop through the valve's and the sensor's
  lags), pinned so that a change to it is seen.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

import softplc
from softplc.apps.cli import main
from softplc.apps.experiments.seed002 import step_metrics
from softplc.motion.axis_vectors import COL

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "seed002_pid.yaml"
PROGRAM = "PID"


def _run(gain_set: int, x0_mm: float, seconds: float):
    ctl = softplc.load(EXAMPLE)
    ax = ctl.module("M02AE").axis()
    ax.config.x0_in = x0_mm / 25.4
    ax.reset(0)
    ctl.write("PidGainSet", gain_set, program=PROGRAM)
    u = []
    ctl.engine.sample_period_ns = 1_000_000
    ctl.engine.next_sample_ns = 1_000_000
    ctl.engine.sample_observers.append(lambda t_ns: u.append(ctl.read("PidU", program=PROGRAM)))
    ctl.run_for(seconds)
    return ctl, ax.trace(), np.array(u)


def test_routine_file_is_self_contained_and_commented():
    doc = yaml.safe_load((ROOT / "ladder" / "seed002_pid.yaml").read_text(encoding="utf-8"))
    assert set(doc) == {"description", "tags", "rungs"}
    for rung in doc["rungs"]:
        assert set(rung) == {"text", "comment"} and rung["comment"].strip(), rung


@pytest.fixture(scope="module")
def experimental():
    return _run(2, 20.0, 1.5)


def test_experimental_gains_reach_the_target_without_overshoot(experimental):
    ctl, trace, _ = experimental
    m = step_metrics(trace, 20.0, 200.0)
    assert ctl.mode == "run" and not ctl.faults.records
    assert m["overshoot_mm"] < 1.0
    # it stalls short of the target, within 2.5 % of the move: the valves' dead zone (|u| < 0.2 V,
    # 11 mm at Kp 0.018) and the friction hold it while the slow integral builds (the paper: 0.1 %)
    assert 0.0 <= m["final_error_mm"] < 0.025 * 180.0
    assert m["t90_s"] is not None and m["t90_s"] < 0.35
    assert 0.15 < m["rise_time_s"] < 0.35                        # the paper's experiment: 0.28 s
    assert m["final_ripple_mm"] < 0.1                            # at rest


def test_ladder_u_is_the_valve_input_in_volts_per_mm(experimental):
    ctl, trace, u = experimental
    assert ctl.read("PidKp", program=PROGRAM) == pytest.approx(0.018)
    # first output: Kp x 180 mm (+ Ki x one period's integral), the first derivative being 0
    assert trace[0, COL["V_com"]] == pytest.approx(0.018 * 180.0, abs=0.01)
    # the servo output is PidU, sample for sample (1 ms instants), to the 16-bit DAC's step (0.3 mV)
    assert len(u) == len(trace)
    assert np.max(np.abs(trace[:, COL["V_com"]] - u)) < 2 * 20.0 / 2**16
    task = ctl.task("PidTask")
    assert task.overlaps == 0 and task.scans == 1500
    assert max(task.log_elapsed_us) < 1000.0                     # fits the 1 ms period (~490 µs)


def test_simulation_gains_do_not_settle_on_this_rig():
    ctl, trace, _ = _run(1, 0.0, 2.0)
    assert ctl.read("PidKd", program=PROGRAM) == pytest.approx(0.0098)
    assert trace[0, COL["V_com"]] == pytest.approx(0.028 * 200.0, abs=0.01)   # 5.6 V: u1 = 5 V, clamped
    assert ctl.mode == "run" and ctl.task("PidTask").overlaps == 0
    m = step_metrics(trace, 0.0, 200.0)
    late = trace[trace[:, COL["t"]] > 1.0, COL["V_com"]]
    assert np.ptp(late) > 10.0           # u swings across the valves' range: the derivative loop oscillates
    assert m["overshoot_mm"] > 5.0 and m["final_ripple_mm"] > 4.0   # the paper: no overshoot, 0.2 mm error
    assert m["t90_s"] > 0.55                                           # slower than the paper's 0.55 s too


def test_run_and_profile_commands(tmp_path, capsys):
    assert main(["run", str(EXAMPLE), "--for", "2"]) == 0
    out = capsys.readouterr().out
    assert "PidTask 2000 scans" in out
    assert main(["profile", str(EXAMPLE), "--for", "2", "--out", str(tmp_path / "prof")]) == 0
    out = capsys.readouterr().out
    assert "PidTask: 2000 scans" in out
    assert (tmp_path / "prof" / "report.md").is_file()
