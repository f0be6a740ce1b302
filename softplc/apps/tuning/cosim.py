"""Co-simulation of a project for tuning: the tuner writes the reference tag between scans, reads
the program's error and control-effort tags, on simulated time only.

One built controller serves every evaluation of a process (`CoSim`, cached per thread by
`evaluate`): `restart` puts tags, engine, tasks, fault log, I/O image and modules back as a fresh
build leaves them (tests/apps/test_tune.py checks a reused run is bit-identical to a fresh one),
with the evaluation's tag values laid over the project's initial values before the prescan.

Sampling: every T, the period of the fastest periodic task (the program's control period), at
t_k = k*T, before the scan released at t_k starts (the engine's sample instants come first):
the tuner records the Err and U the scan released at t_(k-1) wrote and writes Ref = r(t_k) for
the scan about to start. So sample k (k = 1..N, N = duration/T) holds e and u of the period
that started at t_(k-1).
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import pickle
import random
import threading
from dataclasses import dataclass, field

import numpy as np

from softplc.apps.tagrefs import resolve_ref
from softplc.apps.tuning.objectives import PENALTY, objective
from softplc.core.errors import SoftPLCError
from softplc.project.controller import Controller, load
from softplc.scan.engine import TaskRuntime

TUNABLE_TYPES = ("REAL", "DINT")
# TaskRuntime's configuration; every other field is run state that `restart` sets back to its default
_TASK_CONFIG = {"name", "kind", "priority", "period_ns", "watchdog_ns", "programs"}


@dataclass(frozen=True, eq=False)  # hashed by identity (a dict key per tag)
class Slot:
    """A scalar tag's storage: its segment, offset and type name (REAL, DINT, ...)."""

    ref: str
    segment: object
    offset: int
    type: str

    def read(self) -> float:
        return self.segment[self.offset]


def slot(ctl: Controller, ref: str, where: str, types: tuple[str, ...] = TUNABLE_TYPES) -> Slot:
    """The storage of scalar tag `ref` (`Program:Name.Tag` for a program-scope tag); a one-line
    SoftPLCError starting with `where` (an option, or FILE:LINE:COL) for an unknown tag, or one that
    is not a scalar of `types`."""
    place = resolve_ref(ctl, ref, where)
    if place.atomic is None or place.dyn or place.bit is not None or place.type.name not in types:
        raise SoftPLCError(f"{where}: '{ref}' is a {place.type.name}{' array' if place.dims else ''}, not a scalar {'/'.join(types)}")
    return Slot(ref, ctl.db.memory.segments[place.type.name], place.const[place.type.name], place.type.name)


def store(s: Slot, value: float) -> None:
    """Write `value` as the tag's type stores it: REAL rounds to float32, DINT to the nearest integer."""
    s.segment[s.offset] = round(value) if s.type == "DINT" else value


class Pristine:
    """What a freshly built controller holds beyond its tags' initial values: the I/O image and the
    axes' gains (an SSV writes them; their `reset` keeps them)."""

    def __init__(self, ctl: Controller):
        self.image = list(ctl.image.values)
        self.axes = [(axis, axis.P.copy(), dict(axis.gains)) for m in ctl.modules for axis in getattr(m, "axes", ())
                     if hasattr(axis, "gains")]


def restart(ctl: Controller, pristine: Pristine, values: dict[Slot, float] | None = None) -> None:
    """Put `ctl` back where its build left it, `values` over the tags' initial values, and enter Run
    (the prescan sees them, as it sees initial values)."""
    memory = ctl.db.memory
    for name, seg in ctl.initial_memory.segments.items():
        memory.segments[name][:] = seg
    for s, value in (values or {}).items():
        store(s, value)
    ctl.image.values[:] = pristine.image
    for axis, P, gains in pristine.axes:
        axis.P[:] = P
        axis.gains.clear()
        axis.gains.update(gains)
    ctl.faults.records.clear()
    ctl.faults.counts.clear()
    engine = ctl.engine
    engine.now_ns, engine.mode, engine.current_task = 0, "program", None
    engine.rng = random.Random(engine.jitter.seed)
    engine.time_base[0] = 0.0
    engine._resume_ns, engine._lagging, engine._stop_task, engine._stop_count = 0, False, None, 0
    engine.stop_requested = False
    for task in ctl.tasks:
        _reset_task(task)
    for m in ctl.modules:
        m.reset(0)
    engine.start()


def _reset_task(task: TaskRuntime) -> None:
    for f in dataclasses.fields(task):
        if f.name not in _TASK_CONFIG:
            setattr(task, f.name, f.default_factory() if f.default_factory is not dataclasses.MISSING else f.default)
    for prog in task.programs:
        prog.last_scan_us = prog.max_scan_us = 0.0
        prog.host_ns = 0


@dataclass
class Problem:
    """What one evaluation needs, picklable (it travels to the workers): the project, the tags the
    search sets (`params`, each with its bounds), fixed tag values, the I/O tags, the trajectory and
    the scenarios (tag values laid over `fixed`, one run each: an evaluation's objective is their
    mean)."""

    project: str
    params: list[tuple[str, float, float]]
    fixed: dict[str, float]
    reference: str
    error: str
    control: str
    period_ns: int
    samples: int
    ref: np.ndarray | None  # r(t_k), k = 0..samples-1; None: the program makes its own reference
    objective: str
    plant: str | None = None
    scenarios: list[dict[str, float]] = field(default_factory=lambda: [{}])
    key: str = field(default="", compare=False)

    def __post_init__(self):
        if not self.key:
            self.key = hashlib.sha256(pickle.dumps((self.project, self.params, self.fixed, self.reference, self.error, self.control,
                                                    self.period_ns, self.samples, None if self.ref is None else self.ref.tobytes(),
                                                    self.objective, self.plant, self.scenarios))).hexdigest()


@dataclass
class Response:
    """One run's samples: t (s), reference, error and control effort; `ok` False if it faulted."""

    t: np.ndarray
    ref: np.ndarray
    e: np.ndarray
    u: np.ndarray
    ok: bool
    faults: list[str]


def control_period_ns(ctl: Controller) -> int:
    """T: the period of the fastest periodic task (the control loop's); SoftPLCError if none."""
    periods = [t.period_ns for t in ctl.tasks if t.kind == "periodic"]
    if not periods:
        raise SoftPLCError("softplc: tune: the project has no periodic task: tuning needs a periodic task (its period is the sample period T)")
    return min(periods)


def build(project: str, plant: str | None = None) -> Controller:
    ctl = load(project, plant=plant)
    ctl.engine.record_scans = False
    for m in ctl.modules:
        for axis in getattr(m, "axes", ()):
            axis.recording = False  # no 1 ms trace rows: the tuner samples the tags itself
    return ctl


class CoSim:
    """A built controller and the slots of a problem's tags, run again and again."""

    def __init__(self, problem: Problem, ctl: Controller | None = None):
        self.problem = problem
        self.ctl = ctl if ctl is not None else build(problem.project, problem.plant)
        self.pristine = Pristine(self.ctl)
        self.params = [slot(self.ctl, name, "softplc: --params") for name, _, _ in problem.params]
        self.fixed = {slot(self.ctl, name, "softplc: --set"): v for name, v in problem.fixed.items()}
        self.scenarios = [{slot(self.ctl, name, "softplc: --vary"): v for name, v in sc.items()} for sc in problem.scenarios]
        self.ref = slot(self.ctl, problem.reference, "softplc: --reference", ("REAL",))
        self.err = slot(self.ctl, problem.error, "softplc: --error", ("REAL",))
        self.u = slot(self.ctl, problem.control, "softplc: --control", ("REAL",))

    def run(self, x, scenario: int = 0) -> Response:
        """Run the trajectory with the parameter vector `x` (in `problem.params`' order) in
        scenario number `scenario`."""
        p, ctl = self.problem, self.ctl
        values = {**self.fixed, **self.scenarios[scenario], **dict(zip(self.params, (float(v) for v in x)))}
        if p.ref is not None:
            values[self.ref] = float(p.ref[0])
        restart(ctl, self.pristine, values)
        n = p.samples
        e, u, r = np.full(n, np.nan), np.full(n, np.nan), np.full(n, np.nan)
        ref_seg, ref_off = self.ref.segment, self.ref.offset
        err, eff = self.err, self.u
        traj = p.ref

        def sample(t_ns: int) -> None:
            k = t_ns // p.period_ns
            if k > 0:
                e[k - 1], u[k - 1] = err.segment[err.offset], eff.segment[eff.offset]
            if k < n:
                if traj is not None:
                    ref_seg[ref_off] = traj[k]
                r[k] = ref_seg[ref_off]

        engine = ctl.engine
        engine.sample_observers[:] = [sample]
        engine.sample_period_ns, engine.next_sample_ns = p.period_ns, 0
        try:
            engine.run_until(n * p.period_ns)
        finally:
            engine.sample_observers[:] = []
            engine.sample_period_ns = 0
        ok = ctl.mode == "run" and bool(np.isfinite(e).all() and np.isfinite(u).all())
        return Response(np.arange(1, n + 1) * p.period_ns / 1e9, r, e, u, ok, [str(f) for f in ctl.faults.major[:3]])


_LOCAL = threading.local()  # per worker thread (a Dask worker may run several): (problem key, CoSim)


def cosim_for(problem: Problem) -> CoSim:
    """This thread's CoSim of `problem`, built at its first evaluation here."""
    cached = getattr(_LOCAL, "cosim", None)
    if cached is None or cached[0] != problem.key:
        cached = _LOCAL.cosim = (problem.key, CoSim(problem))
    return cached[1]


def adopt(cosim: CoSim) -> None:
    """Make `cosim` this thread's (the main process's, which forked workers inherit)."""
    _LOCAL.cosim = (cosim.problem.key, cosim)


def objective_value(kind: str, r: Response, period_s: float) -> float:
    if not r.ok:
        return PENALTY
    value = objective(kind, r.t, r.e, r.u, period_s)
    return value if math.isfinite(value) else PENALTY


def scenario_runs(cosim: CoSim, x) -> list[Response]:
    """The runs of parameter vector `x`, one per scenario of the problem."""
    return [cosim.run(x, i) for i in range(len(cosim.problem.scenarios))]


def mean_objective(values: list[float]) -> float:
    """The scenarios' mean; PENALTY if any run failed (a gain set that fails anywhere is not robust)."""
    return PENALTY if max(values) >= PENALTY else math.fsum(values) / len(values)


def evaluate(problem: Problem, x) -> float:
    """The objective of parameter vector `x` (the function the search maps over its population)."""
    period_s = problem.period_ns / 1e9
    return mean_objective([objective_value(problem.objective, r, period_s) for r in scenario_runs(cosim_for(problem), x)])

