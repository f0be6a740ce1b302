"""`softplc experiment seed002`: the cases, the plant variants, the step metrics, the measured
trends on a reduced case set, the same results.json bytes for --jobs 1 and 2, the report and
progress bar, and bad input (exit 2, one line)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from softplc.apps.cli import main
from softplc.apps.experiments import seed002 as s2
from softplc.apps.experiments import seed002_protocol as protocol
from softplc.motion.axis_vectors import COL, TRACE_COLUMNS
from softplc.plant.params import load_plant_params

ROOT = Path(__file__).resolve().parents[3]
RIG = ROOT / "plant" / "seed002_rig.yaml"

# the reduced set: experimental gains, 0.5 kg at 3, 5, 6 bar and 2.5 kg at 5 bar, 1.5 s each
REDUCED = {"gains": "experimental", "loads": "2.5", "supplies": "3,6", "duration_s": 1.5, "progress": None}


def test_cases_share_the_base_and_are_sorted():
    cases = s2.cases(["experimental", "simulation"], (0.5, 2.5, 5.0), (3.0, 4.0, 6.0))
    assert len(cases) == 12 and cases[0] == s2.Case("experimental", 0.5, 3.0)
    assert [(c.load_kg, c.supply_bar) for c in cases[:6]] == [(0.5, 3.0), (0.5, 4.0), (0.5, 5.0), (0.5, 6.0), (2.5, 5.0), (5.0, 5.0)]
    assert s2.case_name(cases[4]) == "experimental_2.5kg_5bar"


def test_plant_variant_units():
    base = load_plant_params(RIG)
    assert base.mass_lb_s2_in == pytest.approx(s2.plant_variant(base, 0.5, 5.0).mass_lb_s2_in, rel=1e-4)  # the rig: 0.5 kg
    assert s2.plant_variant(base, 0.5, 5.0).p_supply_psia == pytest.approx(base.p_supply_psia, abs=0.01)   # the rig: 5 bar gauge
    v = s2.plant_variant(base, 5.0, 3.0)
    assert v.mass_lb_s2_in * protocol.KG_PER_LB_S2_IN == pytest.approx(5.0)
    assert (v.p_supply_psia - base.p_atm_psia) * protocol.PA_PER_PSI == pytest.approx(3e5)
    assert v.stiction_lb == base.stiction_lb and v.valve_model == base.valve_model


def _trace(t, x_mm):
    tr = np.zeros((len(t), len(TRACE_COLUMNS)))
    tr[:, COL["t"]], tr[:, COL["x"]] = t, np.asarray(x_mm) / 25.4
    return tr


def test_step_metrics_on_a_known_response():
    t = np.arange(1, 3001) * 1e-3
    x = 200.0 * (1.0 - np.exp(-t / 0.1))                 # first order, tau 0.1 s: 10-90 % in tau*ln 9
    m = s2.step_metrics(_trace(t, x), 0.0, 200.0)
    assert m["rise_time_s"] == pytest.approx(0.1 * np.log(9.0), abs=2e-3)
    assert m["overshoot_mm"] == 0.0 and m["final_error_mm"] == pytest.approx(0.0, abs=1e-6)
    assert m["time_to_band_s"] == pytest.approx(-0.1 * np.log(0.02), abs=2e-3) == m["settling_time_s"]
    over = s2.step_metrics(_trace(t, x + 30.0 * np.exp(-((t - 0.5) / 0.05) ** 2)), 0.0, 200.0)
    assert over["overshoot_mm"] == pytest.approx(30.0 - 200.0 * np.exp(-5.0), abs=0.01) and over["settling_time_s"] > 0.55
    stuck = s2.step_metrics(_trace(t, np.minimum(x, 150.0)), 0.0, 200.0)
    assert stuck["t90_s"] is None and stuck["rise_time_s"] is None and stuck["settling_time_s"] is None
    assert stuck["final_error_mm"] == pytest.approx(50.0) and stuck["final_error_pct"] == pytest.approx(25.0)


@pytest.fixture(scope="module")
def reduced(tmp_path_factory):
    d = tmp_path_factory.mktemp("seed002")
    one = s2.run_seed002(d / "j1", jobs=1, report=False, **REDUCED)
    two = s2.run_seed002(d / "j2", jobs=2, report=False, **REDUCED)
    return d, one, two


def test_same_bytes_for_jobs_1_and_2(reduced):
    d, one, two = reduced
    assert one == two
    assert (d / "j1" / "results.json").read_bytes() == (d / "j2" / "results.json").read_bytes()
    name = "experimental_2.5kg_5bar.csv"
    assert (d / "j1" / "traces" / name).read_bytes() == (d / "j2" / "traces" / name).read_bytes()
    rows = json.loads((d / "j1" / "results.json").read_text(encoding="utf-8"))
    assert [(r["load_kg"], r["supply_bar"]) for r in rows] == [(0.5, 3.0), (0.5, 5.0), (0.5, 6.0), (2.5, 5.0)]
    for r in rows:
        assert set(protocol.RESULT_KEYS) <= set(r)
        assert (r["kp"], r["ki"], r["kd"]) == protocol.GAINS["experimental"] and r["x0_mm"] == 20.0 and r["target_mm"] == 200.0
        assert r["controller_mode"] == "run" and r["faults"] == 0 and r["pid_overlaps"] == 0 and r["hard_stop_hits"] == 0


def test_measured_trends(reduced):
    _, rows, _ = reduced
    by = {(r["load_kg"], r["supply_bar"]): r for r in rows}
    light = [by[(0.5, p)] for p in (3.0, 5.0, 6.0)]
    # the rise time falls as the supply pressure rises (the paper's Fig 7 trend)
    rises = [r["rise_time_s"] for r in light]
    assert rises[0] > rises[1] > rises[2] and 0.1 < rises[2] and rises[0] < 0.4
    # 0.5 kg: no overshoot beyond 1 mm; after 1.5 s short of the target by less than 4 % of the move (the
    # valves' dead zone and the friction hold it there while the slow integral builds; at 3 bar it creeps on)
    for r in light:
        assert r["overshoot_mm"] < 1.0 and 0.0 <= r["final_error_mm"] < 8.0 and r["final_error_pct"] < 4.0
    assert by[(0.5, 5.0)]["final_error_mm"] < 0.025 * 180.0 and by[(0.5, 5.0)]["final_ripple_mm"] == 0.0
    # the heavier load overshoots (the paper's experiment shows none, and a longer rise time: report)
    heavy = by[(2.5, 5.0)]
    assert heavy["overshoot_mm"] > 10.0 and heavy["rise_time_s"] < by[(0.5, 5.0)]["rise_time_s"]
    assert abs(heavy["final_error_mm"]) < 10.0


def test_cli_writes_report_figures_and_progress(tmp_path, capsys):
    out = tmp_path / "s2"
    argv = ["experiment", "seed002", "--out", str(out), "--gains", "experimental", "--loads", "2.5", "--supplies", "6",
            "--duration", "1", "--jobs", "1"]
    assert main(argv) == 0
    captured = capsys.readouterr()
    lines = [ln for ln in captured.err.splitlines() if ln.startswith("seed002 [")]
    assert len(lines) == 3 and "3/3" in lines[-1] and "Traceback" not in captured.err
    assert "3 runs" in captured.out
    report = (out / "report.md").read_text(encoding="utf-8")
    assert "## Beside the paper" in report and "## Where and why the numbers differ" in report and "88 Nl/min" in report
    assert "--duration 1" in report
    for png in ("step.png", "loads_experimental.png", "supplies_experimental.png", "rise_times.png"):
        assert (out / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", png
        assert f"]({png})" in report


@pytest.mark.parametrize("args, message", [
    (["--gains", "tuned"], "unknown gain set 'tuned'"),
    (["--loads", "heavy"], "'heavy' is not a number"),
    (["--loads", "-1"], "outside (0, 100] kg"),
    (["--supplies", "3,,4"], "empty value"),
    (["--supplies", "12"], "outside (0, 10] bar"),
    (["--duration", "0.1"], "--duration: 0.1 s is outside"),
    (["--jobs", "0"], "--jobs must be >= 1"),
    (["--plant", "no_such_rig.yaml"], "plant file 'no_such_rig.yaml' not found"),
])
def test_bad_input_exits_2_with_one_line(tmp_path, capsys, args, message):
    out = tmp_path / "s2"
    assert main(["experiment", "seed002", "--out", str(out), *args]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and message in lines[0] and lines[0].startswith("softplc: "), captured.err
    assert not out.exists()


def test_bad_out_exits_2_with_one_line(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x", encoding="utf-8")
    for out in (blocker, blocker / "sub"):
        assert main(["experiment", "seed002", "--out", str(out), "--gains", "experimental", "--loads", "0.5", "--supplies", "5"]) == 2
        lines = capsys.readouterr().err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("softplc: --out: ") and str(blocker) in lines[0], lines


@pytest.mark.parametrize("argv, message", [
    (["--gains", "simulation"], "the following arguments are required: --out"),
    (["--out", "x", "--duration", "nan"], "--duration: 'nan' is not a finite number"),
])
def test_bad_option_exits_2_with_one_line(capsys, argv, message):
    with pytest.raises(SystemExit) as exc:
        main(["experiment", "seed002", *argv])
    assert exc.value.code == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("softplc experiment seed002: ") and message in lines[0], lines


def test_unknown_option_exits_2(capsys):
    """Unknown arguments are the top-level parser's (argparse usage and error), as for every command."""
    with pytest.raises(SystemExit) as exc:
        main(["experiment", "seed002", "--out", "x", "--speed", "2"])
    assert exc.value.code == 2
    assert "unrecognized arguments: --speed 2" in capsys.readouterr().err


def test_the_simulation_gains_settle_on_the_papers_simulation_model(tmp_path):
    """Without --plant the simulation gains run on plant/seed002_paper_model.yaml (static valves,
    the exact position), the experimental ones on the rig file (valve lag, 12-bit ADC)."""
    rows = s2.run_seed002(tmp_path, gains="simulation,experimental", loads="0.5", supplies="5", jobs=1, report=False,
                          progress=None)
    by = {r["gains"]: r for r in rows}
    sim, exp = by["simulation"], by["experimental"]
    assert (sim["plant"], exp["plant"]) == ("seed002_paper_model.yaml", "seed002_rig.yaml")
    assert sim["settling_time_s"] is not None and sim["settling_time_s"] < 1.5
    assert sim["overshoot_mm"] < 2.0 and abs(sim["final_error_pct"]) < 1.0 and sim["final_ripple_mm"] == 0.0
    assert 0.5 < sim["t90_s"] < 1.0  # the paper: 0.55 s to the target (report: why slower here)
