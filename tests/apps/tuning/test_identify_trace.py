"""`softplc identify friction --plant FILE.yaml --trace RUN.csv`: the Stribeck friction of a plant
model fitted to a recorded open-loop run (docs/tuning.md "Fitting to a recorded run"), and the
trace file's errors as a user meets them."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from softplc.apps.cli import main
from softplc.apps.tuning import friction
from softplc.apps.tuning.tune import run_identify_friction

ROOT = Path(__file__).resolve().parents[3]
PLANT = str(ROOT / "plant" / "festo_dng50_mpye5_stribeck.yaml")  # Fs 4.9 lb, Fc 1.55 lb, vs 0.4 in/s, sigma 0.125 lb*s/in
TRUE = {"Fs": 4.9, "Fc": 1.55, "vs": 0.4, "sigma": 0.125}
# the search box: half to twice the truth, so the fit has to find it (the default is 0.25-4x the file's)
BOX = ",".join(f"{n}={0.5 * v}:{2.0 * v}" for n, v in TRUE.items())
X0_IN = 3.5


def one_line_error(capsys, argv: list[str], needle: str) -> str:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    lines = [line for line in err.splitlines() if not line.startswith("softplc: compiling")]
    assert len(lines) == 1 and needle in lines[0], err
    assert "Traceback" not in err
    return lines[0]


@pytest.fixture(scope="module")
def recorded(tmp_path_factory) -> Path:
    """A 3 s open-loop run of the plant with its own friction: two sines of command (0.5 Hz, 1.6 V
    and 3.1 Hz, 0.8 V) that slide it both ways at speeds from rest to a few in/s, sampled at 1 ms."""
    params = friction.stribeck_plant(PLANT)
    t = np.arange(0.0, 3.0 + 1e-9, 1e-3)
    u = 1.6 * np.sin(2 * np.pi * 0.5 * t) + 0.8 * np.sin(2 * np.pi * 3.1 * t)
    steps = np.diff(np.rint(t / params.dt_s).astype(np.int64))
    x = friction.simulate_trace(params, friction.Trace(t, u, np.full_like(t, X0_IN), steps))
    assert x.max() - x.min() > 1.0  # it travels: the run carries the friction's signature
    path = tmp_path_factory.mktemp("trace") / "run.csv"
    path.write_text("t,u,x\n" + "".join(f"{a!r},{b!r},{c!r}\n" for a, b, c in zip(t.tolist(), u.tolist(), x.tolist())))
    return path


def test_the_fit_recovers_the_friction_that_made_the_run(recorded, tmp_path):
    h = run_identify_friction(tmp_path, plant=PLANT, trace=str(recorded), params=BOX, popsize=16, generations=20, jobs=2,
                              progress=None, report=False)
    fit = h.best["params"]
    assert fit["Fs"] == pytest.approx(TRUE["Fs"], rel=0.03) and fit["Fc"] == pytest.approx(TRUE["Fc"], rel=0.03)
    assert fit["sigma"] == pytest.approx(TRUE["sigma"], rel=0.15)
    assert h.best["best"] < 1e-5  # mean squared position residual, in^2: 3 mils RMS on 2 in of travel
    history = json.loads((tmp_path / "history.json").read_text())
    assert history["trace"] == "run.csv" and history["objective"] == "mse_position"
    assert "Fs:" in (tmp_path / "best.yaml").read_text()


def test_the_same_search_gives_the_same_bytes_on_one_or_two_workers(recorded, tmp_path):
    for jobs in (1, 2):
        run_identify_friction(tmp_path / f"j{jobs}", plant=PLANT, trace=str(recorded), params=BOX, popsize=6, generations=2,
                              jobs=jobs, progress=None, report=False)
    for name in ("best.yaml", "history.json"):
        assert (tmp_path / "j1" / name).read_bytes() == (tmp_path / "j2" / name).read_bytes()


def test_the_truth_scores_zero_and_a_wrong_friction_does_not(recorded):
    params = friction.stribeck_plant(PLANT)
    trace = friction.read_trace(str(recorded), params)
    assert friction.trace_cost(params, trace, list(TRUE.values())) == pytest.approx(0.0, abs=1e-18)
    assert friction.trace_cost(params, trace, [1.2 * TRUE["Fs"], *list(TRUE.values())[1:]]) > 1e-6
    assert friction.trace_cost(params, trace, [4.9, 1.55, 0.0, 0.125]) == friction.PENALTY  # vs <= 0: off the model


def test_the_command_line_writes_the_report(recorded, tmp_path, capsys):
    assert main(["identify", "friction", "--plant", PLANT, "--trace", str(recorded), "--params", BOX, "--popsize", "6",
                 "--generations", "2", "--jobs", "1", "--out", str(tmp_path / "o")]) == 0
    out = capsys.readouterr().out
    assert "mean squared position residual" in out
    report = (tmp_path / "o" / "report.md").read_text()
    assert "run.csv" in report and "open loop" in report
    assert any((tmp_path / "o").glob("*.png"))


def test_trace_errors_are_one_line_with_the_file_and_line(recorded, tmp_path, capsys):
    out = ["--out", str(tmp_path / "o")]
    one_line_error(capsys, ["identify", "friction", "--trace", str(recorded), *out], "--trace needs --plant")
    one_line_error(capsys, ["identify", "friction", "--trace", str(recorded), "--plant", PLANT, "--data", str(recorded), *out],
                   "--trace needs --plant")
    one_line_error(capsys, ["identify", "friction", "--plant", PLANT, "--trace", str(tmp_path / "missing.csv"), *out],
                   "cannot read")
    lines = recorded.read_text().splitlines(keepends=True)
    bad = tmp_path / "bad.csv"
    bad.write_text("".join(lines[:5]) + "0.004,one volt,3.5\n" + "".join(lines[6:]))
    one_line_error(capsys, ["identify", "friction", "--plant", PLANT, "--trace", str(bad), *out],
                   f"{bad}:6: expected three numbers (t, u, x), got '0.004,one volt,3.5'")
    back = tmp_path / "back.csv"
    back.write_text("".join(lines[:4]) + "0.001,0,3.5\n" + "".join(lines[5:]))  # row 5 at t = 0.001 s again
    one_line_error(capsys, ["identify", "friction", "--plant", PLANT, "--trace", str(back), *out],
                   f"{back}:5: t = 0.001 s is not at least one plant step")
    far = tmp_path / "far.csv"
    far.write_text("t,u,x\n0,0,3.5\n0.001,0,99\n")
    one_line_error(capsys, ["identify", "friction", "--plant", PLANT, "--trace", str(far), *out],
                   f"{far}:3: x = 99.0 in is outside the plant's stroke")
    one_line_error(capsys, ["identify", "friction", "--plant", str(ROOT / "plant" / "seed002_rig.yaml"), "--trace", str(recorded),
                            *out], "not 'stribeck'")
