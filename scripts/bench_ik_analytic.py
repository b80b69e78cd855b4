"""Benchmark the closed-form IK: batched throughput and completeness per arm.

    python scripts/bench_ik_analytic.py [--n 20000] [--repeat 3] [--seed 0]

For every catalog arm with a closed form (``solver_for(table)`` not None), on
--n seeded random configurations q inside the limits, target = tool0 pose of
q (``robot.fk_batch``, the Pinocchio-backed FK):

- poses/s of ``solve_batch`` (wall time, best of --repeat; the first call
  warms up), and poses per CPU second (process time summed over the threads:
  what a loaded machine does not distort; a free machine with k cores runs up
  to k times that, as ``solve_batch`` spreads its chunks over a thread pool);
- found: the fraction of targets whose own q is among the solutions (modulo
  2 pi), which a complete solution set must reach (100%);
- sols: the mean number of solutions per target (branches, no 2 pi copies);
- max err: the largest task error of any returned solution, by robot.fk_batch.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from _timing import best

import robokin
from robokin.catalog import load_table, names
from robokin.ik.analytic import solver_for


def main() -> None:
    """Run the benchmark and print one line per arm."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=20000, help="targets per arm")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    print(
        f"{'arm':<20} {'structure':<22} {'task':<12} {'poses/s':>10} {'/CPU-s':>10} {'found':>8}"
        f" {'sols':>5} {'max err':>9}"
    )
    for name in names():
        table = load_table(name)
        s = solver_for(table)
        if s is None:
            continue
        robot = robokin.load(table)
        rng = np.random.default_rng(args.seed)
        q = rng.uniform(table.lower_limits(), table.upper_limits(), (args.n, table.nq))
        Ts = robot.fk_batch(q)
        s.solve_batch(Ts[:64])
        t = best(lambda s=s, Ts=Ts: s.solve_batch(Ts), args.repeat)
        cpu = time.process_time()
        s.solve_batch(Ts)
        cpu = time.process_time() - cpu
        Q, ok = s.solve_batch(Ts)
        d = Q - q[:, None, :]
        revolute = np.array([table.rows[i - 1].joint == "revolute" for i in table.active_rows])
        d[..., revolute] = np.mod(d[..., revolute] + np.pi, 2 * np.pi) - np.pi
        found = np.any(ok & (np.abs(d).max(axis=-1) < 1e-6), axis=1).mean()
        sols = Q[ok]
        F = robot.fk_batch(sols) if len(sols) else np.zeros((0, 4, 4))
        err = s.task_error(F, np.repeat(Ts[:, None], ok.shape[1], axis=1)[ok])
        print(
            f"{name:<20} {s.structure:<22} {s.task:<12} {args.n / t:>10,.0f} {args.n / cpu:>10,.0f}"
            f" {100 * found:>7.2f}% {ok.sum(1).mean():>5.2f} {err.max(initial=0):>9.1e}"
        )


if __name__ == "__main__":
    main()
