"""DIR/report.md of `softplc experiment seed001`: our runs beside the paper's Tables 4-8, Figs 5-12
and eq 10, with figures, and a plain statement of where and why the numbers differ.

Everything in the report comes from results.json, the traces and the plant file, so the report is
the same for any --jobs.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from softplc.apps.experiments import common
from softplc.apps.experiments import seed001_protocol as P
from softplc.plant.params import PlantParams
from softplc.plant.stiffness import adiabatic_stiffness_lb_in
from softplc.rig.module import TRACE_COLUMNS

N_PER_MM_PER_LB_IN = 4.44822 / 25.4


def _fmt(v, digits: int = 2) -> str:
    return "-" if v is None else f"{v:+.{digits}f}"


def _plain(v, digits: int = 2) -> str:
    return "-" if v is None else f"{v:.{digits}f}"


def _trace(out: Path, name: str) -> np.ndarray:
    return np.loadtxt(out / "traces" / f"{name}.csv", delimiter=",", skiprows=1, ndmin=2)


def plot_runs(out: Path, names: list[str], labels: list[str], title: str, path: Path, reverse: bool = False) -> None:
    """Position against time for the named runs, with their targets."""
    plt = common.plt()
    fig, ax = plt.subplots(figsize=(7.0, 3.6))
    col = TRACE_COLUMNS.index("x")
    for name, label in zip(names, labels):
        tr = _trace(out, name)
        ax.plot(tr[:, 0], tr[:, col] * 25.4, lw=1.0, label=label)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("position (mm)")
    if reverse:
        ax.invert_yaxis()
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def sweep_stats(rows: list[dict]) -> dict[int, list[dict]]:
    """Per pressure, per DC_MIN (ascending): the six moves' mean and worst |final error|, how many
    end within the band, the mean limit cycle and how many reached the band at all."""
    out: dict[int, list[dict]] = {}
    for kpa in P.PRESSURES_KPA:
        for dc in sorted({r["dc_min_extend_pct"] for r in rows if r["blind_kpa"] == kpa}):
            rs = [r for r in rows if r["blind_kpa"] == kpa and r["dc_min_extend_pct"] == dc]
            errs = [abs(r["final_error_mm"]) for r in rs]
            out.setdefault(kpa, []).append({
                "dc_min": dc, "n": len(rs), "mean_abs_error_mm": float(np.mean(errs)), "worst_mm": max(errs),
                "within_band": sum(e <= P.BAND_MM for e in errs),
                "mean_cycle_mm": float(np.mean([r["limit_cycle_mm"] for r in rs])),
                "reached_band": sum(r["time_to_band_s"] is not None for r in rs)})
    return out


def tradeoff_rows(stats: dict[int, list[dict]]) -> list[list[str]]:
    """Per pressure: mean |error| / mean cycle (mm) at Table 8's DC_MIN, under the no-flow limit
    (20 %) and at 80-100 %."""
    def cell(rows: list[dict]) -> str:
        if not rows:
            return "-"
        return (f"{float(np.mean([r['mean_abs_error_mm'] for r in rows])):.2f} / "
                f"{float(np.mean([r['mean_cycle_mm'] for r in rows])):.2f}")
    out = []
    for kpa, st in stats.items():
        table8 = P.DC_MIN[(kpa, 0.0)]
        out.append([f"{kpa} kPa", f"{table8:g} %", cell([r for r in st if r["dc_min"] == table8]),
                    cell([r for r in st if 0.0 < r["dc_min"] < 25.0]), cell([r for r in st if r["dc_min"] >= 80.0])])
    return out


def plot_sweep(stats: dict[int, list[dict]], path: Path) -> None:
    plt = common.plt()
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9.0, 3.4))
    for kpa, rows in stats.items():
        dc = [s["dc_min"] for s in rows]
        line, = ax1.plot(dc, [s["mean_abs_error_mm"] for s in rows], "o-", label=f"{kpa} kPa")
        ax2.plot(dc, [s["mean_cycle_mm"] for s in rows], "s-", color=line.get_color(), label=f"{kpa} kPa")
        for ax in (ax1, ax2):
            ax.axvline(P.DC_MIN[(kpa, 0.0)], color=line.get_color(), ls="--", lw=0.8)
    for ax, title in ((ax1, "mean |final error| (mm)"), (ax2, "mean limit cycle, peak to peak (mm)")):
        ax.axvline(25.0, color="grey", ls=":", lw=1)
        ax.set_yscale("symlog", linthresh=0.1)
        ax.set_xlabel("DC_MIN (%)  (dashed: Table 8)")
        ax.set_title(title, fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def stiffness_rows(params: PlantParams) -> list[tuple]:
    """Eq 10 (4*P1*A1/L, gauge P1, no tubing) from this rig's numbers beside the paper's, and the
    model's own small-signal stiffness at mid-stroke: adiabatic (kappa) with absolute pressures and
    the file's dead volumes, and its isothermal value (/kappa)."""
    a1_m2 = params.area_blind_in2 * 0.0254 ** 2
    length_m = params.stroke_in * 0.0254
    mid = params.stroke_in / 2.0
    rows = []
    for blind, rod in P.PRESSURES_KPA.items():
        eq10 = 4.0 * blind * 1e3 * a1_m2 / length_m / 1000.0
        p1 = params.p_atm_psia + blind * 1000.0 / P.PA_PER_PSI
        p2 = params.p_atm_psia + rod * 1000.0 / P.PA_PER_PSI
        adiabatic = float(adiabatic_stiffness_lb_in(params, mid, p1, p2)) * N_PER_MM_PER_LB_IN
        rows.append((blind, P.PAPER_STIFFNESS_N_MM[blind], eq10, adiabatic / params.chamber_polytropic_index, adiabatic))
    return rows


def _final_table(index: dict, group: str, direction: str, paper: dict) -> list[str]:
    head = ["target"] + [f"{kpa} kPa: paper / softplc (cycle)" for kpa in P.PRESSURES_KPA]
    body = []
    for target in P.TARGETS_MM:
        cells = [f"{target:g} mm"]
        for i, kpa in enumerate(P.PRESSURES_KPA):
            r = index.get((group, kpa, direction, target))
            ours = "-" if r is None else f"{_fmt(r['final_error_mm'])} ({_plain(r['limit_cycle_mm'])})"
            cells.append(f"{paper[target][i]:+.2f} / {ours}")
        body.append(cells)
    return common.table(head, body)


def summary(rows: list[dict]) -> dict:
    """Shares of runs within the band, worst error, runs that limit-cycle (> 2 bands p-p)."""
    runs = [r for r in rows if r["group"] != "sweep"]
    errs = [abs(r["final_error_mm"]) for r in runs]
    return {
        "runs": len(runs),
        "within_band": sum(e <= P.BAND_MM for e in errs),
        "within_2band": sum(e <= 2 * P.BAND_MM for e in errs),
        "worst_mm": max(errs) if errs else None,
        "cycling": sum(r["limit_cycle_mm"] > 2 * P.BAND_MM for r in runs),
    }


def write_report(out: Path, rows: list[dict], params: PlantParams, *, command: str, mapper=map, wall_s: float = 0.0) -> Path:
    index = {(r["group"], r["blind_kpa"], r["direction"], r["target_mm"]): r for r in rows if r["group"] != "sweep"}
    sweep = [r for r in rows if r["group"] == "sweep"]
    plots: list[tuple] = []
    figures: list[tuple[str, str]] = []
    for group, label in (("no_load", "no load"), ("load", "1.64 kg load")):
        for direction in ("extend", "retract"):
            names = [index[(group, kpa, direction, x)]["name"] for kpa in P.PRESSURES_KPA for x in P.TARGETS_MM
                     if (group, kpa, direction, x) in index]
            if names:
                png = f"{group}_{direction}.png"
                by_name = {r["name"]: r for r in rows}
                labels = [f"{by_name[n]['blind_kpa']} kPa to {by_name[n]['target_mm']:g} mm" for n in names]
                plots.append((plot_runs, (out, names, labels, f"{label}, {direction}", out / png)))
                figures.append((png, f"{label}, {direction} (Figs 5-11)"))
    vertical = [r for r in rows if r["group"] == "vertical"]
    if vertical:
        plots.append((plot_runs, (out, [r["name"] for r in vertical],
                                  [f"{'down' if r['direction'] == 'extend' else 'up'} to {r['target_mm']:g} mm" for r in vertical],
                                  "vertical, 310/370 kPa, 1.64 kg (axis reversed: down is down)", out / "vertical.png", True)))
        figures.append(("vertical.png", "vertical (Fig 12)"))
    stats = sweep_stats(sweep)
    if sweep:
        plots.append((plot_sweep, (stats, out / "dc_min_sweep.png")))
        figures.append(("dc_min_sweep.png", "DC_MIN sweep: final error and limit cycle, six moves per point"))
    list(mapper(common.call, plots))

    s = summary(rows)
    lines = [
        "# Seed 001: PWM solenoid positioning (Thomas, Maul, Jayawiyanto 2005)",
        "",
        f"Command: `{command}`. {len(rows)} runs of {P.DURATION_S:g} s simulated each; controller "
        "`examples/seed001_pwm.yaml` (PD at 12 Hz, 12.5 %/mm, 0.8 %/(mm/s), +-0.1 mm band, 50 Hz PWM on the "
        "exhaust valve), rig `plant/seed001_rig.yaml` (docs/plant.md \"Seed 001 rig\": what is the paper's, "
        "what is derived, what is chosen). Final error = mean of the last 12 controller samples of the "
        "potentiometer reading minus the target; (cycle) = peak-to-peak of the true position over the last 2 s.",
        "",
        "## Summary",
        "",
        f"- {s['within_band']} of {s['runs']} runs end within +-0.1 mm, {s['within_2band']} within +-0.2 mm; "
        f"the worst final error is {_plain(s['worst_mm'])} mm (paper: most within +-0.1 mm, worst 0.19 mm "
        "horizontal, 0.36 mm vertical).",
        f"- {s['cycling']} of {s['runs']} runs still move more than 0.2 mm peak to peak in their last 2 s "
        "(a limit cycle about the target).",
        "",
    ]
    for title, group, direction, paper in (
            ("Table 4: no load, extending", "no_load", "extend", P.PAPER_EXTEND_NO_LOAD),
            ("Table 5: no load, retracting", "no_load", "retract", P.PAPER_RETRACT_NO_LOAD),
            ("Table 6: 1.64 kg, extending", "load", "extend", P.PAPER_EXTEND_LOAD),
            ("Table 6: 1.64 kg, retracting", "load", "retract", P.PAPER_RETRACT_LOAD)):
        if any(k[0] == group and k[2] == direction for k in index):
            lines += [f"## {title} (final error, mm)", "", *_final_table(index, group, direction, paper), ""]
    if vertical:
        body = []
        for target in P.TARGETS_MM:
            cells = [f"{target:g} mm"]
            for i, direction in enumerate(("extend", "retract")):
                r = index.get(("vertical", P.VERTICAL_KPA[0], direction, target))
                ours = "-" if r is None else f"{_fmt(r['final_error_mm'])} ({_plain(r['limit_cycle_mm'])})"
                cells.append(f"{P.PAPER_VERTICAL[target][i]:+.2f} / {ours}")
            body.append(cells)
        skips = {d: sum(r["band_skips"] for r in vertical if r["direction"] == d) for d in ("extend", "retract")}
        horizontal = [r for r in rows if r["group"] in ("no_load", "load")]
        lines += ["## Table 7: vertical, 310/370 kPa, 1.64 kg (final error, mm)", "",
                  *common.table(["target", "down (extending): paper / softplc (cycle)", "up (retracting): paper / softplc (cycle)"], body), "",
                  f"Band skips (the rod across the whole +-0.1 mm band between two 83 ms samples: the paper's vertical "
                  f"rig \"moves sufficiently fast as to cross the tolerance band ... in less than one sampling period\"): "
                  f"vertical {skips['extend']} down, {skips['retract']} up over {len(vertical)} runs; horizontal "
                  f"{sum(r['band_skips'] for r in horizontal)} over {len(horizontal)} runs.", ""]
    if sweep:
        lines += ["## Table 8 and the DC_MIN trade-off (no load, the six moves of Tables 4-5 per point)", "",
                  "The paper: too small a DC_MIN and \"the response time and accuracy of the controller will suffer\", "
                  "too large and \"the system can limit cycle about the desired position\"; below 25 % the valve passes "
                  "no air, so without DC_MIN the dead band is +-2 mm (25 % / 12.5 %/mm).", "",
                  "Mean |final error| / mean limit cycle (mm) over the six moves; one deterministic run each, and "
                  "stick-slip makes neighbouring DC_MIN values differ more than a trend would (the tables below).", "",
                  *common.table(["blind end", "Table 8 DC_MIN", "at Table 8's DC_MIN", "at 20 % (under the no-flow limit)", "at 80-100 %"],
                                tradeoff_rows(stats)), ""]
        for kpa, st in stats.items():
            body = [[f"{s['dc_min']:g} %", f"{s['mean_abs_error_mm']:.2f}", f"{s['worst_mm']:.2f}",
                     f"{s['within_band']}/{s['n']}", f"{s['mean_cycle_mm']:.2f}", f"{s['reached_band']}/{s['n']}"] for s in st]
            lines += [f"### {kpa} kPa", "", *common.table(["DC_MIN", "mean abs error (mm)", "worst (mm)", "within +-0.1 mm",
                                                         "mean cycle p-p (mm)", "reached the band"], body), ""]
    st = stiffness_rows(params)
    lines += ["## Eq 10: stiffness at mid-stroke (N/mm)", "",
              *common.table(["blind end", "paper", "eq 10, this rig's A1 and L", "model, isothermal (abs. P, dead volumes)", "model, adiabatic"],
                            [[f"{b} kPa", f"{p:.2f}", f"{e:.2f}", f"{i:.2f}", f"{a:.2f}"] for b, p, e, i, a in st]),
              "",
              "Eq 10 takes gauge pressure and no tubing; the model's air springs use absolute pressure, both chambers "
              "and the dead volumes, so they are stiffer (absolute pressure) and softer (tubing) at once.", ""]
    lines += ["## Where and why the numbers differ", "", *differences(rows, s), "", "## Figures", ""]
    lines += [f"![{text}]({png})" for png, text in figures]
    path = out / "report.md"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def differences(rows: list[dict], s: dict) -> list[str]:
    """Plain statements from the measured rows (no numbers the runs did not produce)."""
    out = []
    sweep = [r for r in rows if r["group"] == "sweep"]
    horizontal = [r for r in rows if r["group"] in ("no_load", "load")]
    if horizontal:
        cyc = [r["limit_cycle_mm"] for r in horizontal]
        out.append(
            f"- Final errors: {s['within_band']} of {s['runs']} runs within +-0.1 mm against most of the paper's. "
            f"The horizontal runs' limit cycles reach {max(cyc):.2f} mm peak to peak (median {float(np.median(cyc)):.2f} mm). "
            "The valve flow is derived from Table 3's k_valve = 0.75 mm/(%*s) (75 mm/s at 100 % duty); at the Table 8 "
            "DC_MIN the rod then runs several mm/s once it breaks away, so it can cross the 0.2 mm band within one 83 ms "
            "sample - what the paper saw only on the vertical rig. The paper's +-0.1 mm implies far less flow at "
            "DC_MIN than its own linear valve gain gives, i.e. a valve much more nonlinear near its 25 % threshold "
            "than the text describes (no flow curve, no valve data are given).")
    if sweep:
        stuck = [r for r in sweep if 0.0 < r["dc_min_extend_pct"] < 25.0]
        big = [r for r in sweep if r["dc_min_extend_pct"] >= 80.0]
        if stuck:
            reached = sum(r["time_to_band_s"] is not None for r in stuck)
            worst = max(abs(r["final_error_mm"]) for r in stuck)
            out.append(f"- Too small: with DC_MIN under the valve's 25 % no-flow limit, {reached} of {len(stuck)} moves "
                       f"ever reach the band; final errors up to {worst:.2f} mm (the paper's +-2 mm dead band estimate).")
        if big:
            out.append(f"- Too large: at DC_MIN >= 80 % the mean limit cycle is "
                       f"{float(np.mean([r['limit_cycle_mm'] for r in big])):.2f} mm peak to peak.")
        out.append("- DC_MIN 0 (no minimum) is not a dead band here: with no flow below 25 % the exhaust does nothing "
                   "near the target, but the fill valves still switch with the sign of u, and a released chamber "
                   "refilling from its regulator moves the rod by itself.")
    out.append("- Friction is Table 3's 45 N Coulomb for every case (the paper's figure is for the loaded rig at "
               "414 kPa); stiction is chosen 10 % above it. The no-load moving mass (0.20 kg) is derived from the 54 Hz "
               "resonance the discussion gives. The rod diameter, tubing, valve areas and timing and the A/D are derived "
               "or chosen (plant/seed001_rig.yaml says which).")
    if math.isfinite(s["worst_mm"] or math.nan):
        out.append("- The paper's errors come from one run each on a real rig whose regulators never balance exactly "
                   "(\"most experiments had a positioning error that was either always positive or always negative\"); "
                   "here the regulators balance to the model's areas, and each case is one deterministic run.")
    return out
