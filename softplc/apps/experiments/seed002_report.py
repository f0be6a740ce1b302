"""The seed 002 experiment's report: DIR/report.md with PNG figures (step responses as the
paper's Figs 4-7, rise times against load and supply pressure beside the paper's) and tables
setting the measured numbers beside the paper's statements.

`write_report(results, traces, out_dir, meta, mapper)` is called by `seed002.run_seed002`;
`results` are the rows of results.json, `traces` the arrays keyed (gains, load kg, supply bar).
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path

from softplc.apps.experiments import common
from softplc.apps.experiments.seed002_protocol import (
    BAND_FRACTION,
    BASE_LOAD_KG,
    BASE_SUPPLY_BAR,
    FINAL_WINDOW_S,
    PAPER_MOVE_MM,
    X0_MM,
)
from softplc.motion.axis_vectors import COL

#: the paper's numbers (§4.1, §4.2, conclusion); loads and pressures are experiments (Figs 6, 7)
PAPER_SIM_TIME_TO_TARGET_S = 0.55
PAPER_SIM_STEADY_ERROR_MM = 0.2   # 2e-4 m, 0.1 %
PAPER_EXP_TIME_TO_TARGET_S = 0.4
PAPER_EXP_STEADY_ERROR_PCT = 0.1
PAPER_RISE_LOAD_S = {0.5: 0.28, 2.5: 0.4, 5.0: 0.48}     # experiment, Fig 6
PAPER_RISE_SUPPLY_S = {3.0: 0.3, 4.0: 0.25, 6.0: 0.15}   # experiment, Fig 7
LABEL = {"simulation": "simulation gains (Kp 0.028, Ki 0.00285, Kd 0.0098)",
         "experimental": "experimental gains (Kp 0.018, Ki 0.0025, Kd 0.000125)"}


def _f(x, digits: int = 3) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "–"
    return f"{x:.{digits}f}"


def _index(results: list[dict]) -> dict:
    return {(r["gains"], r["load_kg"], r["supply_bar"]): r for r in results}


def _loads(results: list[dict], gains: str) -> list[dict]:
    return sorted((r for r in results if r["gains"] == gains and r["supply_bar"] == BASE_SUPPLY_BAR), key=lambda r: r["load_kg"])


def _supplies(results: list[dict], gains: str) -> list[dict]:
    return sorted((r for r in results if r["gains"] == gains and r["load_kg"] == BASE_LOAD_KG), key=lambda r: r["supply_bar"])


# ---- figures ----------------------------------------------------------------------------------
def plot_responses(traces: dict, rows: list[dict], label: str, legend: str, title: str, path: Path) -> None:
    """Position (mm) and controller output u (V) against time, one line per run."""
    plt = common.plt()
    fig, (a, b) = plt.subplots(2, 1, figsize=(8, 6.4), sharex=True)
    for r in rows:
        tr = traces.get((r["gains"], r["load_kg"], r["supply_bar"]))
        if tr is None:
            continue
        t = tr[:, COL["t"]]
        name = legend.format(**r)
        a.plot(t, tr[:, COL["x"]] * 25.4, lw=1.1, label=name)
        b.plot(t, tr[:, COL["V_com"]], lw=0.8, label=name)
    if rows:
        a.axhline(rows[0]["target_mm"], color="k", lw=0.6, ls="--", label="x_d = 200 mm")
        a.axhspan(rows[0]["target_mm"] - rows[0]["band_mm"], rows[0]["target_mm"] + rows[0]["band_mm"], color="g", alpha=0.12,
                  label=f"± {BAND_FRACTION * 100:g} % band")
    a.set_ylabel("piston position x (mm)")
    a.set_title(f"{title}: {label}", fontsize=10)
    b.set_ylabel("u (V); u1 = 2.5 + u, u2 = 2.5 − u")
    b.axhspan(-0.2, 0.3, color="0.5", alpha=0.15, label="dead zone (both valves shut)")
    b.set_xlabel("time (s)")
    for ax in (a, b):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="lower right" if ax is a else "upper right")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def plot_rise_times(results: list[dict], gains: list[str], path: Path) -> None:
    """Rise time (10-90 %) against load and supply pressure, softplc's per gain set and the paper's."""
    plt = common.plt()
    fig, axs = plt.subplots(1, 2, figsize=(10, 3.8))
    for k, g in enumerate(gains):
        for ax, rows, key in ((axs[0], _loads(results, g), "load_kg"), (axs[1], _supplies(results, g), "supply_bar")):
            xs = [r[key] for r in rows]
            ys = [math.nan if r["rise_time_s"] is None else r["rise_time_s"] for r in rows]
            ax.plot(xs, ys, "o-", color=f"C{k}", label=f"softplc, {g} gains")
    axs[0].plot(list(PAPER_RISE_LOAD_S), list(PAPER_RISE_LOAD_S.values()), "ks--", mfc="none", label="paper (experiment, Fig 6)")
    axs[1].plot(list(PAPER_RISE_SUPPLY_S), list(PAPER_RISE_SUPPLY_S.values()), "ks--", mfc="none", label="paper (experiment, Fig 7)")
    axs[0].set_xlabel(f"load (kg), {BASE_SUPPLY_BAR:g} bar")
    axs[1].set_xlabel(f"supply pressure (bar gauge), {BASE_LOAD_KG:g} kg")
    for ax in axs:
        ax.set_ylabel("rise time 10-90 % (s)")
        ax.set_ylim(bottom=0)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


# ---- tables -----------------------------------------------------------------------------------
def run_table(results: list[dict]) -> list[str]:
    head = ["gains", "load (kg)", "supply (bar)", "x0 (mm)", "final error (mm)", "final error (%)", "ripple (mm)",
            "overshoot (mm)", "rise 10-90 % (s)", "to 90 % (s)", "to band (s)", "settling (s)", "u max (V)", "PID overlaps"]
    body = [(r["gains"], f"{r['load_kg']:g}", f"{r['supply_bar']:g}", f"{r['x0_mm']:g}", _f(r["final_error_mm"], 2),
             _f(r["final_error_pct"], 2), _f(r["final_ripple_mm"], 2), _f(r["overshoot_mm"], 2), _f(r["rise_time_s"]),
             _f(r["t90_s"]), _f(r["time_to_band_s"]), _f(r["settling_time_s"]), _f(r["u_max_v"], 2), r["pid_overlaps"])
            for r in results]
    return common.table(head, body)


def comparison(results: list[dict]) -> list[tuple[str, str, str]]:
    """(the paper says, softplc gives, where) for the numbers the paper states."""
    index = _index(results)
    out = []
    sim = index.get(("simulation", BASE_LOAD_KG, BASE_SUPPLY_BAR))
    if sim is not None:
        out.append(("§4.1 simulation: reaches 0.2 m after 0.55 s, no overshoot",
                    (f"90 % at {_f(sim['t90_s'])} s, within ±{sim['band_mm']:g} mm first at {_f(sim['time_to_band_s'])} s, "
                    f"overshoot {_f(sim['overshoot_mm'], 1)} mm, settled: {_f(sim['settling_time_s'])} s"),
                    "simulation gains, 5 bar, 0.5 kg, from 0 m"))
        out.append(("§4.1 simulation: steady error 2e-4 m (0.1 %)",
                    (f"{_f(sim['final_error_mm'], 2)} mm ({_f(sim['final_error_pct'], 2)} %), ripple {_f(sim['final_ripple_mm'], 1)} mm peak-to-peak "
                    f"over the last {FINAL_WINDOW_S:g} s"), "same run"))
    exp = index.get(("experimental", BASE_LOAD_KG, BASE_SUPPLY_BAR))
    if exp is not None:
        out.append(("§4.2 experiment: about 0.4 s to 0.2 m, steady error 0.1 %",
                    (f"90 % at {_f(exp['t90_s'])} s, within ±{exp['band_mm']:g} mm at {_f(exp['time_to_band_s'])} s; "
                    f"final error {_f(exp['final_error_mm'], 2)} mm ({_f(exp['final_error_pct'], 2)} %), overshoot {_f(exp['overshoot_mm'], 1)} mm"),
                    "experimental gains, 5 bar, 0.5 kg, from 0.02 m"))
        out.append(("§4.2 Fig 5c: u1 about 4.5 V initially (u about 2 V)",
                    f"u max {_f(exp['u_max_v'], 2)} V (u1 = {_f(min(5.0, 2.5 + exp['u_max_v']), 2)} V after the 0-5 V clamp)", "same run"))
    for g in ("experimental", "simulation"):
        rows = _loads(results, g)
        if len(rows) > 1:
            paper = ", ".join(f"{m:g} kg {s:g} s" for m, s in PAPER_RISE_LOAD_S.items())
            ours = ", ".join(f"{r['load_kg']:g} kg {_f(r['rise_time_s'])} s (overshoot {_f(r['overshoot_mm'], 1)} mm)" for r in rows)
            out.append((f"Fig 6 rise times (experiment): {paper}", ours, f"{g} gains, 5 bar"))
        rows = _supplies(results, g)
        if len(rows) > 1:
            paper = ", ".join(f"{p:g} bar {s:g} s" for p, s in PAPER_RISE_SUPPLY_S.items())
            ours = ", ".join(f"{r['supply_bar']:g} bar {_f(r['rise_time_s'])} s" for r in rows)
            out.append((f"Fig 7 rise times (experiment): {paper}", ours, f"{g} gains, 0.5 kg"))
    return out


def _trend(rows: list[dict], key: str) -> str:
    """'rises', 'falls' or 'is not monotonic' for the rise time along rows (sorted by key)."""
    ys = [r["rise_time_s"] for r in rows]
    if len(ys) < 2 or any(y is None for y in ys):
        return "cannot be told (a run did not rise)"
    if all(b > a for a, b in itertools.pairwise(ys)):
        return "rises"
    if all(b < a for a, b in itertools.pairwise(ys)):
        return "falls"
    return "is not monotonic"


def differences(results: list[dict]) -> list[str]:
    """Where and why the numbers differ, from the results (no number is written in by hand)."""
    index = _index(results)
    L = ["## Where and why the numbers differ", ""]
    sim = index.get(("simulation", BASE_LOAD_KG, BASE_SUPPLY_BAR))
    if sim is not None:
        settles = sim["settling_time_s"] is not None
        L += [(f"- **Simulation gains** (on `{sim.get('plant')}`). " + (
            f"Settled within ±{sim['band_mm']:g} mm at {_f(sim['settling_time_s'])} s, 90 % of the move at "
            f"{_f(sim['t90_s'])} s against the paper's 0.55 s to the target, overshoot {_f(sim['overshoot_mm'], 1)} mm, "
            f"final error {_f(-sim['final_error_mm'], 2)} mm beyond the target ({_f(sim['final_error_pct'], 2)} %, the "
            "paper's 0.1 %). " if settles else
            f"The loop does not settle: u swings up to {_f(sim['u_max_v'], 1)} V, the piston passes the target by up to "
            f"{_f(sim['overshoot_mm'], 1)} mm, {_f(sim['final_ripple_mm'], 1)} mm peak-to-peak at the end. ") +
            "Kd = 0.0098 V per mm/s is velocity feedback of 9.8 V per m/s: Kd·v equals Kp·e at v = (Kp/Kd)·e, 0.57 m/s at "
            "200 mm of error, so the derivative sets the whole approach, and how fast it is depends on the friction and "
            "flow the paper does not print. The paper simulated its own model, so without `--plant` these gains run on "
            "plant/seed002_paper_model.yaml: the rig with static valves (eqs 1-6 have no dynamics; 0.1 ms) and the exact "
            "position (no ADC, no noise). On the rig file (2 ms valve lag, 12-bit ADC with 0.02 mm noise: "
            "`--plant plant/seed002_rig.yaml --gains simulation`) the same gains chatter and do not settle: one A/D count "
            "(0.073 mm) a millisecond is 0.72 V of derivative, which kicks the valves out of their dead zone - the reason, "
            "in the model at least, that the paper's experiment used a Kd 78 times smaller.")]
    exp = index.get(("experimental", BASE_LOAD_KG, BASE_SUPPLY_BAR))
    if exp is not None:
        L += [(f"- **Steady error.** With the experimental gains the piston stops {_f(exp['final_error_mm'], 1)} mm "
               f"({_f(exp['final_error_pct'], 1)} %) short after {exp['duration_s']:g} s, against the paper's 0.1 %. The valves' "
               "dead zone (Table 1: 2.3-2.8 V, |u| < 0.2 V shuts both) with Kp = 0.018 V/mm leaves an 11 mm band in which "
               "only the integral acts, and Ki = 0.0025 V/(mm s) needs many seconds to build the missing tenths of a volt "
               "from a few mm of error; LuGre's static friction (chosen: 10.9 N, 4.5 % of A1 x 5 bar) holds the piston meanwhile. "
               "The real valves' dead zone, friction and sensor are not those of the model.")]
    for g in ("experimental", "simulation"):
        loads, supplies = _loads(results, g), _supplies(results, g)
        if len(loads) > 1:
            L += [(f"- **Load ({g} gains).** The paper's rise time grows with the load (0.28, 0.4, 0.48 s); softplc's "
                   f"{_trend(loads, 'load_kg')} with it: " + ", ".join(
                       f"{r['load_kg']:g} kg {_f(r['rise_time_s'])} s (overshoot {_f(r['overshoot_mm'], 1)} mm, "
                       + (f"settled at {_f(r['settling_time_s'])} s)" if r["settling_time_s"] is not None else "not settled)") for r in loads) + ". "
                   + ("The light load is braked by the rod chamber's rising pressure and stalls short of 90 % (a staircase "
                      "approach); a heavier one carries its momentum through, reaches 90 % sooner, then overshoots and oscillates "
                      "about the target: with Kd = 0.000125 the loop has almost no damping but the friction's. "
                      if g == "experimental" else "")
                   + "The paper's rise times are of its experiment, whose piston also 'remains at the original position' for the "
                   "first 0.15 s (the model starts at once: vented chambers, 1 mm dead volumes). The LuGre parameters (σ1 = √(σ0·M) "
                   "chosen at 0.5 kg) are kept for every load.")]
        if len(supplies) > 1:
            L += [(f"- **Supply pressure ({g} gains).** The paper's rise time falls as the pressure rises (0.3, 0.25, 0.15 s at "
                   f"3, 4, 6 bar); softplc's {_trend(supplies, 'supply_bar')}: " + ", ".join(
                       f"{r['supply_bar']:g} bar {_f(r['rise_time_s'])} s" for r in supplies) + ".")]
    L += [("- **Valve gains.** Table 1's K_V1 = 5e-7 m²/V opens 1.25e-6 m² at 2.5 V: choked at 6 bar absolute about 88 Nl/min, "
           "far below the valves' rated 720 l/min (§2.1). The paper simulates with these gains, and so does softplc; "
           "the real valves can pass about eight times more air."),
          ("- **Friction.** The paper identifies its LuGre parameters but prints none; the rig's are chosen (plant/seed002_rig.yaml, "
           "docs/plant.md 'Seed 002 rig'), scaled from the dissertation's cylinder. Friction sets the stall points and the "
           "steady error above."),
          ("- **Experiment vs simulation.** The load and pressure figures of the paper are measurements; softplc's are a "
           "simulation of the paper's model with chosen friction, lags and sensor, so agreement there is not expected to be close."), ""]
    return L


def write_report(results: list[dict], traces: dict, out_dir: Path, meta: dict, mapper=map) -> list[Path]:
    """Write report.md and its figures into out_dir; returns the files written."""
    out = Path(out_dir)
    files: list[Path] = []
    plots: list[tuple] = []
    gains = list(meta.get("gains") or dict.fromkeys(r["gains"] for r in results))
    L = ["# Seed 002: PID with two 3/2 proportional valves", ""]
    L += [f"Command: `{meta.get('command') or 'softplc experiment seed002'}`  ",
          f"{len(results)} runs of {meta.get('duration_s', 0):g} s in **{meta.get('wall_s', 0):.1f} s wall** on {meta.get('jobs', 1)} worker process(es).  ",
          f"Controller: `{meta.get('project')}` (ladder/seed002_pid.yaml in a 1 ms periodic task). Rig: `{meta.get('plant')}`; "
          f"the simulation gains on `{meta.get('paper_model')}` (the paper's simulation model).", "",
          ("Results: `results.json` (one row per run, sorted by gain set, load, supply; the same bytes for any `--jobs`); "
          "traces: `traces/<gains>_<load>kg_<supply>bar.csv` (columns t, x, dx, x_com, dx_com, P1, P2, Q1, Q2, V_com, x_plc; "
          "in, in/s, psia, SCFM, V; V_com is u)."), ""]
    L += ["## Method", "",
          ("Each run builds the project's controller with the piston at rest (vented chambers) at x0 — 0 m for the simulation "
           f"gains (Fig 4), {X0_MM['experimental'] / 1000:g} m for the experimental ones (Fig 5) — and the set point x_d = 0.2 m "
           "from the first scan. The ladder's PID (eq 18, e in mm, u in V) runs every 1 ms and writes u as Axis1's OutputOffset; "
           "the axis, servo-on with its own gains zeroed, puts u on the valve pair, which forms u1 = 2.5 + u, u2 = 2.5 − u (eq 19). "
           "Loads and supply pressures are the rig with `dataclasses.replace` of the moving mass and the supply pressure "
           "(bar gauge + the rig's 1.0e5 Pa atmosphere)."), "",
          (f"- **final error**: x_d − mean x over the last {FINAL_WINDOW_S:g} s (> 0: short of the target), and in % of the paper's "
          f"{PAPER_MOVE_MM / 1000:g} m move; **ripple**: peak-to-peak x over that window;"),
          "- **overshoot**: max x − x_d (0 if never beyond);",
          "- **rise 10-90 %**: from the first instant at 10 % of the move (x0 → x_d) to the first at 90 %; **to 90 %**: from t = 0;",
          (f"- **to band**: first instant within ±{BAND_FRACTION * 100:g} % of the move of x_d; **settling**: the instant after which x "
          "stays in that band to the end of the run (– if it is outside at the end)."),
          "- The paper does not define its rise time; 10-90 % is the usual one.", ""]
    L += ["## Beside the paper", ""]
    L += common.table(["the paper", "softplc", "run"], comparison(results)) + [""]
    L += differences(results)
    L += ["## All runs", ""] + run_table(results) + [""]
    bad = [r for r in results if r["controller_mode"] != "run" or r["faults"] or r["pid_overlaps"]]
    if bad:
        L += ["**Runs with faults or PID task overlaps:** " + "; ".join(
            f"{r['gains']} {r['load_kg']:g} kg {r['supply_bar']:g} bar (mode {r['controller_mode']}, {r['faults']} fault(s), "
            f"{r['pid_overlaps']} overlap(s))" for r in bad), ""]
    scans = [r["pid_scan_us"] for r in results if r["pid_scan_us"]["n"]]
    if scans:
        L += [(f"PID task: {sum(s['n'] for s in scans)} executions, emulated {min(s['min'] for s in scans):.1f}–"
               f"{max(s['max'] for s in scans):.1f} µs each (logix5550 cost model) in its 1000 µs period.")] + [""]
    L += ["## Responses", ""]
    index = _index(results)
    base = [index[(g, BASE_LOAD_KG, BASE_SUPPLY_BAR)] for g in gains if (g, BASE_LOAD_KG, BASE_SUPPLY_BAR) in index]
    figs = [("step.png", base, "all gain sets", "{gains} gains, from {x0_mm:g} mm", "0.2 m step, 0.5 kg, 5 bar (Figs 4, 5)")]
    for g in gains:
        figs.append((f"loads_{g}.png", _loads(results, g), LABEL[g], "{load_kg:g} kg", "loads at 5 bar (Fig 6)"))
        figs.append((f"supplies_{g}.png", _supplies(results, g), LABEL[g], "{supply_bar:g} bar", "supply pressures at 0.5 kg (Fig 7)"))
    for name, rows, label, legend, title in figs:
        if len(rows) < (1 if name == "step.png" else 2):
            continue
        keys = {(r["gains"], r["load_kg"], r["supply_bar"]) for r in rows}
        plots.append((plot_responses, ({k: traces[k] for k in keys if k in traces}, rows, label, legend, title, out / name)))
        files.append(out / name)
        L += [f"### {title}: {label}", "", f"![{title}]({name})", ""]
    if any(len(_loads(results, g)) > 1 or len(_supplies(results, g)) > 1 for g in gains):
        plots.append((plot_rise_times, (results, gains, out / "rise_times.png")))
        files.append(out / "rise_times.png")
        L += ["### Rise times beside the paper's (Figs 6, 7)", "", "![rise times](rise_times.png)", ""]
    host = meta.get("host_s") or {}
    if host:
        L += ["## Timing", "", (f"Host time per run: {sum(host.values()):.1f} s in total, longest {max(host.values()):.2f} s; "
              f"wall {meta.get('wall_s', 0):.1f} s on {meta.get('jobs', 1)} process(es) (the report's figures not included)."), ""]
    list(mapper(common.call, plots))
    (out / "report.md").write_text("\n".join(L) + "\n", encoding="utf-8")
    files.append(out / "report.md")
    return files
