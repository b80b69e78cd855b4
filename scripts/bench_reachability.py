"""Benchmark: reachability map of a 6-joint arm, local processes vs a Dask LocalCluster.

Usage: python scripts/bench_reachability.py [--arm anthropomorphic_6r] [--voxel 0.05]
       [--orientations 50] [--workers 2]
Prints, for the same seeded job: the local time (process pool of N workers)
and IK queries/s, the Dask time on LocalCluster(n_workers=N, threads_per_worker=1,
processes=True) (cluster start-up not counted, as for a running scheduler),
their ratio, and whether the two maps are identical.
"""

import argparse
import time

import numpy as np

import robokin
from robokin.analysis.reachability import reachability
from robokin.parallel import DaskExecutor, LocalExecutor


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--arm", default="anthropomorphic_6r")
    ap.add_argument("--voxel", type=float, default=0.05)
    ap.add_argument("--orientations", type=int, default=50)
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args()
    robot = robokin.load(a.arm)
    kw = dict(voxel=a.voxel, orientations=a.orientations, seed=0)
    reachability(robot, voxel=0.3, orientations=2)  # warm up (numba caches)

    with LocalExecutor(a.workers) as ex:
        reachability(robot, voxel=0.3, orientations=2, executor=ex)  # start the pool's workers
        t = time.perf_counter()
        local = reachability(robot, executor=ex, **kw)
        t_local = time.perf_counter() - t
    d = local.to_dict()
    print(
        f"{a.arm}: voxel {a.voxel} m, {a.orientations} orientations, {d['candidates']} candidate "
        f"voxels of {d['voxels']}, {d['ik_queries']} IK queries ({d['solver']}), "
        f"{d['chunks']} chunks"
    )
    print(
        f"local ({a.workers} processes): {t_local:.2f} s, "
        f"{d['ik_queries'] / t_local:.3g} IK queries/s; "
        f"reachable {d['reachable_voxels']} voxels, mean index {d['mean_index']:.3f}, "
        f"dexterous {d['volume_dexterous']:.3f} m^3"
    )

    import distributed

    with distributed.LocalCluster(
        n_workers=a.workers, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        with DaskExecutor(cluster.scheduler_address) as ex:
            reachability(robot, voxel=0.3, orientations=2, executor=ex)  # workers import robokin
            t = time.perf_counter()
            remote = reachability(robot, executor=ex, **kw)
            t_dask = time.perf_counter() - t
    print(
        f"dask (LocalCluster {a.workers} x 1 thread): {t_dask:.2f} s, "
        f"{d['ik_queries'] / t_dask:.3g} IK queries/s; dask / local = {t_dask / t_local:.2f}; "
        f"identical maps: {np.array_equal(local.index, remote.index)}"
    )


if __name__ == "__main__":  # worker processes re-import this file
    main()
