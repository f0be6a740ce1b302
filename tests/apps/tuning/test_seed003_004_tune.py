"""`softplc tune` on the seed 003 finger and seed 004 rotary rigs (docs/tuning.md "The seed 003/004
rigs"): a short seeded search beats the hand PD gains and repeats itself; the shipped tuned gain
sets (examples/seed00N_tuned_gains.yaml) load and run as the experiments' DE-PD / GA-PD rows."""

from __future__ import annotations

import json

import pytest
import yaml

from softplc.apps.cli import main
from softplc.apps.experiments import seed003_004 as s34
from softplc.apps.experiments.seed003_004_protocol import PROTOCOLS, TUNED_CONTROLLER
from softplc.apps.experiments.seed003_004_report import claims_table
from softplc.apps.tuning.cosim import objective_value
from softplc.apps.tuning.tune import run_tune, tune_problem
from softplc.core.resources import shipped

# the pd_ff controller of each rig as the experiments run it, on a short positioning step
FIXED = {"seed003": "RefMode=1,RefAmp=2.0,FfOn=1,FfInput=0,FlowComp=1,UExt=0.0543,URet=0.05",
         "seed004": "RefMode=1,RefAmp=20.0,FfOn=1,FfInput=0"}
# the shipped searches' Kp bounds (docs/make_seed003_004_tuning.py); Kd narrowed to 20x the hand
# value so that 6 x 3 runs can find the region the 30 x 50 searches end in
BOUNDS = {"seed003": "Kp=0:10,Kd=0:0.2", "seed004": "Kp=0:0.02,Kd=0:0.005"}
SECONDS = 0.6


@pytest.mark.parametrize("seed", ["seed003", "seed004"])
def test_a_short_seeded_tune_beats_the_hand_gains_and_repeats(seed, tmp_path):
    project = str(shipped(PROTOCOLS[seed].project))
    hand = PROTOCOLS[seed].gain_sets["hand"]
    cosim = tune_problem(project, BOUNDS[seed], "project", seconds=SECONDS, fixed=FIXED[seed])
    hand_j = objective_value("paper", cosim.run([hand["Kp"], hand["Kd"]]), cosim.problem.period_ns / 1e9)
    runs = [run_tune(project, BOUNDS[seed], "project", tmp_path / f"r{i}", seconds=SECONDS, popsize=6, generations=3,
                     seed=3, jobs=1, fixed=FIXED[seed], progress=None, report=False) for i in range(2)]
    assert runs[0].best["best"] < hand_j
    assert (tmp_path / "r0" / "history.json").read_bytes() == (tmp_path / "r1" / "history.json").read_bytes()
    assert (tmp_path / "r0" / "best.yaml").read_bytes() == (tmp_path / "r1" / "best.yaml").read_bytes()


@pytest.fixture(scope="module")
def finger_tuned(tmp_path_factory):
    """seed003 positioning, pd_ff: in this process, and through the CLI on the local executor with 2 workers."""
    d = tmp_path_factory.mktemp("seed003_tuned")
    rows = s34.run_suite("seed003", d / "fn", cases="positioning", controllers=TUNED_CONTROLLER, jobs=1, progress=None,
                         report=False)
    code = main(["experiment", "seed003", "--out", str(d / "cli"), "--cases", "positioning", "--controllers", TUNED_CONTROLLER,
                 "--jobs", "2", "--executor", "local"])
    return d, rows, code


def test_the_shipped_tuned_sets_load_and_run_as_the_de_rows(finger_tuned):
    _, rows, _ = finger_tuned
    shipped_sets = yaml.safe_load(shipped(PROTOCOLS["seed003"].tuned).read_text(encoding="utf-8"))
    by = {r["gain_set"]: r for r in rows}
    assert set(by) == {"hand", "de_positioning"}
    tuned = by["de_positioning"]
    for tag, value in shipped_sets["de_positioning"].items():
        assert tuned["tags"][tag] == value
    assert tuned["tags"]["FfOn"] == 1 and tuned["tags"]["FlowComp"] == 1 and tuned["faults"] == 0
    table = "\n".join(claims_table(PROTOCOLS["seed003"], rows))
    assert f"| positioning | DE-PD | 0.015 | {tuned['max_error']:.4f} |" in table


def test_the_executor_option_gives_the_same_bytes(finger_tuned):
    d, _, code = finger_tuned
    assert code == 0
    assert (d / "fn" / "results.json").read_bytes() == (d / "cli" / "results.json").read_bytes()
    for row in json.loads((d / "fn" / "results.json").read_text(encoding="utf-8")):
        assert (d / "fn" / row["trace"]).read_bytes() == (d / "cli" / row["trace"]).read_bytes()
    assert "DE-PD" in (d / "cli" / "report.md").read_text(encoding="utf-8")


@pytest.mark.parametrize("seed", ["seed003", "seed004"])
def test_the_robust_sets_load_as_tuned_sets_of_positioning_cases(seed):
    """examples/seedNNN_robust_gains.yaml (docs/make_seed003_004_tuning.py --robust): what
    `softplc experiment seedNNN --tuned` takes, for the positioning cases, every tag a number."""
    protocol = PROTOCOLS[seed]
    path = shipped(f"examples/{seed}_robust_gains.yaml")
    sets = s34.load_gain_sets(path, str(shipped(protocol.project)))
    s34.check_tuned(protocol, sets, path)
    assert sets and all("positioning" in name for name in sets)
    assert all(set(values) == {"Kp", "Kd", "Fs", "Fc", "Vs", "Sigma"} for values in sets.values())
    assert "--vary RefAmp=" in path.read_text(encoding="utf-8")  # its header quotes the robust searches


def test_a_tuned_set_must_name_a_method_and_case(tmp_path, capsys):
    bad = tmp_path / "tuned.yaml"
    bad.write_text("de_spiral: {Kp: 1.0}\n", encoding="utf-8")
    with pytest.raises(Exception, match="de_spiral are not METHOD_CASE"):
        s34.run_suite("seed003", tmp_path / "o", tuned=bad, progress=None, report=False)


def test_the_closed_loop_friction_search_beats_the_curve_fit_and_repeats(tmp_path):
    """The papers' second search (docs/make_seed003_004_tuning.py): the friction tags searched in
    closed loop around the curve fit, with the gains fixed, lower the objective and repeat."""
    project = str(shipped(PROTOCOLS["seed003"].project))
    fit = {"Fs": 28.61, "Fc": 7.333, "Vs": 1.250, "Sigma": 0.3958}  # Table 2 (identify friction --plant)
    bounds = ",".join(f"{tag}={0.5 * v}:{1.5 * v}" for tag, v in fit.items())
    fixed = FIXED["seed003"] + ",Kp=3.0,Kd=0.01"
    cosim = tune_problem(project, bounds, "project", seconds=SECONDS, fixed=fixed)
    fit_j = objective_value("paper", cosim.run(list(fit.values())), cosim.problem.period_ns / 1e9)
    runs = [run_tune(project, bounds, "project", tmp_path / f"r{i}", seconds=SECONDS, popsize=6, generations=3,
                     seed=3, jobs=1, fixed=fixed, progress=None, report=False) for i in range(2)]
    assert runs[0].best["best"] < fit_j
    assert all(0.5 * fit[t] <= runs[0].best["params"][t] <= 1.5 * fit[t] for t in fit)
    assert (tmp_path / "r0" / "best.yaml").read_bytes() == (tmp_path / "r1" / "best.yaml").read_bytes()
