"""Compile every numba kernel ahead (``python -m robokin.precompile``), an install step.

Small jobs never compile (:mod:`robokin.jit`); this fills numba's on-disk cache
so that later processes load every kernel at once. It sits above the facade
(it loads a robot), so :mod:`robokin.jit` stays a leaf.
"""

from __future__ import annotations

import sys

from robokin import jit


def compile_all(log=None) -> None:
    """Compile (or load) every kernel robokin has, on a small job each (an install step).

    Args:
        log: ``log(message)`` for progress (default: print on stderr).
    """
    import numpy as np

    import robokin
    from robokin.kinematics import engines as _engines

    log = log or (lambda message: print(message, file=sys.stderr, flush=True))
    robot = robokin.load("ur5")
    rng = np.random.default_rng(0)
    Q = robot.lower + rng.random((4096, robot.nq)) * (robot.upper - robot.lower)
    log("robokin: compiling the batch FK kernels ...")
    Ts = robot.fk_batch(Q, engine="numba")
    kernels = _engines.numba_kernels()
    kernels.count_bad(Q, robot.lower, robot.upper)
    c = robot.chain()
    free = np.full(robot.nq, np.inf)
    kernels.fk_chain_serial(
        Q, c.R, c.p, c.kind, c.axis, c.column, c.R_frame, c.p_frame, -free, free, Ts
    )
    log("robokin: compiling the IK kernels ...")
    robot.ik_batch(Ts[:1], engine="numba")
    robot.ik_batch(Ts[:64], engine="numba")
    log("robokin: compiling the closed-form IK kernel ...")
    from robokin.ik.all_solutions import solver_of
    from robokin.ik.analytic.compiled import compiled_for

    packed = compiled_for(solver_of(robot), robot)
    packed.solve_batch(Ts[:2])
    packed.ik_all(Ts[0].copy(), None)
    packed.ik_all(Ts[0].copy(), Q[0].copy())
    from robokin.ik.analytic.compiled import LABEL_ROWS, kernel

    kernel(LABEL_ROWS)(Q[:2].copy(), packed.F, packed.flags, np.empty(2, dtype=np.int64))
    log("robokin: compiling the general 6R kernels ...")
    from robokin.ik.analytic.general6r import compile_kernels

    compile_kernels()
    log("robokin: compiling the calibrated arms' kernel ...")
    from robokin.ik.analytic import nearby

    nearby.compile_kernels()
    log("robokin: compiling the calibrated arms' single call ...")
    from robokin.catalog import load_table
    from robokin.ik.analytic import nearby_single

    for name in ("ur5", "puma560"):  # idealised candidates: closed-form kernel, decoupled_skew
        arm = robokin.load(_calibrated(load_table(name)))
        nearby_single.compile_kernels(arm, solver_of(arm))
    log("robokin: every kernel compiled and cached")


def _calibrated(table, delta: float = 1e-3):
    """The table with every DH parameter moved by +-delta (no exact structure left)."""
    from dataclasses import replace

    rows = [
        replace(r, alpha=r.alpha + delta, a=r.a - delta, d=r.d + delta, theta=r.theta - delta)
        for r in table.rows
    ]
    return replace(table.with_rows(rows), name=table.name + "_cal")


if __name__ == "__main__":
    if not jit.available():
        sys.exit("robokin: numba is not installed or has no writable cache folder")
    compile_all()
