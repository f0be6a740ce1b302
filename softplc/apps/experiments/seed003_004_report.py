"""The seed 003 / seed 004 experiments' report: DIR/report.md with one figure per case (reference
and position, tracking error with the papers' reported maxima marked, valve command) and the
papers' claims side by side with softplc's numbers, each with holds / does not hold and why.

`write_report(protocol, results, records, out_dir, meta, mapper)` is called by
`seed003_004.run_suite`; `records` are the runs' arrays (t, ref, position, err, u) keyed
"<case>_<controller>_<gain set>".
"""

from __future__ import annotations

import math
from pathlib import Path

from softplc.apps.experiments import common
from softplc.apps.experiments.seed003_004_protocol import (
    FINAL_WINDOW_S,
    PAPER_STRATEGIES,
    TUNED_CONTROLLER,
    TUNED_METHODS,
    Protocol,
    tuned_set_name,
)

SEE = "docs/validation.md \"Seeds 003/004\" says why"


def _f(x, digits: int = 3) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "–"
    return f"{x:.{digits}f}"


def _key(r: dict) -> str:
    return f"{r['case']}_{r['controller']}_{r['gain_set']}"


# ---- figures ----------------------------------------------------------------------------------
def plot_case(records: dict, rows: list[dict], claims: dict, unit: str, window_s: float, title: str, path: Path) -> None:
    """Reference and position and U against time; the error over the evaluation window (the
    run's last `window_s`), with the papers' maxima dotted."""
    plt = common.plt()
    fig, (a, b, c) = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for i, r in enumerate(rows):
        rec = records[_key(r)]
        label = f"{r['controller']} ({r['gain_set']})"
        if i == 0:
            a.plot(rec[:, 0], rec[:, 1], "k--", lw=0.8, label="reference")
        a.plot(rec[:, 0], rec[:, 2], lw=0.9, label=label)
        last = rec[:, 0] > rec[-1, 0] - window_s
        b.plot(rec[last, 0], rec[last, 3], lw=0.9, label=label)
        c.plot(rec[:, 0], rec[:, 4], lw=0.7, label=label)
    for strategy, value in claims.items():
        line = b.axhline(value, ls=":", lw=0.9, label=f"paper {strategy} ±{value:g}", color=f"C{4 + len(b.lines) % 5}")
        b.axhline(-value, ls=":", lw=0.9, color=line.get_color())
    a.set_ylabel(f"position, {unit}")
    b.set_ylabel(f"error, {unit} (evaluation window)")
    c.set_ylabel("U, V")
    c.set_xlabel("time, s")
    a.set_title(title)
    a.legend(fontsize=7)
    b.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# ---- tables -------------------------------------------------------------------------------------
def run_table(results: list[dict], unit: str) -> list[str]:
    head = ["case", "controller", "gain set", f"max error {unit}", f"RMS {unit}", f"final {unit}",
            f"overshoot {unit}", "rise s", "objective", "U max V", "scan max µs", "faults"]
    return common.table(head, ([r["case"], r["controller"], r["gain_set"], _f(r["max_error"], 4), _f(r["rms_error"], 4),
                                _f(r["final_error"], 4), _f(r["overshoot"], 4), _f(r["rise_time_s"]),
                                _f(r["objective_paper"], 4), _f(r["u_max_abs_v"], 2), _f(r["scan_us"]["max"], 0),
                                r["faults"]] for r in results))


def _spread_cell(r: dict) -> str:
    """A row's --spread max error: median [min, max] over its amplitudes."""
    sp = r["spread"]["max_error"]
    return f"{_f(sp['median'], 4)} [{_f(sp['min'], 4)}, {_f(sp['max'], 4)}]"


def claims_table(protocol: Protocol, results: list[dict]) -> list[str]:
    """Each paper claim beside softplc's number (PD, PD+FF: gain set `hand`; DE-PD, GA-PD: the
    case's tuned set on TUNED_CONTROLLER), the ratio and the verdict; with --spread, the max error's
    median [min, max] over the amplitudes and at how many of them the claim holds."""
    by = {(r["case"], r["controller"], r["gain_set"]): r for r in results}
    spread = any("spread" in r for r in results)
    ctrl_of = {s: c for c, s in protocol.strategy_of.items()}
    rows = []
    for (case, strategy), value in protocol.claims.items():
        tuned = strategy in TUNED_METHODS.values()
        r = by.get((case, TUNED_CONTROLLER, tuned_set_name(strategy, case)) if tuned else (case, ctrl_of[strategy], "hand"))
        if r is None:
            why = (f"no tuned set {tuned_set_name(strategy, case)} (docs/make_seed003_004_tuning.py)"
                   if tuned and any(row["case"] == case for row in results) else "case not run")
            rows.append([case, strategy, _f(value, 3), "not run", "–", why] + ["–", "–"] * spread)
            continue
        ratio = r["max_error"] / value
        verdict = "holds (within 2x)" if 0.5 <= ratio <= 2.0 else f"does not hold ({SEE})"
        extra = []
        if spread:
            values = r["spread"]["max_error"]["values"]
            extra = [_spread_cell(r), f"{sum(0.5 <= v / value <= 2.0 for v in values)}/{len(values)}"]
        rows.append([case, strategy, _f(value, 3), _f(r["max_error"], 4), f"{ratio:.2f}", verdict, *extra])
    head = ["case", "paper strategy", f"paper max error {protocol.unit}", f"softplc {protocol.unit}", "softplc / paper", "verdict"]
    if spread:
        head += [f"softplc {protocol.unit} over the --spread amplitudes: median [min, max]", "within 2x at"]
    return common.table(head, rows)


#: the papers' trends: (better, baseline, what): friction compensation against PD (both papers),
#: seed 003 §5.1's flow-gain compensation against the PD without it
TRENDS = (("pd_ff", "pd", "PD+FF < PD"), ("pd_ffref", "pd", "PD+FF (reference velocity) < PD"),
          ("pd", "pd_noflow", "flow-gain compensation < none (§5.1)"))


def trend_table(protocol: Protocol, results: list[dict]) -> list[str]:
    """The papers' trends per case and gain set, where both runs exist; with --spread, at how many
    of the amplitudes the trend holds (the two rows compared at the same amplitude)."""
    by = {(r["case"], r["controller"], r["gain_set"]): r for r in results}
    spread = any("spread" in r for r in results)
    rows = []
    for better, base, what in TRENDS:
        for (case, ctrl, gset), r in by.items():
            if ctrl != better or (case, base, gset) not in by:
                continue
            ref = by[(case, base, gset)]["max_error"]
            change = 100.0 * (r["max_error"] - ref) / ref
            verdict = "holds" if r["max_error"] < ref else f"does not hold ({SEE})"
            extra = []
            if spread:
                base_row = by[(case, base, gset)]
                pairs = list(zip(r["spread"]["max_error"]["values"], base_row["spread"]["max_error"]["values"]))
                extra = [_spread_cell(base_row), _spread_cell(r), f"{sum(a < b for a, b in pairs)}/{len(pairs)}"]
            rows.append([what, case, gset, _f(ref, 4), _f(r["max_error"], 4), f"{change:+.0f} %", verdict, *extra])
    head = ["trend", "case", "gain set", f"baseline max error {protocol.unit}", f"max error {protocol.unit}", "change", "verdict"]
    if spread:
        head += ["baseline over the --spread amplitudes", "over the --spread amplitudes", "holds at"]
    return common.table(head, rows)


def write_report(protocol: Protocol, results: list[dict], records: dict, out_dir: Path, meta: dict, mapper=map) -> list[Path]:
    """report.md and its figures in out_dir; returns the figure paths."""
    out = Path(out_dir)
    plots, paths = [], []
    for case in protocol.cases:
        rows = [r for r in results if r["case"] == case.name]
        if not rows:
            continue
        claims = {s: protocol.claims[(case.name, s)] for s in PAPER_STRATEGIES if (case.name, s) in protocol.claims}
        path = out / f"{case.name}.png"
        title = f"{protocol.seed} {case.name} (paper: {case.figure})"
        window = 1.0 / case.freq_hz if case.ref_mode == 2 else FINAL_WINDOW_S
        plots.append((plot_case, ({_key(r): records[_key(r)] for r in rows}, rows, claims, protocol.unit, window, title, path)))
        paths.append(path)
    lines = [
        f"# {protocol.seed}: PD and PD + friction compensation beside the paper",
        "",
        f"Command: `{meta['command'] or 'run_suite(...)'}`; {len(results)} runs, {meta['jobs']} worker(s), "
        f"{meta['wall_s']:.1f} s wall. Project: `{Path(meta['project']).name}`; gain sets: "
        + "; ".join(f"`{n}` {v}" for n, v in meta["gain_sets"].items()) + ".",
        "",
        ("The `hand` gains were chosen by hand on this model (the papers print no PD gains); the DE-PD / "
        f"GA-PD rows run `pd_ff` with `softplc tune`'s gains and friction for their case (two searches: Kp, Kd, "
        f"then Fs, Fc, Vs, Sigma in closed loop; {meta['tuned_file'] or 'no tuned file'}: " + ("; ".join(f"`{n}` {v}" for n, v in meta["tuned"].items()) or "none")
        + "; regenerated by docs/make_seed003_004_tuning.py). Max error: over a sine's last period, or a positioning "
        "run's last second (the papers' maximum steady-state error). How each number is measured: "
        "`seed003_004.tracking_metrics`; the models and their derived parameters: docs/plant.md "
        "\"Seeds 003/004\"; the discussion: docs/validation.md \"Seeds 003/004\"."),
        "",
        *([(f"--spread {meta['spread']}: every row also ran at {meta['spread']} amplitudes over ±5 % of its case's "
            "(results.json `spread`); the stick-slip positioning errors move with such small changes, so a claim or trend "
            "that holds at only some of them is not the controller's doing."), ""] if meta.get("spread") else []),
        "## The papers' claims beside softplc's numbers",
        "",
        *claims_table(protocol, results),
        "",
        "## The trends: friction compensation against PD, flow-gain compensation against none",
        "",
        *trend_table(protocol, results),
        "",
        "## Runs",
        "",
        *run_table(results, protocol.unit),
        "",
        "## Figures",
        "",
        *(f"![{p.stem}]({p.name})" for p in paths),
        "",
    ]
    (out / "report.md").write_text("\n".join(lines), encoding="utf-8")
    list(mapper(common.call, plots))
    return paths
