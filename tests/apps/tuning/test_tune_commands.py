"""softplc tune / identify friction / --overlay: objectives, option parsing and its errors, the
controller reuse, determinism, the overlay round trip, the GA's operators."""

from __future__ import annotations

import csv
import itertools
import json
import math
from pathlib import Path

import numpy as np
import pytest

from softplc.apps.cli import main
from softplc.apps.tuning import ga
from softplc.apps.tuning.cosim import CoSim, Problem, evaluate, objective_value
from softplc.apps.tuning.objectives import (
    PENALTY,
    objective,
    parse_bounds,
    parse_fixed,
    parse_vary,
    trajectory,
)
from softplc.apps.tuning.tune import run_identify_friction, run_tune
from softplc.core.errors import SoftPLCError

ROOT = Path(__file__).resolve().parents[3]
TUNE_PD = ROOT / "examples" / "tune_pd.yaml"

# A closed loop in ladder alone (no plant, no numba): a damped double integrator X driven by a PD
# every 10 ms. Idx indexes a 5-element array: a value past 4 is a major fault (the penalty case).
LOOP_TAGS = {
    "Ref": {"type": "REAL", "value": 1.0}, "Err": "REAL", "U": "REAL", "X": "REAL", "V": "REAL",
    "Kp": {"type": "REAL", "value": 1.0}, "Kd": {"type": "REAL", "value": 0.1}, "Idx": "DINT",
    "Arr": "REAL[5]", "Flag": "BOOL",
}
LOOP_RUNGS = ["CPT(Err,Ref-X)CPT(U,Kp*Err-Kd*V)CPT(V,V+(U-0.5*V)*0.01)CPT(X,X+V*0.01)MOV(U,Arr[Idx]);"]
LOOP_TASKS = [{"name": "T", "type": "periodic", "period_ms": 10, "priority": 1, "watchdog_ms": 100, "programs": ["MainProgram"]}]


@pytest.fixture
def loop(project_file) -> Path:
    return project_file(LOOP_TAGS, LOOP_RUNGS, tasks=LOOP_TASKS, name="loop.yaml")


def one_line_error(capsys, argv: list[str], needle: str) -> str:
    try:
        status = main(argv)
    except SystemExit as exc:  # argparse's own errors (a choice, a missing option): still one line
        status = exc.code
    assert status == 2
    err = capsys.readouterr().err.strip()
    lines = [line for line in err.splitlines() if not line.startswith("softplc: compiling")]
    assert len(lines) == 1 and needle in lines[0], err
    assert "Traceback" not in err
    return lines[0]


# ---- objectives and options ---------------------------------------------------------------------
def test_objectives_on_synthetic_signals():
    n, T = 100, 0.01
    t = np.arange(1, n + 1) * T
    e, u = np.full(n, -2.0), np.full(n, 3.0)
    assert objective("iae", t, e, u, T) == pytest.approx(2.0)
    assert objective("ise", t, e, u, T) == pytest.approx(4.0)
    assert objective("paper", t, e, u, T) == pytest.approx((0.999 * 2 + 0.001 * 9) * n * T)
    assert objective("itae", t, e, u, T) == pytest.approx(2 * T * T * n * (n + 1) / 2)
    ramp = np.linspace(-1, 1, n)
    assert objective("iae", t, ramp, u, T) == pytest.approx(np.abs(ramp).sum() * T)


def test_bounds_fixed_and_trajectories_parse():
    assert parse_bounds("Kp=0:10, Kd=-1:1e-1,Program:PD.Ki=0:2") == [("Kp", 0, 10), ("Kd", -1, 0.1), ("Program:PD.Ki", 0, 2)]
    assert parse_fixed("RefMode=1,RefAmp=20") == {"RefMode": 1.0, "RefAmp": 20.0}
    assert trajectory("project", 0.01, 5) is None
    assert list(trajectory("step:2.5", 0.01, 3)) == [2.5, 2.5, 2.5]
    assert trajectory("sine:2:0.5", 0.5, 3) == pytest.approx([0.0, 2.0, 0.0], abs=1e-12)


def test_vary_is_the_product_of_its_options():
    assert parse_vary(None) == [{}]
    assert parse_vary(["RefAmp=19, 20,21"]) == [{"RefAmp": 19.0}, {"RefAmp": 20.0}, {"RefAmp": 21.0}]
    assert parse_vary(["A=1,2", "B=3,4"]) == [{"A": 1, "B": 3}, {"A": 1, "B": 4}, {"A": 2, "B": 3}, {"A": 2, "B": 4}]


def test_csv_trajectory_interpolates_and_locates_a_bad_row(tmp_path):
    good = tmp_path / "ref.csv"
    good.write_text("t,ref\n0,0\n1,10\n")
    assert trajectory(f"csv:{good}", 0.25, 6) == pytest.approx([0, 2.5, 5, 7.5, 10, 10])
    bad = tmp_path / "bad.csv"
    bad.write_text("t,ref\n0,0\n0.5,x\n")
    with pytest.raises(SoftPLCError, match=r"bad.csv:3: expected two numbers"):
        trajectory(f"csv:{bad}", 0.25, 6)


@pytest.mark.parametrize("params, needle", [
    ("Kp", "'Kp' is not TAG=LO:HI"), ("Kp=1", "'Kp=1' is not TAG=LO:HI"), ("Kp=a:2", "'a' is not a number"),
    ("Kp=2:1", "low bound must be below"), ("Kp=1:1", "low bound must be below"), ("Kp=0:inf", "not finite"),
    ("Kp=0:1,kp=0:2", "given twice"), ("Nope=0:1", "undefined tag 'Nope'"), ("Flag=0:1", "'Flag' is a BOOL, not a scalar REAL/DINT"),
    ("Arr=0:1", "'Arr' is a REAL array"), ("Program:Nope.Kp=0:1", "no program 'Nope'"),
])
def test_bad_params_are_one_line_errors(loop, capsys, tmp_path, params, needle):
    one_line_error(capsys, ["tune", str(loop), "--params", params, "--trajectory", "step:1", "--out", str(tmp_path / "o")], needle)


@pytest.mark.parametrize("extra, needle", [
    (["--trajectory", "ramp:1"], "is not step:AMP"), (["--trajectory", "sine:1"], "'' is not a number"),
    (["--trajectory", "step:1", "--objective", "mse"], "invalid choice: 'mse'"),
    (["--trajectory", "step:1", "--method", "pso"], "invalid choice: 'pso'"),
    (["--trajectory", "step:1", "--error", "Flag"], "--error: 'Flag' is a BOOL"),
    (["--trajectory", "step:1", "--set", "Idx"], "--set: 'Idx' is not TAG=VALUE"),
    (["--trajectory", "step:1", "--popsize", "3"], "--popsize must be >= 5"),
    (["--trajectory", "step:1", "--executor", "dask:/x"], "is not 'local' or 'dask://HOST:PORT'"),
])
def test_bad_options_are_one_line_errors(loop, capsys, tmp_path, extra, needle):
    one_line_error(capsys, ["tune", str(loop), "--params", "Kp=0:1", "--out", str(tmp_path / "o"), *extra], needle)


@pytest.mark.parametrize("vary, needle", [
    (["Ref"], "--vary: 'Ref' is not TAG=V1,V2,..."), (["Ref=1,,2"], "'Ref=1,,2' is not TAG=V1,V2"),
    (["Ref=1,x"], "'x' is not a number"), (["Ref=1,2", "ref=3"], "'ref' is given twice"),
    (["Nope=1,2"], "undefined tag 'Nope'"), (["Flag=0,1"], "--vary: 'Flag' is a BOOL"),
    (["Kp=1,2"], "'Kp' is also in --params"), (["Kd=1,2"], "'Kd' is also in --set"),
])
def test_bad_vary_is_a_one_line_error(loop, capsys, tmp_path, vary, needle):
    argv = ["tune", str(loop), "--params", "Kp=0:1", "--trajectory", "project", "--set", "Kd=0.1", "--out", str(tmp_path / "o")]
    one_line_error(capsys, argv + [a for v in vary for a in ("--vary", v)], needle)


def test_a_project_without_a_periodic_task_is_refused(tmp_path, capsys, project_file):
    path = project_file(LOOP_TAGS, LOOP_RUNGS)
    one_line_error(capsys, ["tune", str(path), "--params", "Kp=0:1", "--trajectory", "step:1", "--out", str(tmp_path / "o")],
                   "no periodic task")


# ---- co-simulation --------------------------------------------------------------------------------
def loop_problem(path: Path, samples: int = 50) -> Problem:
    return Problem(str(path), [("Kp", 0.0, 5.0), ("Idx", 0.0, 9.0)], {}, "Ref", "Err", "U", 10_000_000, samples,
                   trajectory("step:1", 0.01, samples), "iae")


def same(a, b) -> bool:
    return all(np.array_equal(getattr(a, k), getattr(b, k), equal_nan=True) for k in ("t", "ref", "e", "u")) and a.ok == b.ok


def test_a_faulting_run_gets_the_penalty_and_the_next_run_is_clean(loop):
    cosim = CoSim(loop_problem(loop))
    clean = cosim.run([2.0, 1])
    faulted = cosim.run([2.0, 7])  # Arr[7]: out of range, a major fault at the first scan
    assert not faulted.ok and objective_value("iae", faulted, 0.01) == PENALTY
    assert same(cosim.run([2.0, 1]), clean) and clean.ok
    assert same(CoSim(loop_problem(loop)).run([2.0, 1]), clean)


def test_a_search_with_failing_runs_goes_on_and_counts_them(loop, tmp_path):
    h = run_tune(str(loop), "Kp=0:5,Idx=0:9", "step:1", tmp_path, objective="iae", seconds=0.2, popsize=8, generations=2,
                 progress=None, jobs=1, report=False)
    failed = [g["failed"] for g in h.generations]
    assert sum(failed) > 0 and h.best["best"] < PENALTY and h.best["params"]["Idx"] < 4.5  # (Idx is stored rounded)
    assert all(g["mean"] < PENALTY for g in h.generations)  # the mean of the runs that did not fail


def test_sampling_reads_each_period_and_writes_the_reference_before_its_scan(loop):
    r = CoSim(loop_problem(loop, 3)).run([1.0, 0])
    assert list(r.t) == pytest.approx([0.01, 0.02, 0.03])
    # e of the scans at 0, 10 and 20 ms: X moves by V*0.01 = (Kp*1*0.01)*0.01 after the first
    assert list(r.e[:2]) == pytest.approx([1.0, 1.0 - 1e-4], rel=1e-6) and r.e[2] < r.e[1]


def test_a_reused_controller_with_a_plant_is_bit_identical_to_a_fresh_build():
    n = 300  # 0.3 s of the seed 002 rig under the ladder PD
    problem = Problem(str(TUNE_PD), [("Kp", 0.0, 0.2), ("Kd", 0.0, 0.01)], {}, "Ref", "Err", "U", 1_000_000, n,
                      trajectory("sine:20:2", 0.001, n), "paper")
    reused = CoSim(problem)
    first = reused.run([0.05, 0.001])
    reused.run([0.2, 0.0])  # another run in between: pressures, positions, tags and timers all move
    again = reused.run([0.05, 0.001])
    fresh = CoSim(problem).run([0.05, 0.001])
    assert first.ok and same(again, fresh) and same(first, fresh)
    assert np.max(np.abs(fresh.e)) > 1.0  # it really moved


# ---- the searches: determinism, executors, outputs -----------------------------------------------
def tune(loop, out, **kw):
    return run_tune(str(loop), "Kp=0:5,Kd=0:2", "step:1", out, objective="iae", seconds=0.5, popsize=6, generations=3,
                    seed=7, progress=None, **{"report": False, **kw})


@pytest.mark.parametrize("method", ["de", "ga"])
def test_same_seed_same_history_with_one_or_two_workers(loop, tmp_path, method):
    h1 = tune(loop, tmp_path / "a", method=method, jobs=1, report=method == "de")
    tune(loop, tmp_path / "b", method=method, jobs=1)
    tune(loop, tmp_path / "c", method=method, jobs=2)
    a = (tmp_path / "a" / "history.json").read_bytes()
    assert a == (tmp_path / "b" / "history.json").read_bytes() == (tmp_path / "c" / "history.json").read_bytes()
    assert (tmp_path / "a" / "best.yaml").read_bytes() == (tmp_path / "c" / "best.yaml").read_bytes()
    doc = json.loads(a)
    assert len(doc["per_generation"]) == 4 and doc["evaluations"] == (24 if method == "de" else 6 + 3 * 5)
    bests = [g["best"] for g in doc["per_generation"]]
    assert bests == sorted(bests, reverse=True)  # DE's selection and the GA's elite never lose the best
    assert h1.best["best"] == min(bests) and all(g["mean"] >= g["best"] for g in doc["per_generation"])
    if method == "de":
        assert {"convergence.png", "best_run.png", "report.md"} <= {p.name for p in (tmp_path / "a").iterdir()}
        assert "![convergence](convergence.png)" in (tmp_path / "a" / "report.md").read_text()


def test_vary_minimises_the_mean_over_its_scenarios(loop, tmp_path, capsys):
    """Each candidate runs once per scenario; its objective is their mean, the best is checked by
    running it again, and the report and the command line say so."""
    out = tmp_path / "robust"
    assert main(["tune", str(loop), "--params", "Kp=0:5", "--trajectory", "project", "--objective", "iae", "--for", "0.3",
                 "--popsize", "5", "--generations", "2", "--jobs", "1", "--vary", "Ref=0.5,2", "--vary", "Kd=0.1,0.3",
                 "--out", str(out)]) == 0
    doc = json.loads((out / "history.json").read_text())
    best = min(g["best"] for g in doc["per_generation"])
    kp = next(g["params"]["Kp"] for g in doc["per_generation"] if g["best"] == best)
    single = [evaluate(Problem(str(loop), [("Kp", 0.0, 5.0)], {"Ref": ref, "Kd": kd}, "Ref", "Err", "U", 10_000_000, 30,
                               None, "iae"), [kp]) for ref in (0.5, 2.0) for kd in (0.1, 0.3)]
    assert best == pytest.approx(sum(single) / 4, rel=1e-12) and len(set(single)) == 4
    assert doc["evaluations"] == 15  # candidates, not runs: 4 runs each
    assert doc["scenarios"] == [{"Ref": 0.5, "Kd": 0.1}, {"Ref": 0.5, "Kd": 0.3}, {"Ref": 2.0, "Kd": 0.1}, {"Ref": 2.0, "Kd": 0.3}]
    report = (out / "report.md").read_text()
    assert "--vary Ref=0.5,2 --vary Kd=0.1,0.3" in report and "mean over 4 scenarios" in report
    assert "Ref = 2, Kd = 0.3: " in report


def test_de_has_exactly_popsize_individuals(loop, tmp_path):
    h = run_tune(str(loop), "Kp=0:5,Kd=0:2,Ref=0:2", "project", tmp_path, objective="ise", seconds=0.2, popsize=7, generations=1,
                 progress=None, jobs=1, report=False)
    assert h.evaluations == 14


def test_overlay_round_trip_through_run(loop, tmp_path):
    out = tmp_path / "tuned"
    h = run_tune(str(loop), "Kp=0:5,Kd=0:2", "project", out, objective="paper", seconds=0.5, popsize=6, generations=2,
                 progress=None, jobs=1, report=False)
    trace = tmp_path / "trace.csv"
    assert main(["run", str(loop), "--for", "0.5", "--overlay", str(out / "best.yaml"), "--trace", str(trace),
                 "--tags", "Err,U", "--trace-task", "T"]) == 0
    with open(trace, newline="") as f:
        rows = [[float(c) for c in row] for row in list(csv.reader(f))[1:]][:50]  # the scans at 0 .. 490 ms
    e, u = np.array(rows)[:, 1], np.array(rows)[:, 2]
    assert objective("paper", np.arange(1, 51) * 0.01, e, u, 0.01) == h.best["best"]


@pytest.mark.parametrize("text, needle", [
    ("tags:\n  Kp: 1\n  Kq: 2\n", "best.yaml:3:3: 'Kq': undefined tag 'Kq'"),
    ("tags:\n  Idx: 1.5\n", "best.yaml:2:8: 'Idx' is a DINT: 1.5 is not an integer"),
    ("tags:\n  Kp: .nan\n", "best.yaml:2:7: 'Kp': nan is not a finite number"),
    ("tags:\n  Flag: 1\n", "best.yaml:2:3: 'Flag' is a BOOL"),
    ("tagz: {}\n", "best.yaml:1:1: unknown key 'tagz' in overlay"),
])
def test_bad_overlays_are_located_errors(loop, tmp_path, capsys, text, needle):
    path = tmp_path / "best.yaml"
    path.write_text(text)
    for command in (["check", str(loop)], ["run", str(loop), "--for", "0.1"]):
        assert one_line_error(capsys, [*command, "--overlay", str(path)], needle).startswith(str(path))


# ---- friction identification ---------------------------------------------------------------------
def test_identify_friction_recovers_a_simulated_curve(tmp_path):
    h = run_identify_friction(tmp_path, plant=str(ROOT / "plant" / "festo_dng50_mpye5_stribeck.yaml"), progress=None, jobs=1, report=False)
    fit = h.best["params"]  # the plant's own: Fs 4.9 lb, Fc 1.55 lb, vs 0.4 in/s, viscous 0.125 lb*s/in
    assert fit["Fs"] == pytest.approx(4.9, rel=0.02) and fit["Fc"] == pytest.approx(1.55, rel=0.02)
    assert fit["vs"] == pytest.approx(0.4, rel=0.03) and fit["sigma"] == pytest.approx(0.125, rel=0.03)
    assert "Fs:" in (tmp_path / "best.yaml").read_text() and "Sigma:" in (tmp_path / "best.yaml").read_text()


def test_identify_friction_from_a_csv_and_its_errors(tmp_path, capsys):
    v = np.linspace(-1, 1, 41)
    v = v[v != 0]
    data = tmp_path / "curve.csv"
    f = (2 + 3 * np.exp(-(v / 0.1) ** 2)) * np.sign(v) + 0.5 * v
    data.write_text("v,F\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(v, f)))
    assert main(["identify", "friction", "--data", str(data), "--out", str(tmp_path / "o"), "--popsize", "8",
                 "--generations", "2", "--jobs", "1"]) == 0
    capsys.readouterr()
    one_line_error(capsys, ["identify", "friction", "--out", str(tmp_path / "o")], "give --data FILE.csv or --plant FILE.yaml")
    one_line_error(capsys, ["identify", "friction", "--data", str(data), "--params", "Fx=0:1", "--out", str(tmp_path / "o")],
                   "'fx' is not one of Fs, Fc, vs, sigma")
    one_line_error(capsys, ["identify", "friction", "--plant", str(ROOT / "plant" / "seed002_rig.yaml"), "--out", str(tmp_path / "o")],
                   "not 'stribeck'")


# ---- the GA's operators ----------------------------------------------------------------------------
def test_ga_coding_decodes_ten_bits_per_parameter():
    bits = np.zeros((3, 20), dtype=np.uint8)
    bits[1] = 1
    bits[2, 9] = 1  # the least significant bit of the first parameter
    bits[2, 10] = 1  # the most significant bit of the second
    x = ga.decode(bits, [(0.0, 10.0), (-1.0, 1.0)])
    assert x[0] == pytest.approx([0.0, -1.0]) and x[1] == pytest.approx([10.0, 1.0])
    assert x[2] == pytest.approx([10.0 / 1023, -1.0 + 2.0 * 512 / 1023])


def test_ga_crossover_and_mutation():
    rng = np.random.default_rng(0)
    a, b = np.zeros(20, dtype=np.uint8), np.ones(20, dtype=np.uint8)
    kids = ga.crossover(np.vstack([a, b, a]), 1.0, rng)
    cut = int(np.argmax(kids[0]))
    assert 0 < cut < 20 and (kids[0, cut:] == 1).all() and (kids[0, :cut] == 0).all()
    assert (kids[1] == 1 - kids[0]).all() and (kids[2] == a).all()  # the pair swapped tails; the odd one copied
    assert (ga.crossover(np.vstack([a, b]), 0.0, rng) == np.vstack([a, b])).all()
    assert (ga.mutate(np.vstack([a, b]), 1.0, rng) == np.vstack([b, a])).all()
    assert (ga.mutate(np.vstack([a, b]), 0.0, rng) == np.vstack([a, b])).all()
    flips = ga.mutate(np.zeros((200, 100), dtype=np.uint8), ga.PM, rng).mean()
    assert flips == pytest.approx(ga.PM, abs=0.005)


def test_ga_elitism_and_regeneration():
    def sphere(xs):
        return np.array([float(np.sum(np.square(x - 0.3))) for x in xs])

    for band in (0.0, 1.1):  # 0: every generation regenerated around the elite; 1.1: never
        seen: list = []
        _, j = ga.run_ga(sphere, [(-1.0, 1.0)] * 2, 10, 8, 3, lambda g, xs, es, seen=seen: seen.append((xs.copy(), es.copy())),
                         regen_band=band)
        bests = [float(es.min()) for _, es in seen]
        assert bests == sorted(bests, reverse=True) and j == bests[-1]
        for (xs0, es0), (xs1, _) in itertools.pairwise(seen):
            assert (xs1[0] == xs0[int(np.argmin(es0))]).all()  # the elite passes unchanged
        assert math.isfinite(j) and j < 0.05
