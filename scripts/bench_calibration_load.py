"""Calibration time on 1000 poses of a 6-axis arm, idle and beside two busy processes.

One calibration takes well under a second, so the scheduler's noise decides
a single timing. The runs are therefore interleaved: two busy processes are
started once and switched on and off; each round times one calibration
without them and one beside them, in alternating order (idle first in even
rounds, loaded first in odd ones, so a drift of the machine's own load
cancels), and gives one loaded/idle ratio. Printed: the median of those
per-round ratios with their quartiles and range, the ratio of the median
times and of the best times, the same for this process's CPU time, and the
share of a core the process got (CPU / wall; wall ratio = CPU ratio x share
ratio). A reference job (a pure-Python loop of about one calibration's CPU
time) is timed in the same rounds: its ratio is what the machine's
scheduler gives any job of that length beside the two busy processes:

    python scripts/bench_calibration_load.py [--poses 1000] [--rounds 21]

The solver limits BLAS to one thread (robokin.calibration.threads); with
``--threads-free`` it runs with numpy's default pool instead, for comparison.
The CPU-time ratio shows what the contention does to the work itself
(caches, memory), apart from the share of the cores the scheduler gives it;
three busy processes on two cores cannot do better than 1.5 in wall time.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import time

import numpy as np

SETTLE = 0.2  # [s] after switching the busy processes on, before timing


def _spin(run, stop):  # a busy process: pure Python arithmetic, one core, while ``run`` is set
    x = 0
    while not stop.is_set():
        if not run.wait(0.05):
            continue
        for _ in range(10000):
            x += 1


def _once(table, meas, free) -> tuple[float, float]:
    """Wall and CPU time of this process [s] of one calibration."""
    import robokin.calibration.api as api
    from robokin.calibration import calibrate

    t, c = time.perf_counter(), time.process_time()
    (api.calibrate.__wrapped__ if free else calibrate)(table, meas, identify="dh")
    return time.perf_counter() - t, time.process_time() - c


def _reference_job(n: int) -> None:
    x = 0
    for i in range(n):
        x += i


def _timed(job) -> tuple[float, float]:
    t, c = time.perf_counter(), time.process_time()
    job()
    return time.perf_counter() - t, time.process_time() - c


def _summary(name: str, idle: np.ndarray, loaded: np.ndarray) -> str:
    r = loaded / idle
    q1, med, q3 = np.percentile(r, [25, 50, 75])
    return (
        f"{name}: idle median {np.median(idle):.3f} s (best {idle.min():.3f}), loaded median "
        f"{np.median(loaded):.3f} s (best {loaded.min():.3f})\n"
        f"  loaded/idle per round: median {med:.2f} (quartiles {q1:.2f}-{q3:.2f}, range "
        f"{r.min():.2f}-{r.max():.2f}); ratio of medians {np.median(loaded) / np.median(idle):.2f}"
        f", of best times {loaded.min() / idle.min():.2f}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=1000)
    parser.add_argument("--rounds", type=int, default=21)
    parser.add_argument("--threads-free", action="store_true")
    args = parser.parse_args()
    from robokin.calibration import simulate
    from robokin.sources import table_from_source

    table = table_from_source("puma560")
    meas, _ = simulate(table, poses=args.poses, noise=1e-5, orientation=True, seed=0)
    _once(table, meas, args.threads_free)  # warm up
    # the reference job: pure Python of about one calibration's CPU time, timed in the
    # same rounds: the loaded/idle ratio any job of that length gets on this machine
    cpu = min(_once(table, meas, args.threads_free)[1] for _ in range(3))
    per = min(_timed(lambda: _reference_job(10**6))[1] for _ in range(3)) / 10**6
    n_ref = max(1, int(cpu / per))
    jobs = {
        "calibration": lambda: _once(table, meas, args.threads_free),
        "reference": lambda: _timed(lambda: _reference_job(n_ref)),
    }
    run, stop = mp.Event(), mp.Event()
    busy = [mp.Process(target=_spin, args=(run, stop)) for _ in range(2)]
    for p in busy:
        p.start()
    times = {(j, b): [] for j in jobs for b in (False, True)}  # (job, loaded?) -> [(wall, cpu)]
    load_before = os.getloadavg()[0]
    try:
        for k in range(args.rounds):
            for loaded in (False, True) if k % 2 == 0 else (True, False):
                (run.set if loaded else run.clear)()
                time.sleep(SETTLE)
                for name in jobs if k % 4 < 2 else reversed(list(jobs)):
                    times[name, loaded].append(jobs[name]())
            run.clear()
    finally:
        stop.set()
        run.set()
        for p in busy:
            p.join()
    idle, loaded = np.array(times["calibration", False]), np.array(times["calibration", True])
    mode = "default BLAS pool" if args.threads_free else "one BLAS thread"
    print(
        f"puma560, {args.poses} full poses, identify dh ({mode}); {args.rounds} rounds, "
        f"idle and loaded interleaved; load average {load_before:.2f} before, "
        f"{os.getloadavg()[0]:.2f} after (1 min, {os.cpu_count()} cores)"
    )
    print(_summary("wall", idle[:, 0], loaded[:, 0]))
    print(_summary("CPU of this process", idle[:, 1], loaded[:, 1]))
    share_idle = np.median(idle[:, 1] / idle[:, 0])
    share_loaded = np.median(loaded[:, 1] / loaded[:, 0])
    print(
        f"share of a core this process got (CPU / wall, median): idle {share_idle:.2f}, loaded "
        f"{share_loaded:.2f}, ratio {share_idle / share_loaded:.2f} (the scheduler's part of the "
        "wall ratio; with nothing else running at most 1 and 2/3, a ratio of 1.5)"
    )
    ref_idle, ref_loaded = np.array(times["reference", False]), np.array(times["reference", True])
    print(
        _summary(
            f"reference job (pure Python, {n_ref} additions, in the same rounds), wall",
            ref_idle[:, 0],
            ref_loaded[:, 0],
        )
    )


if __name__ == "__main__":
    main()
