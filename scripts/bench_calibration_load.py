"""Calibration time on 1000 poses of a 6-axis arm, idle and beside two busy processes.

Prints both timings (best of a few runs each) and their ratio, measured side
by side in one run, so the figure does not depend on when it was taken:

    python scripts/bench_calibration_load.py [--poses 1000] [--repeat 3]

The solver limits BLAS to one thread (robokin.calibration.threads); with
``--threads-free`` it runs with numpy's default pool instead, for comparison.
The CPU time of this process is printed as well: its ratio shows what the
contention does to the work itself (caches, memory), apart from the share
of the cores the scheduler gives it.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import time


def _spin(stop):  # a busy process: pure Python arithmetic, one core
    x = 0
    while not stop.is_set():
        for _ in range(10000):
            x += 1


def _time(table, meas, repeat, free):
    """Best wall time and best CPU time of this process [s] over ``repeat`` runs."""
    import robokin.calibration.api as api
    from robokin.calibration import calibrate

    best, best_cpu = float("inf"), float("inf")
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        (api.calibrate.__wrapped__ if free else calibrate)(table, meas, identify="dh")
        best = min(best, time.perf_counter() - t)
        best_cpu = min(best_cpu, time.process_time() - c)
    return best, best_cpu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=1000)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--threads-free", action="store_true")
    args = parser.parse_args()
    from robokin.calibration import simulate
    from robokin.sources import table_from_source

    table = table_from_source("puma560")
    meas, _ = simulate(table, poses=args.poses, noise=1e-5, orientation=True, seed=0)
    _time(table, meas, 1, args.threads_free)  # warm up
    idle = _time(table, meas, args.repeat, args.threads_free)
    stop = mp.Event()
    busy = [mp.Process(target=_spin, args=(stop,)) for _ in range(2)]
    for p in busy:
        p.start()
    try:
        loaded = _time(table, meas, args.repeat, args.threads_free)
    finally:
        stop.set()
        for p in busy:
            p.join()
    mode = "default BLAS pool" if args.threads_free else "one BLAS thread"
    print(f"puma560, {args.poses} full poses, identify dh ({mode})")
    print(
        f"idle: {idle[0]:.3f} s   two busy processes: {loaded[0]:.3f} s   "
        f"ratio {loaded[0] / idle[0]:.2f}"
    )
    print(
        f"CPU time of this process: {idle[1]:.3f} s and {loaded[1]:.3f} s, ratio "
        f"{loaded[1] / idle[1]:.2f} (the work itself; the wall ratio adds the share of "
        f"the cores: at best 1.5 for three busy processes on two cores)"
    )


if __name__ == "__main__":
    main()
