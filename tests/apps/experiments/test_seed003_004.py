"""`softplc experiment seed003|seed004` and the ladder they drive: the tuning convention's tags,
the trajectories the routine generates, the direction-dependent flow-gain compensation, the
friction feedforward's pulse, the metrics, results.json for --jobs 1 and 2 (same bytes), the
PD + FF trend on seed 004's positioning, and bad input (exit 2, one line)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from softplc.apps.cli import main
from softplc.apps.experiments import seed003_004 as s34
from softplc.apps.experiments.seed003_004_protocol import (
    INTERFACE_TAGS,
    PROTOCOLS,
    RESULT_KEYS,
    SEED003,
)
from softplc.project.controller import load

ROOT = Path(__file__).resolve().parents[3]
FINGER = str(ROOT / "examples" / "seed003_finger.yaml")
ROTARY = str(ROOT / "examples" / "seed004_rotary.yaml")


@pytest.fixture(scope="module")
def finger_ctl():
    return load(FINGER)


def test_the_convention_tags_are_controller_scope(finger_ctl):
    for tag in INTERFACE_TAGS:
        finger_ctl.read(tag)   # KeyError if missing


def _one_scan(tags: dict):
    ctl = load(FINGER)
    for k, v in tags.items():
        ctl.write(k, v)
    ctl.run_for(0.001)   # the PD task's first scan, at t = 0
    return ctl


@pytest.mark.parametrize("offset", [0.1, -0.1])
def test_flow_gain_compensation_depends_on_direction(offset):
    """§5.1: u = GainExt*u_c + UExt opening, GainRet*u_c - URet closing."""
    base = {"RefMode": 0, "FfOn": 0, "Kp": 1.0, "Kd": 0.0, "FlowComp": 1, "GainExt": 2.0, "GainRet": 0.5,
            "UExt": 0.3, "URet": 0.1}
    probe = _one_scan({**base, "FlowComp": 0})
    pos = probe.read("Pos", "PD")
    ctl = _one_scan({**base, "Ref": pos + offset})
    err, u = ctl.read("Err"), ctl.read("U")
    assert err == pytest.approx(offset, abs=1e-4)
    expected = 2.0 * err + 0.3 if offset > 0 else 0.5 * err - 0.1
    assert u == pytest.approx(expected, rel=1e-5)
    plain = _one_scan({**base, "FlowComp": 0, "Ref": pos + offset})
    assert plain.read("U") == pytest.approx(err, rel=1e-5)


def test_the_routine_generates_the_papers_trajectories():
    ctl = load(FINGER)
    ctl.write("RefMode", 2)
    ctl.run_for(0.301)   # scans at 0, 2, ..., 300 ms; RefTime counts them
    base, t = ctl.read("RefBase"), ctl.read("RefTime", "PD") - 0.002
    assert ctl.read("Ref") == pytest.approx(base + 2.0 * math.sin(2 * math.pi * 0.5 * t), abs=1e-4)
    step = load(FINGER)
    step.write("RefMode", 1)
    step.run_for(0.011)
    assert step.read("Ref") == pytest.approx(step.read("RefBase") + 2.0, abs=1e-5)


def test_friction_feedforward_pulses_at_the_reference_reversal():
    """Eq 35 on the reference's velocity: at the sine's turning point F^ flips from +F to -F and
    Kf1*dF^/dt puts the air to shift the pressures on the valve in one period."""
    ctl = load(FINGER)
    ctl.write("Kp", 0.0)
    ctl.write("Kd", 0.0)
    ctl.write("FlowComp", 0)
    ctl.write("FfInput", 1)
    uff = []
    ctl.engine.scan_observers.append(lambda task, t: uff.append((t / 1e9, ctl.read("Uff", "PD"), ctl.read("Ff", "PD")))
                                     if task.name == "PdTask" else None)
    ctl.run_for(0.6)     # the sine turns at 0.5 s
    t, u, f = np.array(uff).T
    turn = np.argmin(np.abs(t - 0.5))
    assert f[turn - 10] > 0 > f[turn + 10]
    kf0, kf1, dt = ctl.read("Kf0"), ctl.read("Kf1"), ctl.read("DtS")
    i = int(np.argmin(u))
    assert turn - 10 < i < turn + 10
    assert u[i] == pytest.approx(kf0 * f[i] + kf1 * (f[i] - f[i - 1]) / dt, rel=1e-5)
    assert u[i] < -0.3 and abs(u[i + 2]) < 0.01     # a pulse of tenths of a volt, one period long


def test_tracking_metrics_on_known_records():
    case = SEED003.cases[1]     # sine, 2 mm, 0.5 Hz, 4 s
    t = np.arange(0, 4.0, 0.002)
    ref = 3.0 + 2.0 * np.sin(np.pi * t)
    err = 0.1 * np.cos(np.pi * t)
    rec = np.column_stack([t, ref, ref - err, err, np.full_like(t, 0.5)])
    m = s34.tracking_metrics(rec, case, 0.002)
    assert m["max_error"] == pytest.approx(0.1, abs=1e-4) and m["rms_error"] == pytest.approx(0.1 / math.sqrt(2), rel=1e-3)
    assert m["objective_paper"] == pytest.approx((0.999 * np.mean(np.abs(err)) + 0.001 * 0.25) * 4.0, rel=1e-3)
    pos_case = SEED003.cases[0]  # positioning, 2 mm
    x = 3.0 + 2.0 * (1 - np.exp(-t / 0.1)) + 0.01 * (t > 3.0)
    rec = np.column_stack([t, np.full_like(t, 5.0), x, 5.0 - x, np.zeros_like(t)])
    m = s34.tracking_metrics(rec, pos_case, 0.002)
    assert m["max_steady_error"] == pytest.approx(0.01, abs=1e-3) and m["overshoot"] == pytest.approx(0.01, abs=1e-3)
    assert m["rise_time_s"] == pytest.approx(0.1 * math.log(9), abs=4e-3)


@pytest.fixture(scope="module")
def rotary_positioning(tmp_path_factory):
    d = tmp_path_factory.mktemp("seed004")
    one = s34.run_suite("seed004", d / "j1", cases="positioning", controllers="pd,pd_ff", jobs=1, progress=None, report=False)
    two = s34.run_suite("seed004", d / "j2", cases="positioning", controllers="pd,pd_ff", jobs=2, progress=None, report=False)
    return d, one, two


def test_same_bytes_for_jobs_1_and_2(rotary_positioning):
    d, one, two = rotary_positioning
    assert one == two
    assert (d / "j1" / "results.json").read_bytes() == (d / "j2" / "results.json").read_bytes()
    name = "positioning_pd_ff_hand.csv"
    assert (d / "j1" / "traces" / name).read_bytes() == (d / "j2" / "traces" / name).read_bytes()
    rows = json.loads((d / "j1" / "results.json").read_text(encoding="utf-8"))
    assert [(r["case"], r["controller"], r["gain_set"]) for r in rows] == [
        ("positioning", "pd", "hand"), ("positioning", "pd_ff", "hand"),
        ("positioning", "pd_ff", "de_positioning"), ("positioning", "pd_ff", "ga_positioning")]  # the shipped tuned sets
    for r in rows:
        assert set(RESULT_KEYS) <= set(r) and r["unit"] == "deg" and r["faults"] == 0 and r["overlaps"] == 0


def test_friction_feedforward_improves_rotary_positioning(rotary_positioning):
    """Seed 004 §5.2's trend (0.225 -> 0.107 deg): on this model 0.42 -> 0.24 deg."""
    pd, ff = rotary_positioning[1][:2]
    assert ff["max_steady_error"] < 0.7 * pd["max_steady_error"]
    assert ff["tags"]["FfOn"] == 1 and pd["tags"]["FfOn"] == 0


def test_gain_sets_from_a_file(tmp_path, capsys):
    good = tmp_path / "sets.yaml"
    good.write_text("tuned: {Kp: 0.004, Kd: 0.0}\n", encoding="utf-8")
    sets = s34.load_gain_sets(good, ROTARY)
    assert sets == {"tuned": {"Kp": 0.004, "Kd": 0.0}}
    work = s34.jobs_for(PROTOCOLS["seed004"], ["sine"], ["pd", "pd_ff"], {"hand": {"Kp": 0.005}, **sets}, ROTARY, str(tmp_path))
    assert [(j.controller, j.gain_set) for j in work] == [("pd", "hand"), ("pd", "tuned"), ("pd_ff", "hand"), ("pd_ff", "tuned")]
    bad = tmp_path / "bad.yaml"
    bad.write_text("tuned:\n  Kp: 0.004\n  Nope: 1.0\n", encoding="utf-8")
    assert main(["experiment", "seed004", "--out", str(tmp_path / "o"), "--gain-sets", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"{bad}:3:3" in err[0] and "no controller-scope tag 'Nope'" in err[0]


def test_unknown_case_exits_2_with_one_line(tmp_path, capsys):
    assert main(["experiment", "seed003", "--out", str(tmp_path / "o"), "--cases", "spiral"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "unknown case 'spiral'" in err[0]


def test_plant_option_runs_the_cases_on_another_plant_file(tmp_path, capsys):
    """--plant: the finger's cases on its catalogue-curve variant. The valve's null region passes
    less air near the target, so the PD's sine lags further behind than on the linear valve."""
    catalogue = ROOT / "plant" / "seed003_finger_catalogue.yaml"
    runs = {}
    for name, plant in (("linear", None), ("catalogue", catalogue)):
        rows = s34.run_suite("seed003", tmp_path / name, cases="sine", controllers="pd", plant=plant, jobs=1, progress=None,
                             report=False, tuned=tmp_path / "none.yaml")
        runs[name] = rows[0]
    assert runs["catalogue"]["max_error"] > 1.5 * runs["linear"]["max_error"]
    assert main(["experiment", "seed003", "--out", str(tmp_path / "o"), "--plant", str(tmp_path / "missing.yaml")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--plant: file" in err[0] and "not found" in err[0]


def test_spread_reruns_each_row_at_nearby_amplitudes_and_tuned_takes_a_file(tmp_path, capsys):
    """--spread 3: each row also runs at 1.9, 2.0 and 2.1 mm (no traces); the 2.0 mm run is the
    row's own simulation again, bit for bit. --tuned: the DE-PD row from another file."""
    tuned = tmp_path / "robust.yaml"
    tuned.write_text("de_positioning: {Kp: 2.5, Kd: 0.02}\n", encoding="utf-8")
    out = tmp_path / "o"
    assert main(["experiment", "seed003", "--out", str(out), "--cases", "positioning", "--controllers", "pd_ff",
                 "--tuned", str(tuned), "--spread", "3", "--jobs", "2"]) == 0
    assert "2 runs (and 6 --spread runs)" in capsys.readouterr().out
    rows = json.loads((out / "results.json").read_text(encoding="utf-8"))
    assert [(r["gain_set"], r["tags"]["Kp"]) for r in rows] == [("hand", 3.0), ("de_positioning", 2.5)]
    for r in rows:
        sp = r["spread"]
        assert sp["amplitudes"] == [1.9, 2.0, 2.1]
        for metric in ("max_error", "objective_paper"):
            values = sp[metric]["values"]
            assert values[1] == r[metric] and len(set(values)) == 3
            assert (sp[metric]["min"], sp[metric]["median"], sp[metric]["max"]) == tuple(sorted(values))
    assert sorted(p.name for p in (out / "traces").iterdir()) == ["positioning_pd_ff_de_positioning.csv",
                                                                  "positioning_pd_ff_hand.csv"]
    report = (out / "report.md").read_text(encoding="utf-8")
    assert "--spread 3: every row also ran at 3 amplitudes" in report and "| within 2x at |" in report


@pytest.mark.parametrize("argv, needle", [
    (["--spread", "1"], "--spread: 1 is not from 2 to 101"),
    (["--tuned", "missing.yaml"], "--tuned: file 'missing.yaml' not found"),
])
def test_bad_spread_or_tuned_exits_2_with_one_line(tmp_path, capsys, argv, needle):
    assert main(["experiment", "seed003", "--out", str(tmp_path / "o"), *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0]


def test_tuned_and_plant_find_the_shipped_files_from_any_folder(tmp_path, monkeypatch):
    from softplc.apps.cli import _given_or_shipped
    from softplc.core.resources import shipped

    monkeypatch.chdir(tmp_path)
    assert _given_or_shipped("examples/seed004_tuned_gains.yaml", "--tuned") == str(shipped("examples/seed004_tuned_gains.yaml"))
    assert _given_or_shipped("plant/seed003_finger_catalogue.yaml", "--plant") == str(shipped("plant/seed003_finger_catalogue.yaml"))
    (tmp_path / "examples").mkdir()
    (tmp_path / "examples" / "seed004_tuned_gains.yaml").write_text("de_sine: {Kp: 0.01}\n", encoding="utf-8")
    assert _given_or_shipped("examples/seed004_tuned_gains.yaml", "--tuned") == "examples/seed004_tuned_gains.yaml"  # the user's first
    assert _given_or_shipped(None, "--tuned") is None
