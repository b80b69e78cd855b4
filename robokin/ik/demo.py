"""The inverse-kinematics part of ``robokin demo``: every catalog arm, both solvers."""

from __future__ import annotations

import time

import numpy as np

TARGETS = 200  # random reachable targets per arm


def demo_section(out_dir) -> str:
    """Solve random reachable targets of every catalog arm, numerically and in closed form.

    Targets are the FK of random q inside the limits (seeded). For each arm:
    the numerical batch solver's success rate and mean time per solve, and,
    where the table has a closed form, the structure found, the mean number of
    solutions per target, whether the generating q is among them, and the
    largest FK error of any returned solution (checked with ``robot.fk``).

    Returns:
        A short multi-line summary, one line per arm.
    """
    import robokin
    from robokin import catalog
    from robokin.ik.analytic import solver_for
    from robokin.kinematics.task import task_error_from_poses, task_rows

    lines = [f"inverse kinematics: {TARGETS} random reachable targets per arm (FK of q in limits)"]
    rng = np.random.default_rng(0)
    for name in catalog.names():
        robot = robokin.load(name)
        Q = robot.lower + rng.random((TARGETS, robot.nq)) * (robot.upper - robot.lower)
        Ts = robot.fk_batch(Q)
        solver = solver_for(robot.table) if not robot.is_closed_chain else None
        task = solver.task if solver is not None else _task_of(robot)
        robot.ik_batch(Ts[:32], task=task)  # compile or load the (parallel) kernel untimed
        start = time.perf_counter()
        result = robot.ik_batch(Ts, task=task)
        per_solve = (time.perf_counter() - start) / TARGETS
        line = (
            f"  {name:<20} task {task:<11} numerical {100 * result.success.mean():6.2f}%"
            f" {per_solve * 1e3:7.3f} ms/solve"
        )
        if solver is not None:
            rows = task_rows(task)
            counts, distinct, found, worst = [], [], 0, 0.0
            for q, T in zip(Q, Ts, strict=True):
                sols = robot.ik_all(T, task=task)
                counts.append(len(sols))
                kept: list[np.ndarray] = []
                for s in sols:  # configurations, the 2 pi copies of an angle counted once
                    if not any(_same(robot, s, k) for k in kept):
                        kept.append(s)
                distinct.append(len(kept))
                found += any(_same(robot, s, q) for s in sols)
                for s in sols:
                    e = task_error_from_poses(robot.fk(s), T)[rows]
                    worst = max(worst, float(np.abs(e).max()))
            copies = ""
            if np.mean(counts) > np.mean(distinct):
                copies = f" ({np.mean(counts):.2f} with their 2 pi copies in the limits)"
            line += (
                f"; closed form ({solver.structure}): {np.mean(distinct):.2f} solutions/target"
                + copies
                + f", own q found {100 * found / TARGETS:.0f}%, max FK error {worst:.1e}"
            )
        lines.append(line)
    return "\n".join(lines)


def _task_of(robot) -> str:
    """The natural task of an arm without a closed form: its full pose if it has 6+ joints."""
    if robot.nq >= 6:
        return "pose"
    return "planar_pose" if robot.is_closed_chain else "position"


def _same(robot, a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two q are the same configuration (revolute angles modulo 2 pi)."""
    d = np.asarray(a) - np.asarray(b)
    revolute = np.isin(np.arange(robot.nq), _revolute_columns(robot))
    d = np.where(revolute, (d + np.pi) % (2 * np.pi) - np.pi, d)
    return bool(np.abs(d).max() < 1e-6)


def _revolute_columns(robot) -> list[int]:
    table = robot.table
    return [k for k, i in enumerate(table.active_rows) if table.rows[i - 1].joint == "revolute"]
