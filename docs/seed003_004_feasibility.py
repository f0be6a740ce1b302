"""What the seed 003/004 models allow at most (docs/validation.md "Seeds 003/004": "Is the table's
PD claim reachable?", "What a friction compensator could remove").

    python docs/seed003_004_feasibility.py [--work out/seed003_004_feasibility] [--jobs 2] [--only-finger-compensators]

1. Seed 004's own linearised model (eqs 14-15) with its Table 3 constants: the natural frequency
   and damping of the valve-actuator transfer function, and the loop gain the claim needs. A PD on
   the type-1 plant K*wn^2/(s*(s^2 + 2*zeta*wn*s + wn^2)) has the velocity constant Kv = K*kp, and
   a sine of amplitude A at f Hz tracks with a velocity lag 2*pi*f*A/Kv; the claimed 0.85 deg on
   20 deg / 0.5 Hz needs Kv >= 74 1/s. Routh on s^3 + 2*zeta*wn*s^2 + wn^2*(1 + K*kd)*s + wn^2*K*kp
   bounds it by 2*zeta*wn*(1 + K*kd): derivative gain lifts the bound only by moving the
   resonance up to wn*sqrt(1 + K*kd), where the valve's lag and the sampling take the margin.
2. softplc's nonlinear table (plant/seed004_rotary.yaml, the experiment's ladder PD): the best max
   error over a Kp x Kd grid of the `pd` controller on the sine case, for the printed rig and for
   variants that are NOT the paper's (the inertia J / 10, J / 100, the viscous friction x 10): how far
   the rig would have to differ from its printed constants before the claim comes within reach.
3. Both rigs with their stiction and Coulomb friction taken out (1e-6 lb; the viscous term kept):
   the hand PD's errors there are the floor any friction compensator could bring the PD down to.
4. The finger's positioning claim (PD+FF < PD), the one a compensator could reach by 3: the hand
   PD against eq 35's compensator set every way its tags allow (Kf1 scaled down or off, Kf0 up,
   the rest band Alpha and the breakaway band FfBand widened, fed the reference's velocity), each
   over NOISE_SEEDS realisations of the sensor noise (plant `sensor.seed`). The steady error is a
   stick-slip cycle, so one run's figure moves with any small change; the spread over the seeds
   says whether a difference between two rows is the controller's or chance.

Every run is `softplc experiment seed003|seed004` (run_suite) with `--plant` a variant of the rig's
plant file (`base:` it, one section changed); results go to WORK/<rig>_<variant>/results.json and
WORK/summary.json. Nothing here feeds a test.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from softplc.apps.experiments.seed003_004 import run_suite
from softplc.apps.experiments.seed003_004_protocol import KG_PER_LB_S2_IN, SEED003

# seed 004 Table 3 (names read alphabetically, docs/plant.md), SI
A_P, D_F, J, M_P, V0 = 3.4636e-4, 0.014, 1.678e-3, 2.1, 1.6767e-5
KAPPA, R_GAS, T_S = 1.4, 287.0, 293.0
P0 = 0.4013e6           # Pa: the rig's reset pressure (plant/seed004_rotary.yaml, chosen: (ps + pe)/2)
C2_SEED003 = 9.74367e-11  # kg/(s*Pa): seed 003 Table 3's k2 for the same MPYE-5-M5 (seed 004 prints none)
AMP_DEG, FREQ_HZ, CLAIM_PD_DEG = 20.0, 0.5, 0.85
KP_GRID = (0.0025, 0.005, 0.01, 0.02, 0.04, 0.08)      # V/deg
KD_GRID = (0.0, 0.0005, 0.001, 0.002, 0.004, 0.008)    # V*s/deg


def rack_mass_lb_s2_in(j: float) -> float:
    return (2 * M_P + 4 * j / D_F**2) / KG_PER_LB_S2_IN


#: variant -> the plant-file sections it lays over the rig's (`base:`); the rack mass is 2*m_p + 4*J/d_f^2
TABLE_VARIANTS = {
    "printed": {},
    "J/10": {"payload": {"mass": rack_mass_lb_s2_in(J / 10)}},
    "J/100": {"payload": {"mass": rack_mass_lb_s2_in(J / 100)}},
    "viscous x10": {"friction": {"viscous": 7.0969}},
}
UNITS = {"mass": "lb*s^2/in", "viscous": "lb*s/in", "stiction": "lb", "coulomb": "lb", "seed": "\"1\""}
NO_FRICTION = {"friction": {"stiction": 1e-6, "coulomb": 1e-6}}
RIGS = {"seed003": "plant/seed003_finger.yaml", "seed004": "plant/seed004_rotary.yaml"}
NOISE_SEEDS = range(1, 12)   # the finger's shipped sensor.seed is 3
#: part 4: eq 35's compensator (examples/seed003_finger.yaml: Kf0 5.717e-5 V/N, Kf1 4.794e-5 V*s/N,
#: Alpha 0.05 mm/s, FfBand 0.005 mm) changed one way at a time; (controller, tags over `hand`)
FINGER_COMPENSATORS = {
    "PD": ("pd", {}),
    "eq 35 as shipped": ("pd_ff", {}),
    "Kf1 / 2": ("pd_ff", {"Kf1": 2.397e-5}),
    "Kf1 / 4": ("pd_ff", {"Kf1": 1.1985e-5}),
    "Kf1 = 0": ("pd_ff", {"Kf1": 0.0}),
    "Kf1 = 0, Kf0 x 10": ("pd_ff", {"Kf1": 0.0, "Kf0": 5.717e-4}),
    "Kf1 = 0, Kf0 x 100": ("pd_ff", {"Kf1": 0.0, "Kf0": 5.717e-3}),
    "Alpha 0.5 mm/s": ("pd_ff", {"Alpha": 0.5}),
    "Alpha 2 mm/s": ("pd_ff", {"Alpha": 2.0}),
    "FfBand 0.02 mm": ("pd_ff", {"FfBand": 0.02}),
    "no breakaway term at rest": ("pd_ff", {"FfBand": 1e9}),
    "fed the reference's velocity": ("pd_ffref", {}),
}


def linear_model() -> dict[str, float]:
    """Eq 15 with Table 3: wn (rad/s), zeta (with seed 003's c2), and the claim's Kv (1/s)."""
    inertia = M_P * D_F**2 + 2 * J
    wn = math.sqrt(2 * KAPPA * A_P**2 * D_F**2 * P0 / (inertia * V0))
    zeta = 0.5 * C2_SEED003 * KAPPA * R_GAS * T_S * math.sqrt(inertia / (2 * KAPPA * A_P**2 * D_F**2 * P0 * V0))
    kv_needed = 2 * math.pi * FREQ_HZ * AMP_DEG / CLAIM_PD_DEG
    return {"wn_rad_s": wn, "fn_hz": wn / (2 * math.pi), "zeta": zeta, "kv_needed_1_s": kv_needed,
            "kv_bound_kd0_1_s": 2 * zeta * wn, "one_plus_K_kd_needed": kv_needed / (2 * zeta * wn)}


def variant_plant(work: Path, seed: str, name: str, sections: dict) -> Path:
    """A plant file that is the rig's with `sections` laid over it (`base:`), in WORK."""
    lines = [f"base: {(ROOT / RIGS[seed]).resolve()}"]
    for section, values in sections.items():
        lines.append(f"{section}:")
        lines += [f"  {key}: {{value: {value:.9e}, unit: {UNITS[key]}, source: \"{name}: not the paper's\"}}"
                  for key, value in values.items()]  # (YAML reads 1e-06 without a point as text)
    path = work / f"{seed}_{name.replace('/', '_').replace(' ', '_')}.yaml"
    path.write_text("\n".join(lines) + "\n")
    return path


def rows_on(work: Path, seed: str, name: str, sections: dict, jobs: int, **kw) -> list[dict]:
    plant = variant_plant(work, seed, name, sections)
    return run_suite(seed, work / plant.stem, plant=plant, jobs=jobs, progress=None, report=False,
                     tuned=work / "none.yaml", **kw)


def finger_compensators(work: Path, jobs: int) -> dict[str, dict[str, float]]:
    """Part 4: the finger's max steady positioning error (mm) of each FINGER_COMPENSATORS row over
    the noise seeds: median, min, max. A row without tags is the controller's `hand` set."""
    hand = SEED003.gain_sets["hand"]
    set_of = {name: f"c{i}" if tags else "hand" for i, (name, (_c, tags)) in enumerate(FINGER_COMPENSATORS.items())}
    by_controller: dict[str, dict[str, dict]] = {}
    for name, (controller, tags) in FINGER_COMPENSATORS.items():
        by_controller.setdefault(controller, {})
        if tags:
            by_controller[controller][set_of[name]] = {**hand, **tags}
    errors: dict[str, list[float]] = {name: [] for name in FINGER_COMPENSATORS}
    for noise_seed in NOISE_SEEDS:
        found = {}
        for controller, sets in by_controller.items():
            kw = {}
            if sets:
                kw["gain_sets"] = work / f"finger_{controller}.yaml"
                kw["gain_sets"].write_text(yaml.safe_dump(sets))
            rows = rows_on(work, "seed003", f"noise seed {noise_seed}", {"sensor": {"seed": noise_seed}}, jobs,
                           cases="positioning", controllers=controller, **kw)
            found.update({(r["controller"], r["gain_set"]): r["max_error"] for r in rows})
        for name, (controller, _tags) in FINGER_COMPENSATORS.items():
            errors[name].append(found[(controller, set_of[name])])
    print(f"finger, 2 mm positioning, max steady error (mm) over {len(NOISE_SEEDS)} noise seeds: median [min, max]"
          "     paper PD 0.07, PD+FF 0.04")
    out = {}
    for name, values in errors.items():
        values.sort()
        out[name] = {"median": values[len(values) // 2], "min": values[0], "max": values[-1]}
        print(f"  {name:<30} {out[name]['median']:.4f} [{values[0]:.4f}, {values[-1]:.4f}]")
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--work", default="out/seed003_004_feasibility")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--only-finger-compensators", action="store_true", help="part 4 alone")
    args = ap.parse_args()
    work = (ROOT / args.work).resolve()
    work.mkdir(parents=True, exist_ok=True)
    if args.only_finger_compensators:
        finger_compensators(work, args.jobs)
        return
    lin = linear_model()
    print("eq 15, Table 3 (p0 0.40 MPa, c2 = seed 003's k2): "
          f"wn {lin['wn_rad_s']:.1f} rad/s ({lin['fn_hz']:.2f} Hz), zeta {lin['zeta']:.4f}; "
          f"the claim's {CLAIM_PD_DEG} deg needs Kv >= {lin['kv_needed_1_s']:.0f} 1/s, "
          f"the PD bound without kd is {lin['kv_bound_kd0_1_s']:.2f} 1/s: 1 + K*kd >= {lin['one_plus_K_kd_needed']:.0f}")
    grid = work / "grid.yaml"
    grid.write_text(yaml.safe_dump({f"kp{kp}_kd{kd}": {"Kp": kp, "Kd": kd} for kp in KP_GRID for kd in KD_GRID}))
    summary = {"linear": lin, "grid": {"Kp": KP_GRID, "Kd": KD_GRID}, "variants": {}, "no_friction": {}}
    print(f"{'variant':<12} best max error (deg) at Kp, Kd      paper PD {CLAIM_PD_DEG}")
    for name, sections in TABLE_VARIANTS.items():
        rows = [r for r in rows_on(work, "seed004", name, sections, args.jobs, cases="sine", controllers="pd", gain_sets=grid)
                if r["gain_set"] != "hand"]
        best = min(rows, key=lambda r: r["max_error"])
        summary["variants"][name] = {"best_max_error_deg": best["max_error"], "Kp": best["tags"]["Kp"],
                                     "Kd": best["tags"]["Kd"],
                                     "table": {r["gain_set"]: r["max_error"] for r in rows}}
        print(f"{name:<12} {best['max_error']:8.3f}  at Kp {best['tags']['Kp']:g} V/deg, Kd {best['tags']['Kd']:g} V*s/deg")
    print("the hand PD with and without the rigs' stiction and Coulomb friction (max error):")
    for seed in RIGS:
        with_f = {r["case"]: r["max_error"] for r in rows_on(work, seed, "printed", {}, args.jobs, controllers="pd")
                  if r["controller"] == "pd" and r["gain_set"] == "hand"}
        without = {r["case"]: r["max_error"] for r in rows_on(work, seed, "no friction", NO_FRICTION, args.jobs, controllers="pd")
                   if r["controller"] == "pd" and r["gain_set"] == "hand"}
        summary["no_friction"][seed] = {case: {"with": with_f[case], "without": without[case]} for case in with_f}
        for case, value in with_f.items():
            print(f"  {seed} {case:<16} {value:9.4f} -> {without[case]:9.4f}")
    summary["finger_compensators"] = finger_compensators(work, args.jobs)
    (work / "summary.json").write_text(json.dumps(summary, indent=1))
    print(f"wrote {work / 'summary.json'}")


if __name__ == "__main__":
    main()
