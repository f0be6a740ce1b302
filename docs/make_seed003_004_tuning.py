"""Regenerate examples/seed003_tuned_gains.yaml and examples/seed004_tuned_gains.yaml: the DE-PD and
GA-PD gain sets of `softplc experiment seed003|seed004` (docs/validation.md "Seeds 003/004",
docs/tuning.md "The seed 003/004 rigs").

    python docs/make_seed003_004_tuning.py [--work out/seed003_004_tuning] [--jobs 2] [--only seed003:de:positioning,...]
        [--gains-from-examples] [--robust]

For each rig: `softplc identify friction --plant` fits the Stribeck parameters (DE 30 x 50, seed 0)
to the plant file's friction-velocity curve, converted here from the plant's piston units (lb, in/s)
to the controller's (N, rig unit/s: PosScale); then for each of the papers' cases `softplc tune`
searches Kp, Kd of the PD with friction compensation (the experiment's `pd_ff` controller, the
identified friction, the case's trajectory made by the program: `--trajectory project`) with the
papers' settings: population 30, 50 generations, seed 0, objective `paper` over the experiment's
run length. Seed 003: DE; seed 004: DE and GA. The 2 kg cases are retuned on a copy of the rotary
plant file with the loaded equivalent mass (seed004_rotary_2kg.yaml in the work folder).
Then the papers' second search (seed 003 Figs 14/18, seed 004 Figs 10/13: "each set of the controller
parameters was used in the friction parameter identification of the corresponding algorithm, and the
friction parameters tested in Section 3.3 were selected as the initial parameters"): with the tuned
Kp, Kd fixed, the same method searches Fs, Fc, Vs, Sigma in closed loop on the same case and
objective, each within REIDENTIFY_SPAN of the curve fit (seed 004's GA "extends this set of
parameters around the left and right sides"); the set's friction is that search's best.
One case after another, each on --jobs local workers; a case whose DIR/best.yaml exists is not run
again, so an interrupted regeneration resumes. --gains-from-examples takes a case's tuned Kp, Kd from
the current gain-set file where its first search has no best.yaml (the file holds that search's
result: the same seed gives the same gains), so the second search can be rerun alone. The gain-set files list every case that has a
result; their header says the commands, the seed and the date.

--robust: both searches minimise the objective's mean over ROBUST_AMPLITUDES times the case's amplitude
(`softplc tune --vary RefAmp=...`), not at the amplitude alone: the positioning errors are stick-slip
cycles, and a search at one amplitude finds gains that are lucky there (docs/validation.md "How
robust the rows are"). It writes examples/seedNNN_robust_gains.yaml (work folder
out/seed003_004_tuning_robust by default) for `softplc experiment seedNNN --tuned FILE`.
"""

from __future__ import annotations

import argparse
import datetime
import math
import shlex
import subprocess
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from softplc.apps.experiments.seed003_004_protocol import KG_PER_LB_S2_IN, PROTOCOLS

N_PER_LB = 4.4482216152605
SEED = 0
#: Kp, Kd bounds per rig, and why (docs/tuning.md "The seed 003/004 rigs")
BOUNDS = {
    # seed 003 §5: kp in [0, 10], kd in [0, 5], as printed (V/mm, V*s/mm on this controller)
    "seed003": "Kp=0:10,Kd=0:5",
    # seed 004 §5.1 prints kp in [-5, 20], kd in [-1, 1] in units it does not give; on this model the
    # table's PD diverges from Kp 0.008 V/deg (docs/validation.md), so the range is Kp 0..0.02 V/deg
    # (2.5x that edge) and Kd 0..0.005 V*s/deg (5x the hand value); negative gains only destabilise
    "seed004": "Kp=0:0.02,Kd=0:0.005",
}
METHODS = {"seed003": ("de",), "seed004": ("de", "ga")}
FRICTION_TAGS = ("Fs", "Fc", "Vs", "Sigma")
#: the second search's bounds: this factor range times each curve-fit value (chosen: +-50 %)
REIDENTIFY_SPAN = (0.5, 1.5)
#: --robust: the scenarios' amplitudes, times the case's (chosen: inside the +-5 % that
#: `softplc experiment --spread` evaluates over, so most of the evaluation's amplitudes are unseen)
ROBUST_AMPLITUDES = (0.9625, 1.0, 1.0375)


def softplc(*args: str) -> str:
    """Run `python -m softplc ARGS`; returns the command line as the header quotes it."""
    subprocess.run([sys.executable, "-m", "softplc", *args], cwd=ROOT, check=True)
    return "softplc " + " ".join(shlex.quote(a) for a in args)


def plant_file(seed: str) -> Path:
    project = yaml.safe_load((ROOT / PROTOCOLS[seed].project).read_text())
    return ((ROOT / PROTOCOLS[seed].project).parent / project["plant"]).resolve()


def project_tag(seed: str, tag: str) -> float:
    return float(yaml.safe_load((ROOT / PROTOCOLS[seed].project).read_text())["tags"][tag]["value"])


def identify(seed: str, work: Path, jobs: int) -> tuple[dict[str, float], str]:
    """The rig's Stribeck parameters in the controller's units, and the command that fitted them."""
    out = work / seed / "friction"
    args = ["identify", "friction", "--plant", str(plant_file(seed).relative_to(ROOT)), "--seed", str(SEED),
            "--jobs", str(jobs), "--out", str(out)]
    command = "softplc " + " ".join(shlex.quote(a) for a in args)
    if not (ROOT / out / "best.yaml").is_file():
        softplc(*args)
    fit = yaml.safe_load((ROOT / out / "best.yaml").read_text())["tags"]
    scale = project_tag(seed, "PosScale")  # rig unit per in of piston
    return {"Fs": fit["Fs"] * N_PER_LB, "Fc": fit["Fc"] * N_PER_LB, "Vs": fit["Vs"] * scale,
            "Sigma": fit["Sigma"] * N_PER_LB / scale}, command


def loaded_plant(work: Path, mass_kg: float) -> Path:
    """A copy of the rotary plant file with the 2 kg block's equivalent mass (the experiment's variant)."""
    src = plant_file("seed004")
    text = src.read_text()
    old = "mass: {value: 0.21953, unit: lb*s^2/in"
    if old not in text:
        raise SystemExit(f"{src}: its mass line is not '{old}...': update loaded_plant()")
    path = work / "seed004_rotary_2kg.yaml"
    (ROOT / path).write_text(text.replace(old, f"mass: {{value: {mass_kg / KG_PER_LB_S2_IN!r}, unit: lb*s^2/in"))
    return path


def search_args(seed: str, method: str, case, params: str, fixed: dict[str, float], out: Path, robust: bool = False) -> list[str]:
    """The `softplc tune` arguments searching `params` on `case` with `fixed` tag values (`robust`:
    over ROBUST_AMPLITUDES)."""
    sets = {"RefMode": case.ref_mode, "RefAmp": case.amplitude, "RefFreq": case.freq_hz, **fixed}
    vary = []
    if robust:
        del sets["RefAmp"]
        vary = ["--vary", "RefAmp=" + ",".join(f"{f * case.amplitude:g}" for f in ROBUST_AMPLITUDES)]
    args = ["tune", PROTOCOLS[seed].project, "--params", params, "--trajectory", "project",
            "--set", ",".join(f"{k}={v!r}" for k, v in sets.items()), *vary, "--for", f"{case.duration_s:g}",
            "--method", method, "--popsize", "30", "--generations", "50", "--seed", str(SEED)]
    if case.mass_kg is not None:
        args += ["--plant", str(loaded_plant(out.parent.parent, case.mass_kg))]
    return args + ["--out", str(out)]


def search(seed: str, method: str, case, params: str, fixed: dict[str, float], out: Path, jobs: int,
           robust: bool = False) -> tuple[dict[str, float], str]:
    """Run the search (unless out/best.yaml exists): its best tags and its command."""
    args = search_args(seed, method, case, params, fixed, out, robust)
    args[-2:-2] = ["--jobs", str(jobs)]
    command = "softplc " + " ".join(shlex.quote(a) for a in args)
    if not (ROOT / out / "best.yaml").is_file():
        softplc(*args)
    return yaml.safe_load((ROOT / out / "best.yaml").read_text())["tags"], command


def reidentify_bounds(friction: dict[str, float]) -> str:
    lo, hi = REIDENTIFY_SPAN
    return ",".join(f"{tag}={lo * friction[tag]!r}:{hi * friction[tag]!r}" for tag in FRICTION_TAGS)


def write_sets(seed: str, friction: dict[str, float], fcommand: str, sets: dict[str, dict[str, float]],
               commands: list[str], path: Path, robust: bool = False) -> None:
    what = (f"tuned for robustness (--robust: the mean objective over {', '.join(map(str, ROBUST_AMPLITUDES))} x the case's "
            f"amplitude), for `softplc experiment {seed} --tuned {path.relative_to(ROOT)}`" if robust
            else f"of `softplc experiment {seed}` (their default DE-PD/GA-PD rows)")
    head = [f"# {seed}: the DE-PD{' and GA-PD' if seed == 'seed004' else ''} gain sets {what}.",
            (f"# Regenerated by `python docs/make_seed003_004_tuning.py{' --robust' if robust else ''}` on "
             f"{datetime.date.today().isoformat()}, seed {SEED}:"),
            f"#   {fcommand}", "#   (its best.yaml converted from lb, in/s of piston to N, rig unit/s: docs/make_seed003_004_tuning.py)",
            *(f"#   {c}" for c in commands),
            "# Set NAME = METHOD_CASE: it runs in that case only, with the controller pd_ff (seed003_004_protocol.TUNED).",
            "# Kp/Kd: the first search's best; Fs/Fc/Vs/Sigma: the second search's (closed loop, around the curve fit above;",
            "# exact float reprs)."]
    body = {name: {k: float(v) for k, v in values.items()} for name, values in sets.items()}
    path.write_text("\n".join(head) + "\n" + yaml.safe_dump(body, sort_keys=False))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--work", help="the tuners' output folders (default out/seed003_004_tuning, with --robust "
                                   "out/seed003_004_tuning_robust)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--only", help="SEED:METHOD:CASE,... (default: every case, in the papers' order)")
    ap.add_argument("--gains-from-examples", action="store_true",
                    help="Kp, Kd from the current gain-set files where a first search has no best.yaml")
    ap.add_argument("--robust", action="store_true", help="search over ROBUST_AMPLITUDES (examples/seedNNN_robust_gains.yaml)")
    args = ap.parse_args()
    # relative to the checkout (the commands run there), as the headers quote it
    work = Path(args.work or ("out/seed003_004_tuning_robust" if args.robust else "out/seed003_004_tuning"))
    (ROOT / work).mkdir(parents=True, exist_ok=True)
    only = None if not args.only else set(args.only.split(","))
    for seed in ("seed003", "seed004"):
        protocol = PROTOCOLS[seed]
        friction, fcommand = identify(seed, work, args.jobs)
        hand = protocol.gain_sets["hand"]
        fixed = {**protocol.controllers["pd_ff"], **{k: v for k, v in hand.items() if k not in ("Kp", "Kd")}, **friction}
        sets, commands = {}, []
        examples = ROOT / "examples" / f"{seed}_{'robust' if args.robust else 'tuned'}_gains.yaml"
        shipped_sets = yaml.safe_load(examples.read_text()) if args.gains_from_examples else {}
        for method in METHODS[seed]:
            for case in protocol.cases:
                name = f"{method}_{case.name}"
                if only is not None and f"{seed}:{method}:{case.name}" not in only \
                        and not (ROOT / work / seed / name / "best.yaml").is_file():
                    continue
                first = work / seed / name
                if not (ROOT / first / "best.yaml").is_file() and name in shipped_sets:
                    gains = {k: shipped_sets[name][k] for k in ("Kp", "Kd")}
                    first_args = search_args(seed, method, case, BOUNDS[seed], fixed, first, args.robust)
                    commands.append("softplc " + " ".join(shlex.quote(a) for a in first_args)
                                    + "   (not rerun: Kp, Kd as the previous file had them, --gains-from-examples)")
                else:
                    gains, command = search(seed, method, case, BOUNDS[seed], fixed, first, args.jobs, args.robust)
                    commands.append(command)
                others = {k: v for k, v in fixed.items() if k not in FRICTION_TAGS}
                refit, command = search(seed, method, case, reidentify_bounds(friction), {**others, **gains},
                                        work / seed / f"{name}_friction", args.jobs, args.robust)
                sets[name] = {**gains, **{tag: refit[tag] for tag in FRICTION_TAGS}}
                commands.append(command)
        if sets:
            write_sets(seed, friction, fcommand, sets, commands, examples, args.robust)
        assert all(math.isfinite(v) for s in sets.values() for v in s.values())


if __name__ == "__main__":
    main()
