"""softplc as a user gets it from a wheel: built from the source tree, installed into a fresh
virtual environment, run from an empty directory (no checkout to fall back on).

The venv takes softplc from the wheel alone (`pip install --no-deps`); its dependencies come from
this interpreter's site-packages through a .pth line, which the tests' own environment installed
from the same pyproject.toml (a .pth-added folder's own .pth files are not run, so an editable
softplc there cannot shadow the wheel). Every shipped module must import, and the commands that
need shipped data - the default plant, the chapter 7 programs and their ladder files - must run.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import sysconfig
import venv
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.slow

# a closed-loop project that names no plant file: the built-in one must be found in the wheel
PROJECT = {
    "controller": {"name": "WheelDemo", "cost_model": "logix5550"},
    "axes": {"Axis1": {"x0_in": 0.5}},
    "tags": {"ServoOn": "MOTION_INSTRUCTION", "Move": "MOTION_INSTRUCTION", "X": "REAL"},
    "tasks": [{"name": "MainTask", "type": "continuous", "programs": ["MainProgram"]}],
    "programs": {"MainProgram": {"main": "Main", "routines": {"Main": [
        "MSO(Axis1,ServoOn);",
        "XIC(ServoOn.DN)MTRJ(Axis1,Move,RAMP,10.0,1);",
        "GSV(AXIS,Axis1,ActualPosition,X);",
    ]}}},
}


def _run(cmd: list, cwd: Path, env: dict | None = None, timeout: float = 600) -> subprocess.CompletedProcess:
    proc = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, f"{' '.join(map(str, cmd))} failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}"
    return proc


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> tuple[Path, Path]:
    """(the venv's bin folder, an empty working folder) with softplc installed from its wheel."""
    root = tmp_path_factory.mktemp("wheel")
    src = root / "src"
    shutil.copytree(REPO, src, ignore=shutil.ignore_patterns(".git", ".venv", "out", "build", "dist", "*.egg-info", "__pycache__",
                                                               ".pytest_cache", ".hypothesis"))
    dist = root / "dist"
    _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(dist), str(src)], root)
    wheel = next(dist.glob("softplc-*.whl"))
    env_dir = root / "venv"
    # no pip of its own (ensurepip takes ~7 s): this interpreter's pip installs the wheel into the
    # venv (`pip --python`, pip >= 22.3), the same install as the venv's own pip would make
    venv.EnvBuilder(with_pip=False).create(env_dir)
    bin_dir = env_dir / ("Scripts" if sys.platform == "win32" else "bin")
    target = Path(subprocess.check_output([bin_dir / "python", "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], text=True).strip())
    (target / "softplc-test-dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n", encoding="utf-8")
    _run([sys.executable, "-m", "pip", "--python", str(bin_dir / "python"), "install", "--no-deps", "-q", str(wheel)], root)
    work = root / "work"
    work.mkdir()
    return bin_dir, work


def _env(work: Path) -> dict:
    import os

    env = dict(os.environ)
    env.pop("PYTHONPATH", None)
    env["NUMBA_CACHE_DIR"] = str(work.parent / "numba-cache")  # a cold cache of its own: the installed sources are new
    return env


def test_the_wheel_carries_every_module_and_the_shipped_data(installed):
    bin_dir, work = installed
    probe = (
        "import importlib, pkgutil, softplc\n"
        "from softplc.core.resources import shipped\n"
        "names = [m.name for m in pkgutil.walk_packages(softplc.__path__, 'softplc.') if not m.name.startswith('softplc.data') and not m.name.endswith('__main__')]\n"
        "for n in names: importlib.import_module(n)\n"
        "files = [shipped(p) for p in ('plant/festo_dng50_mpye5.yaml', 'examples/pi.yaml', 'ladder/motion.yaml')]\n"
        "from softplc.apps.web.server import STATIC_DIR\n"
        "files += [STATIC_DIR / n for n in ('index.html', 'app.js', 'ladder.js', 'style.css', 'uPlot.iife.min.js', 'uPlot.min.css', 'uPlot.LICENSE')]\n"
        "print(softplc.__file__); print(len(names)); print(all(f.is_file() for f in files)); print(files[0])\n"
    )
    out = _run([bin_dir / "python", "-c", probe], work, _env(work)).stdout.split("\n")
    site = Path(out[0]).parent.parent
    assert REPO not in Path(out[0]).parents and site.name == "site-packages"
    assert int(out[1]) > 60 and out[2] == "True"
    assert Path(out[3]).is_relative_to(site / "softplc" / "data")
    assert _run([bin_dir / "softplc", "--version"], work, _env(work)).stdout.startswith("softplc ")


def test_run_and_profile_a_project_without_a_plant_file(installed, tmp_path):
    bin_dir, work = installed
    project = tmp_path / "demo.yaml"
    project.write_text(yaml.safe_dump(PROJECT, sort_keys=False), encoding="utf-8")
    run = _run([bin_dir / "softplc", "run", str(project), "--for", "1.5", "--trace", "trace.csv"], work, _env(work))
    assert "Axis1: RMS position error" in run.stdout
    rows = (work / "trace.csv").read_text(encoding="utf-8").splitlines()
    assert rows[0].startswith("t,x,dx,x_com,dx_com") and len(rows) == 1501
    assert max(float(r.split(",")[1]) for r in rows[1:]) > 3.0  # the ramp really ran on the built-in plant
    _run([bin_dir / "softplc", "profile", str(project), "--for", "0.5", "--out", "prof"], work, _env(work))
    report = json.loads((work / "prof" / "report.json").read_text(encoding="utf-8"))
    assert report["tasks"]["MainTask"]["emulated_us"]["count"] > 100


def test_experiments_from_an_empty_directory(installed):
    bin_dir, work = installed
    ol = _run([bin_dir / "softplc", "experiment", "open-loop", "--volts", "1.61", "--out", "ol"], work, _env(work))
    assert "+1.61 V:" in ol.stdout
    assert json.loads((work / "ol" / "open_loop.json").read_text(encoding="utf-8"))[0]["velocity_in_s"] > 1.0
    _run([bin_dir / "softplc", "experiment", "chapter7", "--trajectories", "ramp", "--params", "ramp=10", "--out", "c7"], work, _env(work))
    rows = json.loads((work / "c7" / "results.json").read_text(encoding="utf-8"))
    assert [(r["controller"], r["param"]) for r in rows] == [("pi", 10.0), ("vsc", 10.0), ("fuzzy", 10.0)]
    assert all(Path(r["project"]).is_relative_to(bin_dir.parent) for r in rows)  # the wheel's programs, not a checkout's
    assert (work / "c7" / "report.md").is_file()
    # the seed rigs: the rig add-on (PWM module, solenoid rig) and the paper-model plant file, shipped
    _run([bin_dir / "softplc", "experiment", "seed001", "--groups", "vertical", "--out", "s1"], work, _env(work))
    s1 = json.loads((work / "s1" / "results.json").read_text(encoding="utf-8"))
    assert len(s1) == 6 and all(r["major_faults"] == 0 for r in s1)
    _run([bin_dir / "softplc", "experiment", "seed002", "--gains", "simulation", "--loads", "0.5", "--supplies", "5",
          "--out", "s2"], work, _env(work))
    s2 = json.loads((work / "s2" / "results.json").read_text(encoding="utf-8"))
    assert [r["plant"] for r in s2] == ["seed002_paper_model.yaml"]
