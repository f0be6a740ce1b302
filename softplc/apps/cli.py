"""The `softplc` command: check, run and profile projects.

    softplc check PROJECT.yaml|FILE.L5X [--plant FILE.yaml] [--io io/FILE.yaml] [--allow-unsupported]
    softplc import FILE.L5X --out PROJECT.yaml [--allow-unsupported]
    softplc export PROJECT.yaml --out FILE.L5X [--allow-unsupported]
    softplc run PROJECT.yaml --for SECONDS [--trace FILE.csv --tags A,B.DN,...] [--sample-ms MS] [--realtime [--rt-priority N]] [--plant FILE.yaml] [--io io/FILE.yaml] [--http HOST:PORT]
    softplc serve PROJECT.yaml [--http 127.0.0.1:8000] [--realtime] [--io io/FILE.yaml] [--read-only-view] [--allow-remote] [--for S]
    softplc profile PROJECT.yaml --for SECONDS --out DIR [--plant FILE.yaml] [--io io/FILE.yaml] [--realtime [--rt-priority N]]
    softplc plant-server [PLANT.yaml] [--modbus HOST:PORT] [--can socketcand:HOST:PORT[:CH] | --can-hub HOST:PORT] [--allow-remote] [--axis-config PROJECT.yaml] [--axis NAME] [--watchdog-ms MS] [--for S]
    softplc tune PROJECT.yaml --params TAG=LO:HI,... --trajectory step:A|sine:A:F|csv:FILE|project --out DIR [--objective paper|iae|ise|itae] [--method de|ga] [--seed N] [--executor local|dask://HOST:PORT] [--jobs N]
    softplc identify friction (--data FILE.csv | --plant FILE.yaml [--trace RUN.csv]) --out DIR [--method de|ga] [--seed N] [--executor ...] [--jobs N]
    softplc experiment open-loop --volts V1,V2,... --out DIR [--plant FILE.yaml]
    softplc experiment seed001 --out DIR [--groups no_load,load,vertical,sweep] [--jobs N]
    softplc experiment chapter7 --out DIR [--controllers pi,vsc,fuzzy] [--trajectories ramp,cam,quadsine] [--params 'ramp=1,10;cam=0.5'] [--plant FILE.yaml] [--jobs N]
    softplc experiment seed002 --out DIR [--gains simulation,experimental] [--loads 0.5,2.5,5] [--supplies 3,4,6] [--duration S] [--plant FILE.yaml] [--jobs N]
    softplc experiment seed003|seed004 --out DIR [--cases A,B] [--controllers A,B] [--gain-sets FILE.yaml] [--tuned FILE.yaml] [--spread N] [--plant FILE.yaml] [--jobs N] [--executor local|dask://HOST:PORT]

A project with `axes:` runs closed loop on the simulated plant; its `--trace` is the 1 ms motion
trace (softplc.motion.trace), with any `--tags` sampled at the same instants.

Exit status: 0 success; 2 a mistake in the input (each reported as FILE:LINE:COL: message);
1 the run ended with the controller in a major fault (faults are printed); 3 a required link (a
networked drive) never came up within --link-timeout, or was lost during the run (one line per
link saying why; docs/hil.md "Exit status"); 130 / 143 run, profile
or plant-server stopped by SIGINT / SIGTERM (softplc.apps.signals: the scan stops at its next
boundary, the drives and the bus close as at the normal end, the trace and report are written).
"""

from __future__ import annotations

import argparse
import csv
import math
import re
import shlex
import signal
import sys
import time
from contextlib import nullcontext
from pathlib import Path

import softplc
from softplc.apps.console import Console, link_failures, live_mask, say, wait_for_links
from softplc.apps.signals import stop_on_signals
from softplc.apps.tagrefs import resolve_ref
from softplc.compile.compiler import CompileOptions
from softplc.core.errors import SoftPLCError
from softplc.core.links import EXIT_LINK, LinkError
from softplc.core.resources import is_file, shipped
from softplc.project.controller import Controller, load
from softplc.scan.realtime import check_priority, realtime_thread

# Plots, the fieldbus, the motion trace and the numeric kernel load when a command needs them:
# `softplc check` of any project stays well under a second.


def split_tags(text: str) -> list[str]:
    """Split a comma-separated tag list; a comma inside brackets belongs to the tag (Arr[1,2])."""
    out, depth, cur = [], 0, []
    for ch in text:
        if ch == "[":
            depth += 1
        elif ch == "]":
            depth -= 1
        if ch == "," and depth == 0:
            out.append("".join(cur).strip())
            cur = []
        else:
            cur.append(ch)
    out.append("".join(cur).strip())
    return [t for t in out if t]


def _readers(ctl: Controller, refs: list[str]) -> list:
    """One zero-argument reader per tag reference (scalar places only); `Program:Name.Tag`
    names a program-scope tag, as in Logix."""
    readers = []
    for ref in refs:
        place = resolve_ref(ctl, ref, "--tags")
        if place.atomic is None or place.dyn:
            raise SoftPLCError(f"--tags: '{ref}' is not a scalar with constant subscripts")
        seg = ctl.db.memory.segments[place.type.name]
        off = place.const[place.type.name]
        if place.bit is not None:
            readers.append(lambda seg=seg, off=off, b=place.bit: (seg[off] >> b) & 1)
        else:
            readers.append(lambda seg=seg, off=off: seg[off])
    return readers


def _default_trace_tags(ctl: Controller) -> list[str]:
    return [t.name for t in ctl.db.scopes[None].values() if not t.dims and hasattr(t.type, "bits") and not (":" in t.name or t.name.startswith("$"))]


def _options(args) -> CompileOptions:
    """--allow-unsupported: run a project (an L5X import) without what softplc cannot run."""
    return CompileOptions(unsupported_faults=args.allow_unsupported)


def cmd_check(args) -> int:
    if args.io:
        from softplc import fieldbus

        ctl, _bus = fieldbus.open_project(args.project, args.io, start=False, options=_options(args), plant=args.plant)  # opens no socket
    else:
        ctl = load(args.project, options=_options(args), plant=args.plant)
    _apply_overlay(ctl, args.overlay)
    for item in ctl.unsupported + ctl.notes:  # --allow-unsupported: still listed
        print(item, file=sys.stderr)
    n_rungs = sum(len(r.rungs) for p in ctl.spec.programs.values() for r in p.routines)
    n_routines = sum(len(p.routines) for p in ctl.spec.programs.values())
    print(f"{args.project}: OK — {len(ctl.spec.programs)} program(s), {n_routines} routine(s), {n_rungs} rung(s), {len(ctl.sites)} instruction(s), {len(ctl.tasks)} task(s)")
    return 0


def _apply_overlay(ctl: Controller, path: str | None) -> None:
    """--overlay FILE.yaml: its tag values over the project's initial values, before the prescan."""
    if path is not None:
        from softplc.apps.tuning.cosim import Pristine, restart
        from softplc.apps.tuning.overlay import load_overlay

        restart(ctl, Pristine(ctl), load_overlay(ctl, path))


def _build(args) -> tuple[Controller, object]:
    """The controller of `run` / `serve` (with --overlay applied) and its fieldbus (None without --io)."""
    if not args.io:
        ctl, bus = load(args.project, options=_options(args), plant=args.plant), None
    else:
        from softplc import fieldbus

        ctl, bus = fieldbus.open_project(args.project, args.io, options=_options(args), plant=args.plant)
        if not args.realtime:
            print(NO_REALTIME_NOTE, file=sys.stderr)
    _apply_overlay(ctl, args.overlay)
    return ctl, bus


def cmd_serve(args) -> int:
    from softplc.apps.web.command import listen, serve

    sock = listen(args)  # a port in use: one line, before the project loads
    try:
        ctl, bus = _build(args)
    except BaseException:
        sock.close()
        raise
    return serve(ctl, bus, args, sock)


def cmd_run(args) -> int:
    ctl, bus = _build(args)
    ctl.engine.record_scans = False
    if args.seed is not None:
        ctl.engine.rng.seed(args.seed)
    motion = ctl.module("M02AE")
    for axis in motion.axes if motion else ():
        axis.recording = bool(args.trace)
    writer = None
    tag_rows: list[list] = []
    if args.trace:
        refs = split_tags(args.tags) if args.tags else ([] if motion else _default_trace_tags(ctl))
        readers = _readers(ctl, refs)
        if motion is None:
            trace_file = open(args.trace, "w", newline="", encoding="utf-8")
            writer = csv.writer(trace_file)
            writer.writerow(["t", *refs])

        def row(t_ns: int) -> None:
            if writer is None:
                tag_rows.append([r() for r in readers])
            else:
                writer.writerow([repr(t_ns / 1e9), *(r() for r in readers)])

        if motion is not None and refs:  # tags sampled at the axis trace's instants
            period = motion.axes[0].sample_steps * motion.axes[0].dt_ns
            ctl.engine.sample_period_ns = period
            ctl.engine.next_sample_ns = ctl.engine.now_ns + period
            ctl.engine.sample_observers.append(row)
        elif args.sample_ms:
            ctl.engine.sample_period_ns = round(args.sample_ms * 1e6)
            ctl.engine.next_sample_ns = ctl.engine.now_ns
            ctl.engine.sample_observers.append(row)
        elif motion is None:
            trace_task = ctl.task(args.trace_task)
            ctl.engine.scan_observers.append(lambda task, t_ns: row(t_ns) if task is trace_task else None)
    ctl.engine.realtime = args.realtime
    stop = getattr(args, "stop", None)  # main's stop_on_signals: SIGINT / SIGTERM end the run at a scan boundary
    if stop is not None:
        stop.attach(ctl.engine.request_stop, in_handler=True)
    _say_serving(bus)
    try:
        with Console(ctl, args.seconds, args.realtime), _http_view(ctl, bus, args) as run_for:
            wait_for_links(ctl, args.link_timeout, stop)  # networked drives: live before the first scan
            wall0 = time.perf_counter()
            with realtime_thread(args.rt_priority) if args.realtime else nullcontext():
                run_for(args.seconds)
            wall = time.perf_counter() - wall0
    finally:
        ctl.engine.stop()
        for axis in motion.axes if motion else ():
            if hasattr(axis, "close"):
                axis.close()  # a networked drive: servo off / 0 V first
        if bus is not None:
            bus.close()  # safe outputs to every device first
        if writer is not None:
            trace_file.close()
    if motion is not None:
        from softplc.motion.axis_vectors import STOP_HITS
        from softplc.motion.trace import summary, write_trace_csv
    if args.trace and motion is not None:
        n = write_trace_csv(motion.axes, Path(args.trace), refs, tag_rows)
        print(f"wrote {n} rows (1 ms samples) to {args.trace}")
    scans = ", ".join(f"{t.name} {t.scans} scans (max {t.max_scan_us:.0f} µs)" for t in ctl.tasks)
    ran, stopped = args.seconds, ""
    if stop is not None and stop.requested:
        ran, stopped = ctl.time_s, f" ({stop.note(ctl.time_s)} of {args.seconds:g} s)"
    print(f"ran {ran:g} s simulated{stopped} in {wall:.2f} s wall ({ran / wall if wall else float('inf'):.0f}x): {scans}")
    for axis in motion.axes if motion else ():
        if axis.recording:
            trace, links = axis.trace(), axis.links()
            live = trace[live_mask(trace[:, 0], links)] if links else trace  # a networked drive: its live spans only
            s = summary(live)
            where = f" over {len(live) / 1000:.3f} s with the drive link up (of {len(trace) / 1000:.3f} s)" if links else ""
            if s["samples"]:
                print(f"{axis.name}: RMS position error {s['rms_position_in']:.4f} in{where}, RMS velocity error {s['rms_velocity_in_s']:.3f} in/s, "
                      f"hard-stop hits {int(axis.S[STOP_HITS])}")
            elif links:
                print(f"{axis.name}: no RMS figures: the drive link was never up during the run")
    for module in ctl.modules:
        if (line := module.summary()) is not None:
            print(line)
    for rec in ctl.faults.records[:20]:
        print(rec)
    extra = sum(ctl.faults.counts.values()) - min(20, len(ctl.faults.records))
    if extra > 0:
        print(f"... and {extra} more fault(s)")
    failures = link_failures(ctl)
    for line in failures:
        print(line, file=sys.stderr)
    return EXIT_LINK if failures else 1 if ctl.mode == "faulted" else 0


def _http_view(ctl: Controller, bus, args):
    """`run --http`: the browser view served during the run (its session's run_for); else ctl.run_for."""
    if args.http is None:
        return nullcontext(ctl.run_for)
    from softplc.apps.web.command import http_run, listen

    return http_run(ctl, bus, args, listen(args))


def _say_serving(bus) -> None:
    """The console's first lines with an I/O map: what the controller serves, and where."""
    for name, srv in (bus.servers.items() if bus is not None else ()):
        say(f"{name}: serving Modbus on {srv.device.host}:{srv.port}")


def cmd_profile(args) -> int:
    from softplc.apps.profile_report import write_report
    from softplc.apps.profiling import build_report, profile

    out = Path(args.out)
    if args.io and not args.realtime:
        print(NO_REALTIME_NOTE, file=sys.stderr)
    run = profile(args.project, args.seconds, instrument=not args.no_instrument, plant=args.plant, realtime=args.realtime,
                  rt_priority=args.rt_priority, io=args.io, stop=getattr(args, "stop", None), link_timeout_s=args.link_timeout, console=True,
                  allow_unsupported=args.allow_unsupported)
    if run.stopped:
        print(f"softplc: profile {run.stopped}", file=sys.stderr)
        if not any(t.scans for t in run.counted.tasks):
            print("softplc: profile: no scan completed before the stop: nothing to report", file=sys.stderr)
            return 1
    report = build_report(run, args.project)
    files = write_report(run, report, out)
    for name, t in report["tasks"].items():
        e, h = t["emulated_us"], t["host_us"]
        if e["count"]:
            print(f"{name}: {e['count']} scans, emulated {e['mean']:.1f} ± {e['std']:.1f} µs (p99 {e['p99']:.1f}), host {h['mean']:.2f} µs per scan")
        for line in t["top_costs"][:3]:
            print(f"  {line.strip()}")
    print(f"wrote {len(files)} files to {out}/ (report.md, report.json, PNG plots)")
    failures = link_failures(run.counted)
    for line in failures:
        print(line, file=sys.stderr)
    return EXIT_LINK if failures else 1 if run.counted.mode == "faulted" else 0


def _say_experiment(rows: list, out: str, wall0: float) -> int:
    """An experiment's last line: its runs, wall time and files; exit status 0."""
    out = Path(out)
    spread = sum(len(r["spread"]["amplitudes"]) for r in rows if "spread" in r)
    runs = f"{len(rows)} runs" + (f" (and {spread} --spread runs)" if spread else "")
    print(f"{runs} in {time.perf_counter() - wall0:.1f} s wall: wrote {out / 'results.json'}, {out / 'traces'}/ and {out / 'report.md'}")
    return 0


def _command(name: str, args, keys: tuple[str, ...]) -> str:
    """The command line that reproduces a run: `name` and the options in `keys` the user gave."""
    given = [(f"--{k.replace('_', '-')}", v) for k in keys
             for v in (getattr(args, k) if isinstance(getattr(args, k), list) else [getattr(args, k)])]  # (a repeated option: once each)
    return " ".join([name] + [f"{k} {shlex.quote(f'{v:g}' if isinstance(v, float) else str(v))}" for k, v in given if v is not None])


def cmd_tune(args) -> int:
    from softplc.apps.tuning.tune import run_tune

    keys = ("params", "trajectory", "objective", "method", "seed", "out", "executor", "jobs", "seconds", "reference", "error",
            "control", "popsize", "generations", "set", "vary", "plant")
    h = run_tune(args.project, args.params, args.trajectory, args.out, objective=args.objective, method=args.method, seed=args.seed,
                 executor=args.executor, jobs=args.jobs, seconds=args.seconds, reference=args.reference, error=args.error,
                 control=args.control, popsize=args.popsize, generations=args.generations, fixed=args.set, plant=args.plant,
                 vary=args.vary,
                 command=_command(f"softplc tune {shlex.quote(args.project)}", args, keys).replace("--seconds", "--for"))
    best = h.best
    print(f"{h.evaluations} runs in {h.wall_s:.1f} s wall ({h.evaluations / max(h.wall_s, 1e-9):.1f} per s): best {args.objective} "
          f"{best['best']:.6g} with " + ", ".join(f"{n}={v:.6g}" for n, v in best["params"].items()) + f"; wrote {Path(args.out)}/best.yaml, history.json, report.md")
    return 0


def cmd_identify_friction(args) -> int:
    from softplc.apps.tuning.tune import run_identify_friction

    keys = ("data", "plant", "trace", "params", "names", "method", "seed", "out", "executor", "jobs", "popsize", "generations")
    h = run_identify_friction(args.out, data=args.data, plant=args.plant, trace=args.trace, params=args.params, names=args.names,
                              method=args.method,
                              seed=args.seed, executor=args.executor, jobs=args.jobs, popsize=args.popsize, generations=args.generations,
                              command=_command("softplc identify friction", args, keys))
    best = h.best
    print(f"{h.evaluations} fits in {h.wall_s:.1f} s wall: mean squared {'position ' if args.trace else ''}residual "
          f"{best['best']:.6g} with "
          + ", ".join(f"{n}={v:.6g}" for n, v in best["params"].items()) + f"; wrote {Path(args.out)}/best.yaml, history.json, report.md")
    return 0


def cmd_import(args) -> int:
    from softplc.project.l5x_convert import import_l5x

    out = import_l5x(args.l5x, args.out, allow_unsupported=args.allow_unsupported)
    print(f"wrote {out} (from {args.l5x})")
    return 0


def cmd_export(args) -> int:
    from softplc.project.l5x_convert import export_project

    out = export_project(args.project, args.out, allow_unsupported=args.allow_unsupported)
    print(f"wrote {out} (from {args.project})")
    return 0


def cmd_plant_server(args) -> int:
    from softplc.apps.plant_server_cli import main as plant_server_main

    return plant_server_main(args)


def _parse_volts(text: str) -> list[float]:
    """Parse --volts V1,V2,... (valve command in V, each finite and within ±10 V)."""
    if not text.strip():
        raise SoftPLCError("softplc: --volts: give at least one voltage, e.g. --volts -5,1.61,3")
    volts = []
    for item in (t.strip() for t in text.split(",")):
        try:
            v = float(item)
        except ValueError:
            raise SoftPLCError(f"softplc: --volts: '{item}' is not a number") from None
        if not -10.0 <= v <= 10.0:  # also rejects nan
            raise SoftPLCError(f"softplc: --volts: {item} V is outside -10..10 V")
        volts.append(v)
    return volts


def cmd_experiment_open_loop(args) -> int:
    from softplc.apps.experiments.open_loop import run_open_loop

    volts = _parse_volts(args.volts)
    if not args.t_max_s > 0:
        raise SoftPLCError("softplc: --t-max must be > 0")
    rows = run_open_loop(volts, args.out, plant_path=args.plant, t_max_s=args.t_max_s)
    for row in rows:
        v = row["velocity_in_s"]
        print(f"{row['volts']:+g} V: " + ("did not reach both marks" if v is None else f"{v:+.3f} in/s"))
    print(f"wrote {Path(args.out) / 'open_loop.json'} and {Path(args.out) / 'open_loop.png'}")
    return 0


def cmd_experiment_seed001(args) -> int:
    from softplc.apps.experiments.seed001 import run_seed001

    wall0 = time.perf_counter()
    command = _command("softplc experiment seed001", args, ("out", "groups", "jobs", "executor"))
    rows = run_seed001(args.out, groups=args.groups, jobs=args.jobs, command=command, executor=args.executor)
    return _say_experiment(rows, args.out, wall0)


def cmd_experiment_chapter7(args) -> int:
    from softplc.apps.experiments.chapter7 import run_chapter7

    wall0 = time.perf_counter()
    command = _command("softplc experiment chapter7", args, ("out", "controllers", "trajectories", "params", "plant", "jobs", "executor"))
    rows = run_chapter7(args.out, controllers=args.controllers, trajectories=args.trajectories, plant=args.plant,
                        jobs=args.jobs, params=args.params, command=command, executor=args.executor)
    return _say_experiment(rows, args.out, wall0)


def cmd_experiment_seed002(args) -> int:
    from softplc.apps.experiments.seed002 import run_seed002

    wall0 = time.perf_counter()
    command = _command("softplc experiment seed002", args, ("out", "gains", "loads", "supplies", "duration", "plant", "jobs", "executor"))
    rows = run_seed002(args.out, gains=args.gains, loads=args.loads, supplies=args.supplies, plant=args.plant, jobs=args.jobs,
                       command=command, executor=args.executor, **({} if args.duration is None else {"duration_s": args.duration}))
    return _say_experiment(rows, args.out, wall0)


def _one_line_error(parser, name: str):
    """A parser's usage error as one line naming the command, exit 2 (no usage block)."""
    return lambda message: parser.exit(2, f"{name}: {message} ({name} --help lists the options)\n")


def _given_or_shipped(path: str | None, option: str) -> str | None:
    """An option's file: the path as given, else the shipped file of that name (`examples/...`,
    `plant/...`: found from any folder, from a wheel too); a one-line error if neither is a file."""
    if path is None or is_file(Path(path)):
        return path
    if not Path(path).is_absolute() and is_file(shipped(path)):
        return str(shipped(path))
    raise SoftPLCError(f"softplc: {option}: file '{path}' not found")


def cmd_experiment_seed003_004(args) -> int:
    from softplc.apps.experiments.seed003_004 import run_suite

    wall0 = time.perf_counter()
    command = _command(f"softplc experiment {args.seed}", args,
                       ("out", "cases", "controllers", "gain_sets", "tuned", "spread", "plant", "jobs", "executor"))
    args.tuned, args.plant = _given_or_shipped(args.tuned, "--tuned"), _given_or_shipped(args.plant, "--plant")
    rows = run_suite(args.seed, args.out, cases=args.cases, controllers=args.controllers, gain_sets=args.gain_sets,
                     plant=args.plant, jobs=args.jobs, command=command, executor=args.executor, tuned=args.tuned,
                     spread=args.spread)
    return _say_experiment(rows, args.out, wall0)


DEFAULT_LINK_TIMEOUT_S = 10.0
LINK_TIMEOUT_HELP = ("with networked drives: wait up to SECONDS (default 10) for every drive link before the first scan; "
                     "a drive still down then ends the run with exit status 3")
NO_REALTIME_NOTE = "softplc: note: without --realtime simulated time outruns the wall clock the fieldbus runs on"
PLANT_HELP = "plant parameter file for the project's axes (overrides its 'plant:' key)"
RT_PRIORITY_HELP = "with --realtime: run the scan thread under SCHED_FIFO at priority N (1..99; root or CAP_SYS_NICE)"
UNSUPPORTED_HELP = ("an L5X project with what softplc cannot run (ST/FBD/SFC routines, instructions it does not implement, modules): "
                    "run the rest, an unsupported instruction a major fault when it executes (default: refuse, exit 2)")
EXECUTOR_HELP = "where the runs go: local processes (default, --jobs) or an existing Dask scheduler (docs/tuning.md)"
OVERLAY_HELP = "tag values (a YAML 'tags:' map, e.g. softplc tune's best.yaml) over the project's initial values"
IO_HELP = "I/O map binding tags and points to Modbus / CAN devices and axes to networked drives (docs/fieldbus.md, docs/hil.md)"


MAX_NUMBER = 1e12  # any time option, in its unit: far beyond a run, and times 1e9 still an exact count of ns


def finite_float(text: str) -> float:
    """argparse type of every number option: finite and at most MAX_NUMBER in size (`--for nan`
    or `--for 1e300` would end in a traceback when converted to a count of nanoseconds)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid number: '{text}'") from None
    if not math.isfinite(value) or abs(value) > MAX_NUMBER:
        raise argparse.ArgumentTypeError(f"'{text}' is not a finite number of at most {MAX_NUMBER:g}")
    return value


STOPPABLE = (cmd_run, cmd_profile, cmd_plant_server, cmd_serve)  # the commands `main` runs under signals.stop_on_signals


def positive_float(text: str) -> float:
    value = finite_float(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"'{text}' is not a number > 0")
    return value


def _web_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--allow-remote", action="store_true", help="allow --http on an address other machines reach (not 127.0.0.0/8, ::1, localhost)")
    p.add_argument("--read-only-view", action="store_true", help="let anyone reaching --http watch without the token (changes still need it)")


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="softplc", description="Soft PLC: deterministic scan engine for Logix-style ladder")
    p.add_argument("--version", action="version", version=f"softplc {softplc.__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    c = sub.add_parser("check", help="validate a project file (YAML, or a Studio 5000 export FILE.L5X)")
    c.add_argument("project")
    c.add_argument("--allow-unsupported", action="store_true", help=UNSUPPORTED_HELP)
    c.add_argument("--plant", metavar="FILE.yaml", help=PLANT_HELP)
    c.add_argument("--io", metavar="io/FILE.yaml", help=IO_HELP)
    c.add_argument("--overlay", metavar="FILE.yaml", help=OVERLAY_HELP)
    c.set_defaults(func=cmd_check)
    r = sub.add_parser("run", help="run a project in simulated time")
    r.add_argument("project")
    r.add_argument("--for", dest="seconds", type=finite_float, required=True, metavar="SECONDS", help="simulated seconds to run")
    r.add_argument("--allow-unsupported", action="store_true", help=UNSUPPORTED_HELP)
    r.add_argument("--trace", metavar="FILE.csv", help="write a CSV trace (t in s, one row per scan; with axes: the 1 ms motion trace t,x,dx,x_com,dx_com,P1,P2,Q1,Q2,V_com,x_plc)")
    r.add_argument("--tags", metavar="A,B.DN,...", help="tags to trace (default: all scalar controller tags)")
    r.add_argument("--sample-ms", type=finite_float, metavar="MS", help="one trace row per MS of simulated time instead of per scan")
    r.add_argument("--trace-task", metavar="TASK", help="task whose scans make the rows (default: the continuous task)")
    r.add_argument("--realtime", action="store_true", help="pace scans by the wall clock and record lateness")
    r.add_argument("--rt-priority", type=int, metavar="N", help=RT_PRIORITY_HELP)
    r.add_argument("--seed", type=int, help="seed of the scan-time jitter (overrides the cost model's)")
    r.add_argument("--plant", metavar="FILE.yaml", help=PLANT_HELP)
    r.add_argument("--io", metavar="io/FILE.yaml", help=IO_HELP)
    r.add_argument("--link-timeout", type=positive_float, default=DEFAULT_LINK_TIMEOUT_S, metavar="SECONDS", help=LINK_TIMEOUT_HELP)
    r.add_argument("--http", metavar="HOST:PORT", help="serve the browser view during the run (softplc serve; port 0 = a free one)")
    _web_options(r)
    r.add_argument("--overlay", metavar="FILE.yaml", help=OVERLAY_HELP)
    r.set_defaults(func=cmd_run)
    sv = sub.add_parser("serve", help="run a project online with the browser view: ladder, tags, trends, forces, step (docs/online.md)")
    sv.add_argument("project")
    sv.add_argument("--http", default="127.0.0.1:8000", metavar="HOST:PORT", help="where to serve the page (default 127.0.0.1:8000; port 0 = a free one, printed)")
    sv.add_argument("--realtime", action="store_true", help="pace scans by the wall clock (default: as fast as the host runs)")
    sv.add_argument("--for", dest="seconds", type=positive_float, metavar="SECONDS", help="stop after SECONDS of wall-clock time (default: until SIGINT/SIGTERM)")
    sv.add_argument("--allow-unsupported", action="store_true", help=UNSUPPORTED_HELP)
    sv.add_argument("--plant", metavar="FILE.yaml", help=PLANT_HELP)
    sv.add_argument("--io", metavar="io/FILE.yaml", help=IO_HELP)
    sv.add_argument("--overlay", metavar="FILE.yaml", help=OVERLAY_HELP)
    _web_options(sv)
    sv.set_defaults(func=cmd_serve)
    f = sub.add_parser("profile", help="profile scan times and write a report")
    f.add_argument("project")
    f.add_argument("--for", dest="seconds", type=finite_float, required=True, metavar="SECONDS")
    f.add_argument("--out", required=True, metavar="DIR")
    f.add_argument("--allow-unsupported", action="store_true", help=UNSUPPORTED_HELP)
    f.add_argument("--no-instrument", action="store_true", help="skip the instrumented run (no per-instruction host times)")
    f.add_argument("--plant", metavar="FILE.yaml", help=PLANT_HELP)
    f.add_argument("--realtime", action="store_true", help="pace the counted run by the wall clock; the report adds lateness, overruns and I/O latency")
    f.add_argument("--io", metavar="io/FILE.yaml", help=IO_HELP)
    f.add_argument("--link-timeout", type=positive_float, default=DEFAULT_LINK_TIMEOUT_S, metavar="SECONDS", help=LINK_TIMEOUT_HELP)
    f.add_argument("--rt-priority", type=int, metavar="N", help=RT_PRIORITY_HELP)
    f.set_defaults(func=cmd_profile)
    im = sub.add_parser("import", help="write a Studio 5000 export (FILE.L5X) as a YAML project (docs/l5x.md)")
    im.add_argument("l5x", metavar="FILE.L5X")
    im.add_argument("--out", required=True, metavar="PROJECT.yaml")
    im.add_argument("--allow-unsupported", action="store_true", help="leave out what softplc cannot run instead of refusing")
    im.set_defaults(func=cmd_import)
    ex = sub.add_parser("export", help="write a project as a Studio 5000 export FILE.L5X (docs/l5x.md)")
    ex.add_argument("project")
    ex.add_argument("--out", required=True, metavar="FILE.L5X")
    ex.add_argument("--allow-unsupported", action="store_true", help="export a project that holds instructions softplc does not implement")
    ex.set_defaults(func=cmd_export)
    ps = sub.add_parser("plant-server", help="serve the simulated plant and M02AE servo loop as a Modbus TCP or CAN networked drive (docs/hil.md)")
    ps.add_argument("plant", nargs="?", help="plant parameter file (default plant/festo_dng50_mpye5.yaml)")
    ps.add_argument("--modbus", default=None, metavar="HOST:PORT", help="Modbus TCP address to listen on (default 127.0.0.1:5021 unless --can/--can-hub is given; port 0 = any free one, printed; [IPv6]:PORT)")
    ps.add_argument("--can", metavar="socketcand:HOST:PORT[:CHANNEL]", help="serve the drive on CAN through a socketcand(-protocol) hub at HOST:PORT (channel default can0)")
    ps.add_argument("--can-hub", metavar="HOST:PORT", help="start a socketcand-protocol hub (softplc.fieldbus.can_hub) in this process and serve the drive on it (port 0 = free, printed)")
    ps.add_argument("--allow-remote", action="store_true", help="allow --modbus / --can-hub on an address other machines reach (not 127.0.0.0/8, ::1, localhost): the drive has no authentication")
    ps.add_argument("--can-channel", default="can0", metavar="NAME", help="CAN channel (bus) name on the hub (default can0)")
    ps.add_argument("--node-id", type=int, default=1, metavar="N", help="CAN node id 1..127: frame ids are base + N (default 1)")
    ps.add_argument("--can-period-ms", type=finite_float, default=2.0, metavar="MS", help="cyclic status frame period, > 0 (default 2)")
    ps.add_argument("--axis-config", metavar="PROJECT.yaml", help="take the drive's axis settings (servo period, gains, x0_in, stop_in, report delay ...) from this project's axes:")
    ps.add_argument("--axis", metavar="NAME", help="which axis of --axis-config (default the first)")
    ps.add_argument("--watchdog-ms", type=finite_float, default=100.0, metavar="MS", help="no write for MS: servo off, 0 V (default 100; 0 = off)")
    ps.add_argument("--chunk-us", type=int, default=1000, metavar="US", help="the simulation advances to the wall clock every US, 1..1000000 (default 1000)")
    ps.add_argument("--free-run", action="store_true", help="start the plant's clock at once (default: at rest until the first write arrives)")
    ps.add_argument("--for", dest="seconds", type=finite_float, metavar="SECONDS", help="stop SECONDS after the server starts, a controller or not (default: until SIGINT/SIGTERM)")
    ps.add_argument("--rt-priority", type=int, metavar="N", help="run the simulation thread under SCHED_FIFO at priority N (1..99; root or CAP_SYS_NICE)")
    ps.set_defaults(func=cmd_plant_server)
    ps.error = lambda message: ps.exit(2, f"softplc plant-server: {message} (softplc plant-server --help lists the options)\n")  # one line, no usage block
    _tune_parsers(sub)
    e = sub.add_parser("experiment", help="run plant experiments")
    esub = e.add_subparsers(dest="experiment", required=True)
    ol = esub.add_parser("open-loop", help="open-loop velocity vs valve command (SIM8 Volt mode)")
    ol.add_argument("--volts", required=True, metavar="V1,V2,...", help="valve commands in V (-10..10)")
    ol.add_argument("--out", required=True, metavar="DIR", help="writes DIR/open_loop.json and DIR/open_loop.png")
    ol.add_argument("--plant", metavar="FILE.yaml", help="plant parameters (default: plant/festo_dng50_mpye5.yaml)")
    ol.add_argument("--t-max", dest="t_max_s", type=finite_float, default=10.0, metavar="S", help="simulated seconds per run (default 10)")
    ol._negative_number_matcher = re.compile(r"^-\.?\d")  # "--volts -5,-2" is a value (as in Python 3.13)
    ol.set_defaults(func=cmd_experiment_open_loop)
    c7 = esub.add_parser("chapter7", help="PI, VSC and fuzzy control on the ramp, cam and quadratic-sine trajectories (ch. 7)")
    c7.add_argument("--out", required=True, metavar="DIR", help="writes DIR/results.json, DIR/traces/*.csv, DIR/report.md and its PNGs")
    c7.add_argument("--controllers", metavar="A,B,...", help="pi, vsc, fuzzy (examples/<name>.yaml) or project files FILE.yaml, named by their stem (default pi,vsc,fuzzy)")
    c7.add_argument("--trajectories", metavar="A,B,...", help="ramp, cam, quadsine (default all three)")
    c7.add_argument("--params", metavar="TRAJ=V1,V2;...", help="replace a trajectory's parameters (ramp speeds in/s, cam/quadsine periods s), e.g. 'ramp=1,10;cam=0.5'")
    c7.add_argument("--plant", metavar="FILE.yaml", help="plant parameters for every controller (overrides the projects' 'plant:')")
    c7.add_argument("--jobs", type=int, metavar="N", help="worker processes (default: the number of CPUs)")
    c7.add_argument("--executor", metavar="local|dask://HOST:PORT", help=EXECUTOR_HELP)
    c7.set_defaults(func=cmd_experiment_chapter7)
    s1 = esub.add_parser("seed001", help="PD positioning with PWM solenoid valves: Tables 4-8, eq 10 of seed 001")
    s1.add_argument("--out", required=True, metavar="DIR", help="writes DIR/results.json, DIR/traces/*.csv, DIR/report.md and its PNGs")
    s1.add_argument("--groups", metavar="A,B,...", help="no_load, load, vertical, sweep (default all four)")
    s1.add_argument("--jobs", type=int, metavar="N", help="worker processes (default: the number of CPUs)")
    s1.add_argument("--executor", metavar="local|dask://HOST:PORT", help=EXECUTOR_HELP)
    s1.set_defaults(func=cmd_experiment_seed001)
    s1.error = lambda message: s1.exit(2, f"softplc experiment seed001: {message} (softplc experiment seed001 --help lists the options)\n")  # one line, no usage block
    s2 = esub.add_parser("seed002", help="seed 002: the paper's PID stepping the 3/2-valve rig to 0.2 m, two gain sets, loads and supply pressures")
    s2.add_argument("--out", required=True, metavar="DIR", help="writes DIR/results.json, DIR/traces/*.csv, DIR/report.md and its PNGs")
    s2.add_argument("--gains", metavar="A,B", help="gain sets: simulation, experimental (default both)")
    s2.add_argument("--loads", metavar="KG,...", help="loads at 5 bar besides the base 0.5 kg (default 0.5,2.5,5)")
    s2.add_argument("--supplies", metavar="BAR,...", help="supply pressures (gauge) at 0.5 kg besides the base 5 bar (default 3,4,6)")
    s2.add_argument("--duration", type=finite_float, metavar="S", help="simulated seconds per run, 0.5..60 (default 3)")
    s2.add_argument("--plant", metavar="FILE.yaml", help="the rig file the variants start from (default: examples/seed002_pid.yaml's plant:)")
    s2.add_argument("--jobs", type=int, metavar="N", help="worker processes (default: the number of CPUs)")
    s2.add_argument("--executor", metavar="local|dask://HOST:PORT", help=EXECUTOR_HELP)
    s2.set_defaults(func=cmd_experiment_seed002)
    s2.error = lambda message: s2.exit(2, f"softplc experiment seed002: {message} (softplc experiment seed002 --help lists the options)\n")  # one line, no usage block
    for seed, what in (("seed003", "seed 003: PD and PD + friction compensation on the MHS3-50D finger, positioning and sine"),
                       ("seed004", "seed 004: PD and PD + friction feedforward on the MSQA30A rotary table, sine, positioning, 2 kg")):
        sp = esub.add_parser(seed, help=what)
        sp.add_argument("--out", required=True, metavar="DIR", help="writes DIR/results.json, DIR/traces/*.csv, DIR/report.md and its PNGs")
        sp.add_argument("--cases", metavar="A,B", help="cases to run (default all; the protocol: softplc/apps/experiments/seed003_004_protocol.py)")
        sp.add_argument("--controllers", metavar="A,B", help="controllers to run (default all: pd, pd_ff, pd_ffref; seed003 also pd_noflow)")
        sp.add_argument("--gain-sets", dest="gain_sets", metavar="FILE.yaml", help="more gain sets: NAME: {TAG: value, ...} (e.g. a tuner's gains)")
        sp.add_argument("--tuned", metavar="FILE.yaml", help=f"the DE-PD / GA-PD gain sets, METHOD_CASE: {{TAG: value, ...}} "
                                                             f"(default examples/{seed}_tuned_gains.yaml)")
        sp.add_argument("--spread", type=int, metavar="N", help="also run every row at N amplitudes over +-5 %% of its case's and "
                                                                "report the median, min and max (stick-slip results move with small changes)")
        sp.add_argument("--plant", metavar="FILE.yaml", help="the rig's plant file (default: the protocol project's; a case's 2 kg "
                                                             "load still replaces its mass)")
        sp.add_argument("--jobs", type=int, metavar="N", help="worker processes (default: the number of CPUs)")
        sp.add_argument("--executor", metavar="local|dask://HOST:PORT", help=EXECUTOR_HELP)
        sp.set_defaults(func=cmd_experiment_seed003_004, seed=seed)
        sp.error = _one_line_error(sp, f"softplc experiment {seed}")
    return p


def _search_options(q: argparse.ArgumentParser) -> None:
    q.add_argument("--method", default="de", choices=("de", "ga"), help="differential evolution (scipy) or seed 004's GA (default de)")
    q.add_argument("--seed", type=int, default=0, help="seed of the search (default 0): the same seed, the same result on any executor")
    q.add_argument("--out", required=True, metavar="DIR", help="writes DIR/best.yaml, DIR/history.json, DIR/report.md and its PNGs")
    q.add_argument("--executor", metavar="local|dask://HOST:PORT", help=EXECUTOR_HELP)
    q.add_argument("--jobs", type=int, metavar="N", help="local worker processes (default: the number of CPUs)")
    q.add_argument("--popsize", type=int, default=30, metavar="N", help="individuals per generation (default 30)")
    q.add_argument("--generations", type=int, default=50, metavar="N", help="generations after the initial population (default 50)")
    q.error = lambda message: q.exit(2, f"{q.prog}: {message} ({q.prog} --help lists the options)\n")  # one line, no usage block


def _tune_parsers(sub) -> None:
    t = sub.add_parser("tune", help="tune a project's tags by co-simulation with DE or GA (docs/tuning.md)")
    t.add_argument("project")
    t.add_argument("--params", required=True, metavar="TAG=LO:HI,...", help="the tags to search and their bounds (scalar REAL or DINT)")
    t.add_argument("--trajectory", required=True, metavar="SPEC", help="step:AMP, sine:AMP:FREQ_HZ, csv:FILE (t, ref) or project (the program makes the reference)")
    t.add_argument("--objective", default="paper", choices=("paper", "iae", "ise", "itae"), help="paper: sum (0.999|e| + 0.001u^2)T (default)")
    t.add_argument("--for", dest="seconds", type=positive_float, default=2.0, metavar="SECONDS", help="simulated seconds per run (default 2)")
    t.add_argument("--reference", default="Ref", metavar="TAG", help="REAL tag the reference is written to (default Ref)")
    t.add_argument("--error", default="Err", metavar="TAG", help="REAL tag the program writes the tracking error to (default Err)")
    t.add_argument("--control", default="U", metavar="TAG", help="REAL tag the program writes the control effort to (default U)")
    t.add_argument("--set", metavar="TAG=VALUE,...", help="fixed tag values for every run")
    t.add_argument("--vary", action="append", metavar="TAG=V1,V2,...",
                   help="run every candidate once per value of TAG and minimise the mean objective (robust tuning); "
                        "repeat for more tags (every combination)")
    t.add_argument("--plant", metavar="FILE.yaml", help=PLANT_HELP)
    _search_options(t)
    t.set_defaults(func=cmd_tune)
    i = sub.add_parser("identify", help="identify model parameters from data")
    isub = i.add_subparsers(dest="what", required=True)
    fr = isub.add_parser("friction", help="fit the Stribeck friction (Fs, Fc, vs, sigma) to a friction-velocity curve or a "
                                          "recorded open-loop run (docs/tuning.md)")
    fr.add_argument("--data", metavar="FILE.csv", help="the measured curve: rows v, F (a header row is skipped)")
    fr.add_argument("--plant", metavar="FILE.yaml", help="simulate the curve from this plant file's Stribeck friction instead; "
                                                         "with --trace, the model whose friction is fitted")
    fr.add_argument("--trace", metavar="FILE.csv", help="a recorded open-loop run: rows t (s), u (V, the valve command), "
                                                        "x (in, piston position); needs --plant")
    fr.add_argument("--params", metavar="NAME=LO:HI,...", help="bounds for Fs, Fc, vs, sigma (default: from the data's ranges)")
    fr.add_argument("--names", default="Fs,Fc,Vs,Sigma", metavar="A,B,C,D", help="the tags best.yaml gives Fs, Fc, vs, sigma (default Fs,Fc,Vs,Sigma)")
    _search_options(fr)
    fr.set_defaults(func=cmd_identify_friction)


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    if getattr(args, "seconds", 1.0) is not None and getattr(args, "seconds", 1.0) < 0:
        print("softplc: --for must be >= 0", file=sys.stderr)
        return 2
    if getattr(args, "sample_ms", None) is not None and round(args.sample_ms * 1e6) < 1:  # a negative period traced forever
        print("softplc: --sample-ms must be > 0 (at least 0.000001, one ns)", file=sys.stderr)
        return 2
    try:
        if getattr(args, "rt_priority", None) is not None:
            if not getattr(args, "realtime", True):
                print("softplc: --rt-priority needs --realtime", file=sys.stderr)
                return 2
            check_priority(args.rt_priority)
        if args.func in STOPPABLE:  # SIGINT / SIGTERM: a graceful stop, exit 128 + the signal
            with stop_on_signals() as args.stop:
                status = args.func(args)
            return args.stop.exit_status or status
        return args.func(args)
    except LinkError as exc:  # a required link never came up: exit 3 (docs/hil.md)
        print(str(exc), file=sys.stderr)
        return EXIT_LINK
    except SoftPLCError as exc:
        print(str(exc), file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:  # a second signal while stopping (signals.HardStop), or one before the handlers
        print(f"softplc: interrupted ({exc.args[0] if exc.args else 'SIGINT'})", file=sys.stderr)
        return 128 + getattr(exc, "signum", signal.SIGINT)
    except OSError as exc:
        print(f"softplc: {exc.filename or ''}: {exc.strerror}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
