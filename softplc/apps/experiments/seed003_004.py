"""The seed 003 and seed 004 experiments (`softplc experiment seed003|seed004`): the papers' PD
and PD + Stribeck friction feedforward on the finger and rotary rigs, positioning and sine
tracking (and seed 004's 2 kg load), beside the papers' reported errors.

    softplc experiment seed003 --out DIR [--cases positioning,sine] [--controllers pd,pd_ff] [--gain-sets FILE.yaml]
        [--tuned FILE.yaml] [--spread N] [--jobs N] [--executor local|dask://HOST:PORT]
    softplc experiment seed004 --out DIR [--cases sine,positioning,sine_2kg,positioning_2kg] [...]

The controller is the protocol's example project (ladder/seed003_pd_ff.yaml in a 2 ms periodic
task); one run per case x controller x gain set (`seed003_004_protocol`), and one per tuned set
of the protocol's `tuned` file (the DE-PD / GA-PD rows: its case, `pd_ff`). A run writes the
controller's and gain set's tag values and the case's RefMode/RefAmp/RefFreq, runs the case's
duration and records Ref, Err (= Ref - position) and U after every PD scan.

Results (DIR/results.json, one row per run in protocol order; the same bytes for any --jobs):
`tracking_metrics` says how each number is measured. Traces: DIR/traces/<case>_<controller>_<gain
set>.csv (t, Ref, position, Err, U at the PD period). Report: DIR/report.md (`seed003_004_report`).

--spread N: the positioning errors are stick-slip cycles, and one run's figure moves with any small
change (another amplitude, another instruction's cost). Each row is then also run at N amplitudes
evenly over +-SPREAD_FRACTION of its case's (no traces), and gets a `spread` entry: the amplitudes
and, for max_error and objective_paper, the values in that order with their median, min and max.
The report says how often each claim and trend holds over them.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import IO

import numpy as np

from softplc.apps.experiments import common
from softplc.apps.experiments.seed003_004_protocol import (
    FINAL_WINDOW_S,
    INTERFACE_TAGS,
    KG_PER_LB_S2_IN,
    PROGRAM,
    PROTOCOLS,
    TASK,
    TUNED_CONTROLLER,
    TUNED_METHODS,
    W1,
    W2,
    CaseSpec,
    Protocol,
)
from softplc.core.errors import SoftPLCError, SourceError, SourceErrors
from softplc.core.resources import shipped
from softplc.core.yaml_source import YMap, load_yaml
from softplc.motion.addon import setup_of
from softplc.motion.axis_config import build_module
from softplc.plant.params import PlantParams, load_plant_params
from softplc.project.controller import build
from softplc.project.spec import load_project

TRACE_HEAD = "t_s,ref,position,err,u_v"
SPREAD_FRACTION = 0.05     # --spread: amplitudes over +-5 % of the case's
SPREAD_METRICS = ("max_error", "objective_paper")


# ---- arguments ----------------------------------------------------------------------------------
def load_gain_sets(path: str | Path, project: str) -> dict[str, dict[str, float]]:
    """--gain-sets FILE.yaml: `NAME: {TAG: NUMBER, ...}` for controller-scope REAL/DINT tags of the
    project; SourceErrors (FILE:LINE:COL) for anything else."""
    doc = load_yaml(path)
    ctl = _controller(project, None)
    errors: list[SourceError] = []
    out: dict[str, dict[str, float]] = {}
    if not isinstance(doc, YMap) or not doc:
        raise SourceErrors([SourceError("a gain-set file maps set names to {TAG: value} mappings", getattr(doc, "loc", None))])
    for name, body in doc.items():
        if not isinstance(body, YMap):
            errors.append(SourceError(f"gain set '{name}' must map tag names to numbers", doc.value_loc(name)))
            continue
        values = {}
        for tag, value in body.items():
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                errors.append(SourceError(f"gain set '{name}': {tag} = {value!r} is not a finite number", body.value_loc(tag)))
                continue
            try:
                kind = type(ctl.read(str(tag))).__name__
            except (KeyError, SoftPLCError):
                errors.append(SourceError(f"gain set '{name}': no controller-scope tag '{tag}' in {project}", body.key_loc(tag)))
                continue
            if kind not in ("int", "float"):
                errors.append(SourceError(f"gain set '{name}': tag '{tag}' is not REAL or DINT", body.key_loc(tag)))
                continue
            values[str(tag)] = float(value)
        out[str(name)] = values
    if errors:
        raise SourceErrors(errors)
    return out


# ---- building -------------------------------------------------------------------------------------
def _controller(project: str, params: PlantParams | None):
    """The project's controller, on `params` (None: the project's plant file) from its x0."""
    spec = load_project(project)
    axes = setup_of(spec).axes
    if len(axes) != 1:
        raise SoftPLCError(f"softplc: {project}: a seed 003/004 project has exactly one axis (it has {len(axes)})")
    if params is None:
        return build(spec)
    return build(spec, modules=[build_module(axes, params)])


def plant_variant(project: str, case: CaseSpec, plant: str | None = None) -> PlantParams:
    """The project's plant file (or `plant`), with the case's equivalent moving mass if it has one."""
    params = load_plant_params(plant if plant is not None else setup_of(load_project(project)).plant_path)
    if case.mass_kg is None:
        return params
    return dataclasses.replace(params, mass_lb_s2_in=case.mass_kg / KG_PER_LB_S2_IN)


def check_inputs(protocol: Protocol, project: str, plant: str | None = None) -> None:
    """Build the controller once before any run: its plant, its tasks and the convention's tags."""
    ctl = _controller(project, None if plant is None else load_plant_params(plant))
    missing = []
    for tag in INTERFACE_TAGS:
        try:
            ctl.read(tag)
        except KeyError:
            missing.append(tag)
    if missing:
        raise SoftPLCError(f"softplc: {project}: no controller-scope tag(s) {', '.join(missing)} (the tuning convention)")
    if not any(t.name == TASK for t in ctl.tasks):
        raise SoftPLCError(f"softplc: {project}: no task '{TASK}' (the controller's periodic task)")


# ---- metrics --------------------------------------------------------------------------------------
def tracking_metrics(rec: np.ndarray, case: CaseSpec, dt_s: float) -> dict:
    """Figures of one run's record (columns t, ref, position, err, u; the rig's unit):

    - the evaluation window: a sine's last full period; a positioning run's last FINAL_WINDOW_S;
    - max_error, rms_error: max and RMS of |err| over that window (for positioning max_error is
      the papers' "maximum steady-state error", also given as max_steady_error);
    - final_error: mean err over the run's last 0.2 s (signed; > 0 short of the reference);
    - objective_paper: Sum (W1*|e| + W2*u^2)*T over the whole run (the papers' eq 40 / 25 with u^2
      for their y_in^2), iae: Sum |e|*T;
    - positioning only: overshoot (beyond the reference, >= 0), rise_time_s (10-90 % of the step)."""
    t, _ref, pos, err, u = rec.T
    window = 1.0 / case.freq_hz if case.ref_mode == 2 else FINAL_WINDOW_S
    last = t > t[-1] - window + 1e-9
    final = t > t[-1] - 0.2 + 1e-9
    out = {
        "max_error": round(float(np.max(np.abs(err[last]))), 6),
        "max_steady_error": round(float(np.max(np.abs(err[last]))), 6) if case.ref_mode == 1 else None,
        "rms_error": round(float(np.sqrt(np.mean(err[last] ** 2))), 6),
        "final_error": round(float(np.mean(err[final])), 6),
        "objective_paper": round(float(np.sum(W1 * np.abs(err) + W2 * u * u) * dt_s), 6),
        "iae": round(float(np.sum(np.abs(err)) * dt_s), 6),
        "u_rms_v": round(float(np.sqrt(np.mean(u * u))), 6),
        "u_max_abs_v": round(float(np.max(np.abs(u))), 6),
        "overshoot": None,
        "rise_time_s": None,
    }
    if case.ref_mode == 1:
        start, step = pos[0], case.amplitude
        progress = (pos - start) / step
        out["overshoot"] = round(max(0.0, float(np.max((pos - (start + step)) * math.copysign(1.0, step)))), 6)
        t10, t90 = np.flatnonzero(progress >= 0.1), np.flatnonzero(progress >= 0.9)
        if len(t10) and len(t90):
            out["rise_time_s"] = round(float(t[t90[0]] - t[t10[0]]), 6)
    return out


# ---- one run --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Job:
    seed: str
    case: str
    controller: str
    gain_set: str
    tags: tuple[tuple[str, float], ...]
    project: str
    traces_dir: str
    plant: str | None = None  # --plant (None: the project's)
    amplitude: float | None = None  # a --spread run's amplitude (None: the case's; a run with one writes no trace)


def run_name(job: Job) -> str:
    return f"{job.case}_{job.controller}_{job.gain_set}"


def spread_amplitudes(amplitude: float, n: int) -> list[float]:
    """n amplitudes evenly over amplitude * (1 +- SPREAD_FRACTION)."""
    return [amplitude * (1 - SPREAD_FRACTION + 2 * SPREAD_FRACTION * k / (n - 1)) for k in range(n)]


def spread_summary(amplitudes: list[float], rows: list[dict]) -> dict:
    """A row's `spread` entry from its spread runs' rows (in amplitude order)."""
    out: dict = {"amplitudes": [round(a, 9) for a in amplitudes]}
    for metric in SPREAD_METRICS:
        values = [r[metric] for r in rows]
        out[metric] = {"values": values, "median": float(np.median(values)), "min": min(values), "max": max(values)}
    return out


def run_one(job: Job) -> tuple[dict, np.ndarray, float]:
    """One closed-loop run: (result row, its record, host seconds)."""
    wall0 = time.perf_counter()
    protocol = PROTOCOLS[job.seed]
    case = next(c for c in protocol.cases if c.name == job.case)
    amplitude = case.amplitude if job.amplitude is None else job.amplitude
    ctl = _controller(job.project, plant_variant(job.project, case, job.plant))
    for tag, value in (*job.tags, ("RefMode", case.ref_mode), ("RefAmp", amplitude), ("RefFreq", case.freq_hz)):
        ctl.write(tag, value)
    task = ctl.task(TASK)
    rows: list[tuple[float, ...]] = []

    def sample(ran, t_ns: int) -> None:
        if ran is task:
            rows.append((t_ns / 1e9, ctl.read("Ref"), ctl.read("Pos", PROGRAM), ctl.read("Err"), ctl.read("U")))

    ctl.engine.scan_observers.append(sample)
    ctl.run_for(case.duration_s)
    rec = np.array(rows, dtype=float)
    name = f"{run_name(job)}.csv"
    if job.amplitude is None:
        np.savetxt(Path(job.traces_dir) / name, rec, delimiter=",", header=TRACE_HEAD, comments="", fmt="%.9g")
    dt_s = float(ctl.read("DtS"))
    row = {
        "case": case.name,
        "controller": job.controller,
        "gain_set": job.gain_set,
        "tags": dict(job.tags),
        "ref_mode": case.ref_mode,
        "amplitude": case.amplitude,
        "freq_hz": case.freq_hz,
        "mass_kg": case.mass_kg,
        "unit": protocol.unit,
        "duration_s": case.duration_s,
        **tracking_metrics(rec, case, dt_s),
        "scan_us": common.stats(task.log_elapsed_us),
        "overlaps": int(task.overlaps),
        "controller_mode": ctl.mode,
        "faults": len(ctl.faults.records),
        "trace": f"traces/{name}" if job.amplitude is None else None,
    }
    if job.amplitude is not None:
        row["amplitude"] = amplitude
        row["spread_run"] = True  # (collect files it under its row; it is not a row of results.json)
    return row, rec, time.perf_counter() - wall0


# ---- the suite ------------------------------------------------------------------------------------
def check_tuned(protocol: Protocol, tuned: dict[str, dict[str, float]], path: str | Path) -> None:
    """Every tuned set is named METHOD_CASE for a method of TUNED_METHODS and a case of the protocol."""
    names = {f"{m}_{c.name}" for m in TUNED_METHODS for c in protocol.cases}
    bad = sorted(set(tuned) - names)
    if bad:
        raise SoftPLCError(f"softplc: {path}: tuned set(s) {', '.join(bad)} are not METHOD_CASE "
                           f"(METHOD {'/'.join(TUNED_METHODS)}, CASE a {protocol.seed} case)")


def jobs_for(protocol: Protocol, case_names: list[str], ctrl_names: list[str], gain_sets: dict[str, dict[str, float]],
             project: str, traces_dir: str, tuned: dict[str, dict[str, float]] | None = None,
             plant: str | None = None) -> list[Job]:
    """Case x controller x gain set, then the case's tuned sets (on TUNED_CONTROLLER, over the `hand`
    set), in protocol order; a gain set's values override the controller's."""
    work = []
    tuned = tuned or {}
    for case in (c for c in protocol.cases if c.name in case_names):
        runs = [(ctrl, gname, gvalues) for ctrl in case.controllers if ctrl in ctrl_names for gname, gvalues in gain_sets.items()]
        if TUNED_CONTROLLER in ctrl_names:
            runs += [(TUNED_CONTROLLER, f"{m}_{case.name}", {**protocol.gain_sets["hand"], **tuned[f"{m}_{case.name}"]})
                     for m in TUNED_METHODS if f"{m}_{case.name}" in tuned]
        for ctrl, gname, gvalues in runs:
            tags = {**protocol.controllers[ctrl], **gvalues}
            work.append(Job(protocol.seed, case.name, ctrl, gname, tuple(sorted(tags.items())), project, traces_dir, plant))
    return work


def run_suite(seed: str, out_dir: str | Path, cases: str | None = None, controllers: str | None = None,
              gain_sets: str | Path | None = None,
              project: str | Path | None = None, jobs: int | None = None, progress: IO[str] | str | None = "stderr",
              report: bool = True, command: str = "", executor: str | None = None,
              tuned: str | Path | None = None, plant: str | Path | None = None, spread: int | None = None) -> list[dict]:
    """Run the protocol's cases; write results.json, traces/ and (report=True) report.md in out_dir.
    `tuned`: the DE-PD / GA-PD sets (None: the protocol's shipped file; a path that is not a file: none); `plant`:
    the rig's plant file (None: the project's); `spread`: also run each row at that many amplitudes.
    Raises SoftPLCError (SourceErrors for a bad --gain-sets file) before anything is written."""
    protocol = PROTOCOLS[seed]
    case_names = common.choices(cases, [c.name for c in protocol.cases], "--cases", "case")
    ctrl_names = common.choices(controllers, protocol.controllers, "--controllers", "controller")
    project = str(project) if project is not None else str(shipped(protocol.project))
    jobs = common.worker_count(jobs)
    if plant is not None and not Path(plant).is_file():
        raise SoftPLCError(f"softplc: --plant: file '{plant}' not found")
    plant = None if plant is None else str(Path(plant).resolve())
    check_inputs(protocol, project, plant)
    sets = dict(protocol.gain_sets)
    if gain_sets is not None:
        if not Path(gain_sets).is_file():
            raise SoftPLCError(f"softplc: --gain-sets: file '{gain_sets}' not found")
        sets.update(load_gain_sets(gain_sets, project))
    if spread is not None and not 2 <= spread <= 101:
        raise SoftPLCError(f"softplc: --spread: {spread} is not from 2 to 101 (amplitudes a row is run at)")
    tuned_path = Path(tuned) if tuned is not None else shipped(protocol.tuned)
    tuned_sets = load_gain_sets(tuned_path, project) if tuned_path.is_file() else {}
    check_tuned(protocol, tuned_sets, tuned_path)
    if set(sets) & set(tuned_sets):
        raise SoftPLCError(f"softplc: --gain-sets: set name(s) {', '.join(sorted(set(sets) & set(tuned_sets)))} "
                           f"are the tuned sets' ({tuned_path.name}): rename them")
    out = Path(out_dir)
    common.make_out_dir(out, "traces")
    work = jobs_for(protocol, case_names, ctrl_names, sets, project, str(out / "traces"), tuned_sets, plant)
    if not work:
        raise SoftPLCError(f"softplc: --cases/--controllers: no case runs controller(s) {', '.join(ctrl_names)}")
    order = {run_name(j): i for i, j in enumerate(work)}
    amplitudes = {c.name: spread_amplitudes(c.amplitude, spread) for c in protocol.cases} if spread else {}
    work += [dataclasses.replace(j, amplitude=a) for j in work for a in amplitudes.get(j.case, ())]
    bar = common.Progress(len(work), common.progress_stream(progress), name=seed)
    results, records, host_s = [], {}, {}
    spread_rows: dict[str, list[dict]] = {}
    wall0 = time.perf_counter()

    def collect(item: tuple[dict, np.ndarray, float]) -> None:
        row, rec, seconds = item
        key = f"{row['case']}_{row['controller']}_{row['gain_set']}"
        if row.pop("spread_run", False):
            spread_rows.setdefault(key, []).append(row)
            bar.step(f"{key} at {row['amplitude']:g} ({seconds:.2f} s)")
            return
        results.append(row)
        records[key], host_s[key] = rec, seconds
        bar.step(f"{key} ({seconds:.2f} s)")

    meta = {"command": command, "jobs": min(jobs, len(work)), "project": project, "plant": plant, "host_s": host_s, "spread": spread,
            "gain_sets": sets, "tuned": tuned_sets, "tuned_file": tuned_path.name if tuned_sets else None}

    def finish(mapper) -> None:
        meta["wall_s"] = time.perf_counter() - wall0
        results.sort(key=lambda r: order[f"{r['case']}_{r['controller']}_{r['gain_set']}"])
        for r in results if spread else ():
            runs = sorted(spread_rows[f"{r['case']}_{r['controller']}_{r['gain_set']}"], key=lambda s: s["amplitude"])
            r["spread"] = spread_summary(amplitudes[r["case"]], runs)
        common.write_results(out / "results.json", results)
        if report:
            from softplc.apps.experiments.seed003_004_report import write_report

            write_report(protocol, results, records, out, meta, mapper)

    common.run_jobs(work, run_one, jobs, collect, finish, plant=plant or setup_of(load_project(project)).plant_path,
                    executor=executor)
    return results
