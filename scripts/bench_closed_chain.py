"""Benchmark closed-chain fk_batch: the per-row loop against the vectorised solver.

    python scripts/bench_closed_chain.py [--n 262144] [--loop-n 2000] [--repeat 3]

In one run, for the catalog arm ``parallelogram`` and the four-bar
``tests/data/fourbar.yaml``, on the same seeded random configurations within
the joint limits:

- per-row: ``fk_batch(Q, engine="pinocchio")``, the Python loop over ``full_q``
  (each row solved from the reference configuration), on the first --loop-n rows;
- batched: ``fk_batch(Q)`` (the default, vectorised) on all --n rows.

Throughput is configurations per second; the ratio is batched / per-row. The
largest pose difference between the two on the looped rows is printed too.
Timings are the best of --repeat runs (a shared machine is noisy); the first,
untimed call warms up imports and caches.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from _timing import best

import robokin

ROOT = Path(__file__).resolve().parents[1]
SOURCES = ("parallelogram", str(ROOT / "tests" / "data" / "fourbar.yaml"))


def main() -> None:
    """Run the benchmark and print one line per robot."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=262144, help="configurations, batched")
    parser.add_argument("--loop-n", type=int, default=2000, help="configurations, per-row loop")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    print(
        f"{'robot':<14} {'per-row [cfg/s]':>16} {'batched [cfg/s]':>16}"
        f" {'ratio':>7} {'max |dT|':>9}"
    )
    for source in SOURCES:
        robot = robokin.load(source)
        rng = np.random.default_rng(args.seed)
        Q = rng.uniform(robot.lower, robot.upper, (args.n, robot.nq))
        Ql = Q[: args.loop_n]
        robot.fk_batch(Q[:64])  # warm-up (imports, reference, caches)
        robot.fk_batch(Q[:64], engine="pinocchio")
        t_loop = best(lambda r=robot, q=Ql: r.fk_batch(q, engine="pinocchio"), args.repeat)
        t_batch = best(lambda r=robot, q=Q: r.fk_batch(q), args.repeat)
        diff = np.max(np.abs(robot.fk_batch(Ql) - robot.fk_batch(Ql, engine="pinocchio")))
        loop_rate, batch_rate = len(Ql) / t_loop, len(Q) / t_batch
        print(
            f"{robot.name:<14} {loop_rate:>16,.0f} {batch_rate:>16,.0f}"
            f" {batch_rate / loop_rate:>6.1f}x {diff:>9.1e}"
        )
    print(
        f"(per-row on {args.loop_n} rows, batched on {args.n} rows, best of {args.repeat};"
        " ratio = batched / per-row throughput)"
    )


if __name__ == "__main__":
    main()
