"""Calibration time on 1000 poses of a 6-axis arm, idle and beside two busy processes.

Prints both timings (best of a few runs each) and their ratio, measured side
by side in one run, so the figure does not depend on when it was taken:

    python scripts/bench_calibration_load.py [--poses 1000] [--repeat 3]

The solver limits BLAS to one thread (robokin.calibration.threads); with
``--threads-free`` it runs with numpy's default pool instead, for comparison.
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
    import robokin.calibration.api as api
    from robokin.calibration import calibrate

    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        (api.calibrate.__wrapped__ if free else calibrate)(table, meas, identify="dh")
        best = min(best, time.perf_counter() - t)
    return best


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
    print(f"idle: {idle:.3f} s   two busy processes: {loaded:.3f} s   ratio {loaded / idle:.2f}")


if __name__ == "__main__":
    main()
