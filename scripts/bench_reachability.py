"""Benchmark: reachability map of a 6-joint arm, local processes vs a Dask LocalCluster.

Usage: python scripts/bench_reachability.py [--arm anthropomorphic_6r] [--voxel 0.05]
       [--orientations 50] [--workers 2] [--repeat 3]

Prints, for the same seeded job run ``--repeat`` times alternately on each
engine: the local time (process pool of N workers) and IK queries/s, the Dask
time on a default ``LocalCluster(n_workers=N, threads_per_worker=1,
processes=True)`` (cluster start-up not counted, as for a running scheduler;
each engine's workers are started and warmed by a small job first), the ratio
of each pair and of the best times, the CPU seconds the workers spent (user +
system; on a shared machine a steadier measure of the work than the wall
time), the load average, and whether the maps are identical.
"""

import argparse
import os
import time

import numpy as np

import robokin
from robokin.analysis.reachability import reachability
from robokin.parallel import DaskExecutor, LocalExecutor


def worker_pids(ex) -> list[int]:
    """Process ids of an executor's workers (all on this machine)."""
    if isinstance(ex, DaskExecutor):
        return sorted(ex._client.run(os.getpid).values())
    return sorted(ex._pool._processes)


def cpu_seconds(pids) -> float:
    """User + system CPU time the processes have used so far [s]."""
    import psutil

    return sum(sum(psutil.Process(p).cpu_times()[:2]) for p in pids)


def timed(robot, ex, kw):
    """(map, wall seconds, CPU seconds of the workers) of one run."""
    pids = worker_pids(ex)
    c, t = cpu_seconds(pids), time.perf_counter()
    m = reachability(robot, executor=ex, **kw)
    return m, time.perf_counter() - t, cpu_seconds(pids) - c


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--arm", default="anthropomorphic_6r")
    ap.add_argument("--voxel", type=float, default=0.05)
    ap.add_argument("--orientations", type=int, default=50)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    import distributed

    robot = robokin.load(a.arm)
    kw = dict(voxel=a.voxel, orientations=a.orientations, seed=0)
    warm = dict(voxel=0.1, orientations=50)  # ~10 chunks: every worker gets some
    assert reachability(robot, **warm).meta["chunks"] >= a.workers  # and numba's caches load
    rows, maps = [], []
    with (
        LocalExecutor(a.workers) as local,
        distributed.LocalCluster(
            n_workers=a.workers, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        DaskExecutor(cluster.scheduler_address) as dask,
    ):
        reachability(robot, executor=local, **warm)  # start the pool's workers
        reachability(robot, executor=dask, **warm)  # the Dask workers import robokin
        for r in range(a.repeat):
            load = os.getloadavg()[0]
            m_local, t_local, c_local = timed(robot, local, kw)
            m_dask, t_dask, c_dask = timed(robot, dask, kw)
            rows.append((t_local, t_dask, c_local, c_dask))
            maps += [m_local, m_dask]
            q = m_local.meta["ik_queries"]
            print(
                f"run {r + 1}: local {t_local:.2f} s ({q / t_local:.3g} IK queries/s), "
                f"dask {t_dask:.2f} s ({q / t_dask:.3g} IK queries/s), "
                f"dask / local = {t_dask / t_local:.2f}; worker CPU local {c_local:.1f} s, dask "
                f"{c_dask:.1f} s, ratio {c_dask / c_local:.2f}  (load average {load:.2f})",
                flush=True,
            )
    d = maps[0].to_dict()
    print(
        f"{a.arm}: voxel {a.voxel} m, {a.orientations} orientations, {d['candidates']} candidate "
        f"voxels of {d['voxels']}, {d['ik_queries']} IK queries ({d['solver']}), "
        f"{d['chunks']} chunks; reachable {d['reachable_voxels']} voxels, "
        f"mean index {d['mean_index']:.3f}, dexterous {d['volume_dexterous']:.3f} m^3"
    )
    t = np.array(rows)
    best_l, best_d = t[:, 0].min(), t[:, 1].min()
    print(
        f"best of {a.repeat}: local ({a.workers} processes) {best_l:.2f} s "
        f"({d['ik_queries'] / best_l:.3g} IK queries/s), dask (LocalCluster {a.workers} x 1 "
        f"thread) {best_d:.2f} s ({d['ik_queries'] / best_d:.3g} IK queries/s); "
        f"dask / local = {best_d / best_l:.2f} (per run: "
        f"{', '.join(f'{x:.2f}' for x in t[:, 1] / t[:, 0])}); worker CPU dask / local "
        f"{', '.join(f'{x:.2f}' for x in t[:, 3] / t[:, 2])}"
    )
    same = all(np.array_equal(maps[0].index, m.index) for m in maps[1:])
    print(f"identical maps (all {len(maps)} runs): {same}")


if __name__ == "__main__":  # worker processes re-import this file
    main()
