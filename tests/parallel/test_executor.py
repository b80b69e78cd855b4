"""The executor: same seeded result on every engine, reduction in task order.

Dask runs on a small ``distributed.LocalCluster`` started once for this module.
"""

import io
import os
import sys

import numpy as np
import pytest

import robokin
from robokin.analysis.reachability import reachability
from robokin.parallel import (
    DaskExecutor,
    LocalExecutor,
    chunk_seeds,
    chunk_slices,
    executor_for,
    run_job,
)
from robokin.parallel.executor import ParallelError
from robokin.parallel.progress import Progress


@pytest.fixture(scope="module")
def dask_address():
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    )
    try:
        yield cluster.scheduler_address
    finally:
        cluster.close()


def _partial_sum(task):
    """A seeded Monte-Carlo chunk: (chunk number, sum of its uniforms, its count)."""
    k, sl, seedseq = task
    x = np.random.default_rng(seedseq).random(sl.stop - sl.start)
    return k, float(x.sum()), len(x)


def _tasks(seed=7, n=50_000):
    slices = chunk_slices(n, cost_per_item=1.0, target_cost=4000)
    return [
        (k, s, ss)
        for k, (s, ss) in enumerate(zip(slices, chunk_seeds(seed, len(slices)), strict=True))
    ]


def _fold(state, part):
    k, s, m = part
    state["order"].append(k)
    state["sum"] += s  # float addition: only the order makes this reproducible
    state["n"] += m
    return state


def _run(ex, seed=7):
    return run_job(ex, _partial_sum, _tasks(seed), _fold, {"order": [], "sum": 0.0, "n": 0})


@pytest.fixture(autouse=True, scope="module")
def _by_value():
    cloudpickle = pytest.importorskip("cloudpickle")
    cloudpickle.register_pickle_by_value(sys.modules[__name__])  # dask workers get _partial_sum
    yield
    cloudpickle.unregister_pickle_by_value(sys.modules[__name__])


def test_chunks_cover_the_job_in_order():
    slices = chunk_slices(10_001, cost_per_item=3.0, target_cost=1000)
    assert slices[0].start == 0 and slices[-1].stop == 10_001
    assert all(a.stop == b.start for a, b in zip(slices[:-1], slices[1:], strict=True))
    assert max(s.stop - s.start for s in slices) <= 334
    assert chunk_slices(0) == []


def test_seeds_are_independent_and_reproducible():
    a = [np.random.default_rng(s).random() for s in chunk_seeds(3, 4)]
    b = [np.random.default_rng(s).random() for s in chunk_seeds(3, 4)]
    assert a == b and len(set(a)) == 4


def test_in_process_and_process_pool_agree_bit_for_bit():
    with LocalExecutor(1) as ex:
        one = _run(ex)
    with LocalExecutor(2) as ex:
        two = _run(ex)
    assert one["order"] == list(range(len(_tasks())))
    assert one == two and one["n"] == 50_000
    assert abs(one["sum"] / one["n"] - 0.5) < 0.01
    with LocalExecutor(1) as ex:
        assert _run(ex, seed=8)["sum"] != one["sum"]


@pytest.mark.slow
def test_dask_cluster_gives_the_same_result(dask_address):
    with LocalExecutor(1) as ex:
        local = _run(ex)
    with executor_for(dask=dask_address) as ex:
        assert ex.name == "dask" and ex.workers == 2
        remote = _run(ex)
    assert remote == local


def test_bad_requests_raise_robokin_errors():
    with pytest.raises(ParallelError, match="need 1 to"):
        LocalExecutor(0)
    with pytest.raises(ParallelError, match="need 1 to"):
        LocalExecutor(10**12)
    with pytest.raises(ParallelError) as err:
        DaskExecutor("tcp://127.0.0.1:9", timeout=1.0)
    assert err.value.where == "--dask" and err.value.source == "tcp://127.0.0.1:9"


def test_progress_bar_draws_on_a_terminal_only():
    out = io.StringIO()
    bar = Progress(4, "job", enabled=True, stream=out)
    for _ in range(4):
        bar.update()
    bar.close()
    assert "4/4" in out.getvalue() and "#" * 30 in out.getvalue()
    started = io.StringIO()
    Progress(4, "job", enabled=True, stream=started)  # drawn before any chunk is done
    assert "job [" + "." * 30 + "] 0/4" in started.getvalue()
    quiet = io.StringIO()
    Progress(4, "job", stream=quiet).update()  # StringIO is not a terminal
    assert quiet.getvalue() == ""


def _have_ik() -> bool:
    try:
        import robokin.ik.analytic  # noqa: F401
    except ImportError:
        return False
    return True


@pytest.mark.slow
@pytest.mark.skipif(not _have_ik(), reason="needs the IK solvers (robokin.ik)")
@pytest.mark.parametrize("engine", ["analytic", "numerical"])
def test_reachability_map_is_identical_on_every_engine(dask_address, engine):
    robot = robokin.load("planar_3r")
    if engine == "numerical":  # ~1-5 ms per query: a coarse map, one start
        kw = dict(voxel=0.3, orientations=4, restarts=1)
    else:
        kw = dict(voxel=0.05, orientations=24)
    kw.update(seed=5, engine=engine)
    with LocalExecutor(1) as ex:
        here = reachability(robot, executor=ex, **kw)
    with LocalExecutor(2) as ex:
        pool = reachability(robot, executor=ex, **kw)
    with DaskExecutor(dask_address) as ex:
        dask = reachability(robot, executor=ex, **kw)
    assert here.meta["chunks"] > 1  # really split, so order and placement matter
    assert dask.meta["engine"] == "dask" and here.meta["engine"] == "local"
    assert np.array_equal(here.index, pool.index) and np.array_equal(here.index, dask.index)
    assert np.array_equal(here.origin, dask.origin)
    assert np.array_equal(here.orientations, dask.orientations)
    assert 0 < here.index.mean() < 1


def _on_every_engine(dask_address, job):
    """job(executor) in-process, on 2 local processes and on the Dask cluster."""
    out = []
    for make in (lambda: LocalExecutor(1), lambda: LocalExecutor(2)):
        with make() as ex:
            out.append(job(ex))
    with DaskExecutor(dask_address) as ex:
        out.append(job(ex))
    return out


def _same(a, b):
    """Equal dicts of numbers and arrays, bit for bit."""
    assert a.keys() == b.keys()
    for k in a:
        if isinstance(a[k], dict):
            _same(a[k], b[k])
        else:
            assert np.array_equal(np.asarray(a[k]), np.asarray(b[k])), k


@pytest.mark.slow
def test_monte_carlo_accuracy_studies_are_identical_on_every_engine(dask_address):
    from robokin.analysis.accuracy import accuracy, repeatability

    robot = robokin.load("planar_3r")
    q = [0.3, 0.8, -0.5]
    reps = _on_every_engine(
        dask_address, lambda ex: repeatability(robot, q, 1e-3, 300_000, seed=2, executor=ex)
    )
    accs = _on_every_engine(
        dask_address, lambda ex: accuracy(robot.table, q, 1e-3, 1e-3, 350, seed=2, executor=ex)
    )
    for runs in (reps, accs):
        _same(runs[0], runs[1])
        _same(runs[0], runs[2])
    assert 0 < reps[0]["rms_mc"] and 0 < accs[0]["rms_mc"]


@pytest.mark.slow
def test_calibration_study_is_identical_on_every_engine(dask_address):
    from robokin.calibration.study import calibration_study
    from robokin.catalog import load_table

    table = load_table("puma560")
    runs = _on_every_engine(
        dask_address,
        lambda ex: calibration_study(table, trials=4, poses=30, seed=1, validation=20, executor=ex),
    )
    _same(runs[0], runs[1])
    _same(runs[0], runs[2])
    assert runs[0]["trials"] == 4


@pytest.mark.slow
def test_workspace_command_takes_workers_and_dask(dask_address, capsys):
    import json

    from robokin.cli.main import main

    outs = []
    for opts in (["--workers", "1"], ["--workers", "2"], ["--dask", dask_address]):
        assert main(["workspace", "planar_2r", "--samples", "4096", "--json", *opts]) == 0
        outs.append(json.loads(capsys.readouterr().out))
    assert outs[0]["estimator"]["name"].endswith("IK membership")  # the executor ran the job
    assert outs[0] == outs[1] == outs[2]


def test_glibc_thresholds_are_raised_for_a_task_and_restored(monkeypatch):
    from robokin.parallel import worker

    calls = []
    monkeypatch.setattr(worker, "_mallopt", lambda: lambda p, v: calls.append((p, v)))
    monkeypatch.setattr(worker, "in_worker_process", lambda: True)
    monkeypatch.setenv("MALLOC_TRIM_THRESHOLD_", "65536")  # as Dask's nanny sets it
    monkeypatch.delenv("MALLOC_MMAP_THRESHOLD_", raising=False)
    assert worker.run_task(len, "abc") == 3
    M_TRIM, M_MMAP = worker.M_TRIM_THRESHOLD, worker.M_MMAP_THRESHOLD
    assert calls == [(M_MMAP, 32 << 20), (M_TRIM, 64 << 20), (M_MMAP, 128 << 10), (M_TRIM, 65536)]
    calls.clear()
    monkeypatch.delenv("MALLOC_TRIM_THRESHOLD_")
    worker.run_task(len, "abc")  # glibc's dynamic thresholds are left alone
    monkeypatch.setattr(worker, "in_worker_process", lambda: False)
    monkeypatch.setenv("MALLOC_TRIM_THRESHOLD_", "65536")
    worker.run_task(len, "abc")  # the user's own process is left alone
    assert calls == []


@pytest.mark.slow
def test_dask_workers_get_the_task_settings(dask_address):
    """On a nanny worker: the variable is set (the cause); a task runs with one kernel thread."""
    with DaskExecutor(dask_address) as ex:
        env = ex._client.run(os.environ.get, "MALLOC_TRIM_THRESHOLD_")
        assert set(env.values()) == {"65536"}  # Dask's default, the cause of the slowdown
        seen = list(ex.imap(_settings_in_task, [0, 1]))
    assert all(s == (True, 1) for s in seen), seen


def _settings_in_task(_):
    """(in a worker process, numba threads) where the task runs."""
    import numba

    from robokin.parallel.worker import in_worker_process

    return in_worker_process(), numba.get_num_threads()


def test_glibc_thresholds_are_restored_when_the_last_task_leaves(monkeypatch):
    from robokin.parallel import worker

    calls = []
    monkeypatch.setattr(worker, "_mallopt", lambda: lambda p, v: calls.append(v))
    monkeypatch.setattr(worker, "in_worker_process", lambda: True)
    monkeypatch.setenv("MALLOC_TRIM_THRESHOLD_", "65536")
    with worker.glibc_thresholds():
        with worker.glibc_thresholds():  # a second task thread of the same worker
            assert calls == [32 << 20, 64 << 20]
        assert calls == [32 << 20, 64 << 20]  # still raised: the first task runs on
    assert calls == [32 << 20, 64 << 20, 128 << 10, 65536]


def _sleepy(k):
    """Task 0 is a straggler (2 s); the others return at once. (k, start, end) [s since epoch]."""
    import time

    t = time.time()
    if k == 0:
        time.sleep(2.0)
    return k, t, time.time()


@pytest.mark.slow
def test_a_slow_task_does_not_idle_the_other_workers():
    with LocalExecutor(2) as ex:
        list(ex.imap(_sleepy, [1, 2, 3, 4]))  # start both workers
        out = list(ex.imap(_sleepy, range(20), window=4))
    assert [k for k, _, _ in out] == list(range(20))  # yielded in task order
    end0 = out[0][2]
    started_during = sum(start < end0 for _, start, _ in out[1:])
    assert started_during > 4  # the old in-order window stopped at 3 behind the straggler


def _nap(k):
    """(k, pid): task 0 naps 0.4 s, the others 0.3 s."""
    import time

    time.sleep(0.4 if k == 0 else 0.3)
    return k, os.getpid()


@pytest.mark.slow
def test_default_workers_start_a_pool_only_for_a_long_job(monkeypatch):
    monkeypatch.setattr(os, "cpu_count", lambda: 2)
    with LocalExecutor() as ex:  # the default: all cores, adaptive
        assert ex.adaptive and ex.workers == 2
        short = _run(ex)  # 13 chunks of ~1 ms: not worth a pool
        assert ex._pool is None
        long = list(ex.imap(_nap, range(10)))  # 0.4 s x 9 left > 2 s: the pool starts
        assert ex._pool is not None
    assert [k for k, _ in long] == list(range(10))
    assert long[0][1] == os.getpid() and {p for _, p in long[1:]} - {os.getpid()}
    with LocalExecutor(1) as ex:
        assert short == _run(ex)
    with LocalExecutor(2) as ex:  # an explicit count always uses the processes
        assert not ex.adaptive
        list(ex.imap(_partial_sum, _tasks()[:3]))
        assert ex._pool is not None


@pytest.mark.slow
def test_workers_used_names_where_the_job_ran():
    """A short job under the default count runs in-process (1 worker); workers=2 uses 2."""
    from robokin.parallel.executor import LocalExecutor

    with LocalExecutor() as ex:
        assert list(ex.imap(abs, [-1, -2, -3])) == [1, 2, 3]
        assert ex.workers_used == 1
    with LocalExecutor(2) as ex:
        assert list(ex.imap(abs, [-1, -2, -3])) == [1, 2, 3]
        assert ex.workers_used == 2
