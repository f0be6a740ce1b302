"""`softplc experiment seed001`: the cases, the plant variants, the metrics, the DC_MIN trade-off
(too small: the rod stops short; too large: a limit cycle), the same bytes for any --jobs, the
report, and one-line errors."""

import json
import subprocess
import sys

import numpy as np
import pytest

from softplc.apps.experiments import seed001 as S
from softplc.apps.experiments import seed001_protocol as P
from softplc.apps.experiments.common import run_jobs
from softplc.core.errors import SoftPLCError
from softplc.core.resources import shipped
from softplc.plant.params import load_plant_params

RIG = shipped("plant/seed001_rig.yaml")
PROJECT = shipped(P.PROJECT)


def test_the_cases_cover_tables_4_to_8():
    all_cases = S.cases(list(S.GROUPS))
    by_group = {g: [c for c in all_cases if c.group == g] for g in S.GROUPS}
    assert [len(by_group[g]) for g in S.GROUPS] == [18, 18, 6, 3 * len(P.SWEEP_DC_MIN) * 6]
    assert len({c.name for c in all_cases}) == len(all_cases)
    load = next(c for c in by_group["load"] if c.blind_kpa == 310)
    assert (load.rod_kpa, load.dc_min_extend, load.load_kg) == (339, 41.0, 1.64)
    down = next(c for c in by_group["vertical"] if c.direction == "extend")
    up = next(c for c in by_group["vertical"] if c.direction == "retract")
    assert (down.dc_min_extend, up.dc_min_retract, down.vertical, up.start_mm) == (25.0, 36.0, True, 100.0)
    with pytest.raises(SoftPLCError, match="unknown group 'tables'"):
        S.parse_groups("tables")


def test_plant_variants():
    base = load_plant_params(RIG)
    case = S.Case("vertical", 310, 370, 1.64, "extend", 50.0, 25.0, 36.0, vertical=True)
    p = S.plant_variant(base, case)
    assert p.sol_regulator_blind_psia == pytest.approx(base.p_atm_psia + 310e3 / 6894.757)
    assert p.sol_regulator_rod_psia == pytest.approx(base.p_atm_psia + 370e3 / 6894.757)
    assert p.mass_lb_s2_in * P.KG_PER_LB_S2_IN == pytest.approx(0.20 + 1.64, rel=1e-3)
    assert p.inclination_deg == 90.0 and base.inclination_deg == 0.0


def test_run_metrics_on_a_known_response():
    t = np.arange(0, 8.0005, 0.001)
    x = np.where(t < 1.0, 50.0 * t, 50.0 + 0.05 * np.sin(2 * np.pi * 2 * t))  # ramp to 50, then +-0.05
    m = S.run_metrics(t, x, x + 0.02, 0.0, 50.0)
    assert m["rise_time_s"] == pytest.approx(0.8, abs=2e-3)
    assert m["limit_cycle_mm"] == pytest.approx(0.1, abs=2e-3)
    assert m["overshoot_mm"] == pytest.approx(0.05, abs=1e-3)
    assert m["time_to_band_s"] == pytest.approx(0.998, abs=2e-3)
    assert m["settling_time_s"] == pytest.approx(0.998, abs=2e-3)
    assert m["final_error_mm"] - m["final_error_true_mm"] == pytest.approx(0.02)
    assert m["band_skips"] == 0  # it stays inside the band once there
    square = 50.0 + 0.5 * np.sign(np.sin(2 * np.pi * 3.0 * t))  # +-0.5 mm at 3 Hz, sampled at 12 Hz
    assert S.run_metrics(t, square, square, 0.0, 50.0)["band_skips"] >= 40  # every half period crosses it


def test_dc_min_too_small_stops_short_and_too_large_limit_cycles(tmp_path):
    (tmp_path / "traces").mkdir()
    jobs = [(S.Case("sweep", 310, 339, 0.0, d, 50.0, dc, dc), PROJECT, RIG, tmp_path)
            for dc in (20.0, 80.0) for d in ("extend", "retract")]
    rows = []
    run_jobs(jobs, S.run_one, 2, rows.append, lambda mapper: None)
    small = [r for r in rows if r["dc_min_extend_pct"] == 20.0]
    large = [r for r in rows if r["dc_min_extend_pct"] == 80.0]
    for r in small:  # under the valve's 25 % no-flow limit: stuck outside the band, at rest
        assert r["time_to_band_s"] is None and abs(r["final_error_mm"]) > 0.3 and r["limit_cycle_mm"] < 0.1
    for r in large:  # every correction overshoots the band: a limit cycle of millimetres
        assert r["limit_cycle_mm"] > 2.0
    assert all(r["major_faults"] == 0 for r in rows)


def test_results_are_the_same_bytes_for_any_jobs(tmp_path):
    data = {}
    for jobs in (1, 2):
        rows = S.run_seed001(tmp_path / f"j{jobs}", groups="vertical", jobs=jobs, progress=None)
        assert len(rows) == 6
        data[jobs] = (tmp_path / f"j{jobs}" / "results.json").read_bytes()
    assert data[1] == data[2]
    out = tmp_path / "j2"
    assert {r["orientation"] for r in json.loads(data[2])} == {"vertical"}
    report = (out / "report.md").read_text(encoding="utf-8")
    assert "Table 7: vertical" in report and "Eq 10" in report and (out / "vertical.png").is_file()
    assert len(list((out / "traces").glob("*.csv"))) == 6


def test_command_line_errors_are_one_line(tmp_path):
    for args, needle in ((["--groups", "nope"], "unknown group 'nope'"), (["--jobs", "0"], "--jobs must be >= 1")):
        run = subprocess.run([sys.executable, "-m", "softplc", "experiment", "seed001", "--out", str(tmp_path / "o"), *args],
                             capture_output=True, text=True, timeout=60)
        assert run.returncode == 2 and needle in run.stderr and len(run.stderr.strip().splitlines()) == 1, run.stderr
    blocker = tmp_path / "file"
    blocker.write_text("x")
    run = subprocess.run([sys.executable, "-m", "softplc", "experiment", "seed001", "--out", str(blocker / "o"), "--groups", "vertical"],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 2 and "--out" in run.stderr and "Traceback" not in run.stderr, run.stderr


def test_at_310_kpa_the_table_8_dc_min_positions_within_the_papers_band(tmp_path):
    """Tables 4-5 at 310 kPa, no load, DC_MIN 37.5 %: the six moves end within +-0.2 mm (the
    paper: -0.00 to +0.11 mm there, 0.19 mm at worst over the tables). At 207 and 414 kPa the model
    positions worse (report.md)."""
    (tmp_path / "traces").mkdir()
    jobs = [(c, PROJECT, RIG, tmp_path) for c in S.cases(["no_load"]) if c.blind_kpa == 310]
    rows = []
    run_jobs(jobs, S.run_one, 2, rows.append, lambda mapper: None)
    assert len(rows) == 6
    for r in rows:
        assert abs(r["final_error_mm"]) <= 0.2 and r["time_to_band_s"] is not None, r
