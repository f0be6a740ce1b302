"""`softplc tune` and `softplc identify friction`: set up the problem, run the search on the
executor, write the outputs (docs/tuning.md)."""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO

import numpy as np

from softplc.apps.executor import dask_address, open_map
from softplc.apps.experiments.common import (
    Progress,
    make_out_dir,
    progress_stream,
    worker_count,
)
from softplc.apps.tuning import friction
from softplc.apps.tuning.cosim import (
    PENALTY,
    CoSim,
    Problem,
    adopt,
    build,
    control_period_ns,
    evaluate,
    mean_objective,
    objective_value,
    scenario_runs,
)
from softplc.apps.tuning.objectives import (
    OBJECTIVES,
    parse_bounds,
    parse_fixed,
    parse_vary,
    read_columns,
    trajectory,
)
from softplc.apps.tuning.report import write_outputs
from softplc.apps.tuning.search import History, check_settings, search
from softplc.core.errors import SoftPLCError


def _run_search(method: str, fun, names, bounds, popsize: int, generations: int, seed: int, executor: str | None,
                jobs: int | None, progress: IO[str] | str | None) -> History:
    n_jobs = worker_count(jobs)
    dask_address(executor)  # a malformed --executor before anything runs
    bar = Progress(generations + 1, progress_stream(progress), name=method)
    with open_map(executor, min(n_jobs, popsize)) as mapper:
        return search(method, fun, names, bounds, popsize, generations, seed, mapper, bar)


def _check_common(method: str, objective: str, seconds: float, popsize: int, generations: int) -> None:
    check_settings(method, popsize, generations)
    if objective not in OBJECTIVES:
        raise SoftPLCError(f"softplc: --objective: unknown objective '{objective}' (known: {', '.join(OBJECTIVES)})")
    if not (seconds > 0 and math.isfinite(seconds)):
        raise SoftPLCError("softplc: --for must be > 0")


def tune_problem(project: str, params: str, trajectory_spec: str, objective: str = "paper", *, seconds: float = 2.0,
                 reference: str = "Ref", error: str = "Err", control: str = "U", fixed: str | None = None,
                 plant: str | None = None, vary: list[str] | None = None) -> CoSim:
    """The problem of a `softplc tune` command line, checked, on a built controller (this process's)."""
    bounds = parse_bounds(params)
    given, scenarios = parse_fixed(fixed), parse_vary(vary)
    for name in scenarios[0]:
        other = "--params" if name.casefold() in {n.casefold() for n, _, _ in bounds} else \
            "--set" if name.casefold() in {n.casefold() for n in given} else None
        if other:
            raise SoftPLCError(f"softplc: --vary: '{name}' is also in {other}: a tag is searched, fixed or varied, one of them")
    ctl = build(project, plant)
    period_ns = control_period_ns(ctl)
    samples = round(seconds * 1e9 / period_ns)
    if samples < 1:
        raise SoftPLCError(f"softplc: --for {seconds:g} is shorter than the control period {period_ns / 1e6:g} ms")
    problem = Problem(str(Path(project).resolve()), bounds, given, reference, error, control, period_ns, samples,
                      trajectory(trajectory_spec, period_ns / 1e9, samples), objective, None if plant is None else str(Path(plant).resolve()),
                      scenarios)
    return CoSim(problem, ctl)


def run_tune(project: str, params: str, trajectory_spec: str, out: str | Path, *, objective: str = "paper", method: str = "de",
             seed: int = 0, executor: str | None = None, jobs: int | None = None, seconds: float = 2.0, reference: str = "Ref",
             error: str = "Err", control: str = "U", popsize: int = 30, generations: int = 50, fixed: str | None = None,
             plant: str | None = None, vary: list[str] | None = None, progress: IO[str] | str | None = "stderr",
             command: str = "", report: bool = True) -> History:
    """`softplc tune`: the search, then DIR/best.yaml, DIR/history.json and (`report`) DIR/report.md and its plots.
    `vary`: --vary items; the objective is then the mean over their scenarios."""
    _check_common(method, objective, seconds, popsize, generations)
    cosim = tune_problem(project, params, trajectory_spec, objective, seconds=seconds, reference=reference, error=error,
                         control=control, fixed=fixed, plant=plant, vary=vary)
    out = Path(out)
    make_out_dir(out)
    adopt(cosim)  # evaluations in this process, and in forked workers, start from this controller
    p = cosim.problem
    cosim.run([(lo + hi) / 2 for _, lo, hi in p.params])  # loads the numeric kernel once, before the workers fork
    names = [n for n, _, _ in p.params]
    history = _run_search(method, functools.partial(evaluate, p), names, [(lo, hi) for _, lo, hi in p.params], popsize,
                          generations, seed, executor, jobs, progress)
    best = history.best
    x = [best["params"][n] for n in names]
    runs = scenario_runs(cosim, x)
    response = runs[0]  # the first scenario's run: the report's plot
    period_s = p.period_ns / 1e9
    per_scenario = [objective_value(objective, r, period_s) for r in runs]
    again = mean_objective(per_scenario)
    if again != best["best"]:  # the simulations are deterministic: a difference is a bug, not noise
        raise SoftPLCError(f"softplc: tune: the best run gave {again!r} when run again, not {best['best']!r}")
    values = {n: (round(v) if s.type == "DINT" else v) for n, v, s in zip(names, x, cosim.params)}

    def draw(ax) -> None:
        ax.plot(response.t, response.ref, label=f"{reference} (reference)")
        ax.plot(response.t, response.ref - response.e, label=f"{reference} - {error} (output)")
        ax.plot(response.t, response.e, label=error)
        ax.set_xlabel("t (s)")
        twin = ax.twinx()
        twin.plot(response.t, response.u, color="0.6", lw=0.8, label=control)
        twin.set_ylabel(control)
        ax.legend(loc="upper right", fontsize=8)

    e = response.e
    notes = [(f"Trajectory `{trajectory_spec}` for {seconds:g} s, sampled every T = {period_s * 1e3:g} ms (the fastest periodic task's period). "
              f"Best run: max |{error}| {np.max(np.abs(e)):.6g}, max |{error}| over the last quarter {np.max(np.abs(e[3 * len(e) // 4:])):.6g}, "
              f"IAE {objective_value('iae', response, period_s):.6g}.")]
    if len(p.scenarios) > 1:
        notes.append(f"The objective is the mean over {len(p.scenarios)} scenarios (--vary); the best's in each: "
                     + "; ".join(", ".join(f"{n} = {v:g}" for n, v in sc.items()) + f": {j:.6g}"
                                 for sc, j in zip(p.scenarios, per_scenario))
                     + ". The plot and the figures above are the first scenario's.")
    if best["best"] >= PENALTY:
        notes.append(f"Every run faulted or blew up (objective {PENALTY:g}, the penalty): {'; '.join(response.faults) or 'non-finite samples'}.")
    meta = {"title": f"softplc tune: {Path(project).name}", "command": command, "method": method, "objective": objective,
            "popsize": popsize, "generations": generations, "seed": seed, "project": Path(project).name,
            "trajectory": trajectory_spec, "seconds": seconds, "period_s": period_s,
            "bounds": {n: [lo, hi] for n, lo, hi in p.params}, "fixed": p.fixed,
            **({"scenarios": p.scenarios} if len(p.scenarios) > 1 else {})}
    write_outputs(out, history, [f"softplc tune {Path(project).name}: apply with softplc run PROJECT.yaml --overlay best.yaml"],
                  meta, values, draw, "The best run's response", notes, report)
    return history


def run_identify_friction(out: str | Path, *, data: str | None = None, plant: str | None = None, trace: str | None = None,
                          params: str | None = None, names: str = "Fs,Fc,Vs,Sigma", method: str = "de", seed: int = 0,
                          executor: str | None = None, jobs: int | None = None, popsize: int = 30, generations: int = 50,
                          progress: IO[str] | str | None = "stderr", command: str = "", report: bool = True) -> History:
    """Fit the Stribeck parameters (`softplc identify friction`) to `data` (CSV v, F), to the curve
    of `plant`'s friction section, or (`trace` with `plant`) to a recorded open-loop run (CSV t, u, x)
    of the plant file's model; writes as `run_tune`."""
    _check_common(method, "paper", 1.0, popsize, generations)
    if trace is not None and (plant is None or data is not None):
        raise SoftPLCError("softplc: identify friction: --trace needs --plant FILE.yaml (the model whose friction is fitted), "
                           "and no --data")
    if (data is None) == (plant is None):
        raise SoftPLCError("softplc: identify friction: give --data FILE.csv or --plant FILE.yaml (one of them)")
    tags = [t.strip() for t in names.split(",")]
    if len(tags) != 4 or not all(tags):
        raise SoftPLCError(f"softplc: --names: '{names}' is not four tag names (for Fs, Fc, vs, sigma)")
    fit = _trace_fit(plant, trace) if trace is not None else _curve_fit(data, plant)
    bounds = fit.bounds
    if params:
        given = {n.casefold(): (lo, hi) for n, lo, hi in parse_bounds(params)}
        unknown = [n for n in given if n not in {m.casefold() for m in friction.NAMES}]
        if unknown:
            raise SoftPLCError(f"softplc: --params: '{unknown[0]}' is not one of {', '.join(friction.NAMES)}")
        bounds = [given.get(m.casefold(), b) for m, b in zip(friction.NAMES, bounds)]
    out = Path(out)
    make_out_dir(out)
    history = _run_search(method, fit.cost, list(friction.NAMES), bounds, popsize, generations, seed, executor, jobs, progress)
    best = history.best["params"]
    x = [best[n] for n in friction.NAMES]
    notes = list(fit.notes)
    if fit.true is not None:
        notes.append("The plant's own values: " + ", ".join(f"{n} = {fit.true[n]:.6g}" for n in friction.NAMES) + ".")
    meta = {"title": "softplc identify friction", "command": command, "method": method, "objective": fit.objective,
            "popsize": popsize, "generations": generations, "seed": seed, "data": Path(data).name if data else None,
            "plant": Path(plant).name if plant else None, "trace": Path(trace).name if trace else None,
            "bounds": dict(zip(friction.NAMES, bounds)), "tags": dict(zip(friction.NAMES, tags))}
    write_outputs(out, history, ["softplc identify friction: the Stribeck parameters as the friction feedforward's tags"],
                  meta, dict(zip(tags, x)), functools.partial(fit.draw, x), fit.title, notes, report)
    return history


@dataclass(frozen=True)
class _FrictionFit:
    """What `identify friction` minimises, over which default bounds, and how its report shows the best."""

    cost: Callable[[Sequence[float]], float]
    bounds: list[tuple[float, float]]
    objective: str
    draw: Callable[..., None]  # draw(x, ax)
    title: str
    notes: list[str]
    true: dict[str, float] | None


def _curve_fit(data: str | None, plant: str | None) -> _FrictionFit:
    true = None
    if data is not None:
        v, f = read_columns(data, "--data", ("v", "F"))
    else:
        v, f, true = friction.curve_from_plant(plant)

    def draw(x, ax) -> None:
        ax.plot(v, f, ".", ms=3, label="data")
        vv = np.linspace(float(v.min()), float(v.max()), 801)
        ax.plot(vv, friction.stribeck(vv, *x), label="fit")
        ax.set_xlabel("v")
        ax.set_ylabel("F")
        ax.legend()

    source = "`" + Path(data).name + "`" if data else "simulated from `" + Path(plant).name + "` (lb, in/s)"
    notes = [(f"Curve: {source}, {len(v)} points; model F(v) = (Fc + (Fs - Fc) exp(-(v/vs)^2)) sgn(v) + sigma v; "
              "objective: mean squared residual.")]
    return _FrictionFit(functools.partial(friction.friction_cost, v, f), friction.default_bounds(v, f), "mse", draw,
                        "The fitted curve", notes, true)


def _trace_fit(plant: str, trace_path: str) -> _FrictionFit:
    params = friction.stribeck_plant(plant)
    trace = friction.read_trace(trace_path, params)

    def draw(x, ax) -> None:
        ax.plot(trace.t, trace.x, ".", ms=2, label="recorded")
        ax.plot(trace.t, friction.simulate_trace(friction.with_friction(params, x), trace), label="model, fitted friction")
        ax.set_xlabel("t (s)")
        ax.set_ylabel("x (in)")
        ax.legend()

    values = ", ".join(f"{n} = {v:.6g}" for n, v in friction.plant_values(params).items())
    notes = [(f"Trace: `{Path(trace_path).name}`, {len(trace.t)} rows over {trace.t[-1] - trace.t[0]:g} s, driving "
              f"`{Path(plant).name}` open loop from rest at x = {trace.x[0]:g} in (its other parameters as the file "
              "gives them); objective: mean squared position residual (in^2); Fs, Fc in lb, vs in in/s, sigma in lb*s/in."),
             f"The plant file's values (the default bounds are 0.25-4x them): {values}."]
    return _FrictionFit(functools.partial(friction.trace_cost, params, trace), friction.trace_bounds(params, plant),
                        "mse_position", draw, "The recorded run and the fitted model", notes, None)
