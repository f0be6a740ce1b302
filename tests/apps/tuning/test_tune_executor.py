"""The executors: a Dask LocalCluster on 127.0.0.1 gives the local results, byte for byte (a
search, and `run_jobs` as the experiments use it); an unreachable scheduler is one line, exit 2."""

from __future__ import annotations

import operator
import socket

import pytest
from test_tune_commands import LOOP_RUNGS, LOOP_TAGS, LOOP_TASKS, one_line_error

from softplc.apps.executor import dask_address
from softplc.apps.experiments.common import run_jobs
from softplc.apps.tuning.tune import run_tune
from softplc.core.errors import SoftPLCError

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def scheduler():
    """dask://HOST:PORT of a two-worker LocalCluster (worker processes, one thread each)."""
    with distributed.LocalCluster(host="127.0.0.1", dashboard_address=None, n_workers=2, threads_per_worker=1,
                                  processes=True) as cluster:
        yield "dask://" + cluster.scheduler_address.removeprefix("tcp://")


def test_executor_addresses():
    assert dask_address(None) is None and dask_address("local") is None
    assert dask_address("dask://127.0.0.1:8786") == "tcp://127.0.0.1:8786"
    assert dask_address("dask://[::1]:8786") == "tcp://[::1]:8786"
    for bad in ("dask://host", "tcp://127.0.0.1:8786", "dask://h:0", "dask://h:99999"):
        with pytest.raises(SoftPLCError, match="is not 'local' or 'dask://HOST:PORT'"):
            dask_address(bad)


@pytest.mark.parametrize("method", ["de", "ga"])
def test_a_search_on_dask_matches_the_local_one(scheduler, tmp_path, method, project_file):
    loop = project_file(LOOP_TAGS, LOOP_RUNGS, tasks=LOOP_TASKS, name="loop.yaml")
    for name, executor in (("local", None), ("dask", scheduler)):
        run_tune(str(loop), "Kp=0:5,Kd=0:2", "step:1", tmp_path / name, objective="itae", seconds=0.3, popsize=6,
                 generations=2, seed=3, method=method, executor=executor, jobs=1, progress=None, report=False)
    for file in ("history.json", "best.yaml"):
        assert (tmp_path / "local" / file).read_bytes() == (tmp_path / "dask" / file).read_bytes()


def test_run_jobs_on_dask_collects_every_item_and_maps_in_order(scheduler):
    got, mapped = [], []
    used = run_jobs(list(range(20)), operator.neg, 2, got.append, lambda mapper: mapped.extend(mapper(abs, range(-5, 0))),
                    executor=scheduler)
    assert sorted(got) == list(range(-19, 1)) and mapped == [5, 4, 3, 2, 1] and used == 2


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]  # closed again: nothing listens there


def test_an_unreachable_scheduler_is_one_line_exit_2(tmp_path, capsys, project_file):
    loop = project_file(LOOP_TAGS, LOOP_RUNGS, tasks=LOOP_TASKS, name="loop.yaml")
    port = free_port()
    one_line_error(capsys, ["tune", str(loop), "--params", "Kp=0:1", "--trajectory", "step:1", "--out", str(tmp_path / "o"),
                            "--executor", f"dask://127.0.0.1:{port}"], f"cannot reach the Dask scheduler at tcp://127.0.0.1:{port}")
    one_line_error(capsys, ["experiment", "seed001", "--out", str(tmp_path / "e"), "--groups", "no_load",
                            "--executor", f"dask://127.0.0.1:{port}"], "cannot reach the Dask scheduler")


def test_an_experiment_on_dask_writes_the_local_bytes(scheduler, tmp_path):
    from softplc.apps.experiments.seed002 import run_seed002

    cases = {"gains": "simulation", "loads": "2.5", "supplies": "3", "duration_s": 0.5, "progress": None, "report": False}
    run_seed002(tmp_path / "local", jobs=1, **cases)
    run_seed002(tmp_path / "dask", executor=scheduler, **cases)
    assert (tmp_path / "local" / "results.json").read_bytes() == (tmp_path / "dask" / "results.json").read_bytes()
    traces = sorted(p.name for p in (tmp_path / "local" / "traces").iterdir())
    assert len(traces) == 3 and traces == sorted(p.name for p in (tmp_path / "dask" / "traces").iterdir())
    for name in traces:
        assert (tmp_path / "local" / "traces" / name).read_bytes() == (tmp_path / "dask" / "traces" / name).read_bytes()
