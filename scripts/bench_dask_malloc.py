"""A/B of the Dask worker fix: glibc thresholds raised per task (on) or not (off), one cluster.

Usage: python scripts/bench_dask_malloc.py [--voxel 0.07] [--repeat 3]

The same seeded reachability job (anthropomorphic_6r, 50 orientations) runs
alternately on one default ``LocalCluster(2 workers x 1 thread)`` with
:func:`robokin.parallel.worker.glibc_thresholds` switched off on the workers
(``dask-off``: the state before the fix) and on (``dask-on``), and on a local
pool of 2 processes; prints wall time and the workers' CPU time (user +
system) of each run, so the three are compared under the same load.
"""

import argparse
import contextlib
import os
import time

import robokin
from robokin.analysis.reachability import reachability
from robokin.parallel import DaskExecutor, LocalExecutor


def set_scope(on: bool) -> bool:
    """On a worker: robokin's per-task glibc thresholds on or off."""
    import robokin.parallel.worker as worker

    if not hasattr(worker, "_glibc_thresholds"):
        worker._glibc_thresholds = worker.glibc_thresholds
    worker.glibc_thresholds = worker._glibc_thresholds if on else contextlib.nullcontext
    return on


def cpu_seconds(pids) -> float:
    """User + system CPU time of the processes so far [s]."""
    import psutil

    return sum(sum(psutil.Process(p).cpu_times()[:2]) for p in pids)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--voxel", type=float, default=0.07)
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    import distributed

    robot = robokin.load("anthropomorphic_6r")
    kw = dict(voxel=a.voxel, orientations=50, seed=0)
    warm = dict(voxel=0.1, orientations=50)
    with (
        LocalExecutor(2) as local,
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        DaskExecutor(cluster.scheduler_address) as dask,
    ):
        reachability(robot, executor=local, **warm)
        reachability(robot, executor=dask, **warm)
        pids = {
            "local": sorted(local._pool._processes),
            "dask": sorted(dask._client.run(os.getpid).values()),
        }
        for r in range(a.repeat):
            for name in ("dask-off", "dask-on", "local"):
                ex = local if name == "local" else dask
                if ex is dask:
                    dask._client.run(set_scope, name == "dask-on")
                p = pids[ex.name]
                c, t = cpu_seconds(p), time.perf_counter()
                m = reachability(robot, executor=ex, **kw)
                print(
                    f"run {r + 1} {name:9s} wall {time.perf_counter() - t:6.2f} s  worker CPU "
                    f"{cpu_seconds(p) - c:6.2f} s  ({m.meta['chunks']} chunks, load average "
                    f"{os.getloadavg()[0]:.1f})",
                    flush=True,
                )


if __name__ == "__main__":  # worker processes re-import this file
    main()
