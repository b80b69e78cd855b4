"""The inverse-kinematics part of ``robokin demo``: every catalog arm, both solvers."""

from __future__ import annotations

import time

import numpy as np

TARGETS = 200  # random reachable targets per arm
CLOSED_FORM_TARGETS = 50  # the first of them, solved in closed form too (Python, ~10-60 ms each)
SAME = 1e-6  # [rad, m] largest joint difference of one configuration
WARM_UP = 32  # targets of the untimed batch (the parallel kernel, as the timed batch)


def demo_section(out_dir, progress=None) -> str:
    """Solve random reachable targets of every catalog arm, numerically and in closed form.

    Targets are the FK of random q inside the limits (seeded). For each arm:
    the numerical batch solver's success rate and mean time per solve, and,
    where the table has a closed form, the structure found, the mean number of
    solutions per target, whether the generating q is among them, and the
    largest FK error of any returned solution (checked with ``robot.fk_batch``).

    Args:
        out_dir: Unused (the section writes no file).
        progress: ``progress(message)`` before each arm (default: nothing).

    Returns:
        A short multi-line summary, one line per arm.
    """
    import robokin
    from robokin import catalog, jit
    from robokin.ik import ik_all
    from robokin.ik.analytic import solver_for
    from robokin.kinematics.task import task_error_from_poses, task_rows

    lines = [
        f"inverse kinematics: {TARGETS} random reachable targets per arm (FK of q in limits), "
        f"the first {CLOSED_FORM_TARGETS} also in closed form"
    ]
    rng = np.random.default_rng(0)
    progress = progress or (lambda message: None)
    names = catalog.names()
    for k, name in enumerate(names, 1):
        robot = robokin.load(name)
        # a closed chain solves its loop closure in every FK (~25 ms a solve): fewer targets
        n = CLOSED_FORM_TARGETS if robot.is_closed_chain else TARGETS
        Q = robot.lower + rng.random((n, robot.nq)) * (robot.upper - robot.lower)
        Ts = robot.fk_batch(Q)
        solver = solver_for(robot)
        task = solver.task if solver is not None else _task_of(robot)
        progress(f"inverse kinematics: {name} ({k}/{len(names)})")
        # untimed: load the engine the timed batch runs (numba from IK_WARM_MIN targets
        # when its cache is warm; numpy, which needs no compilation, otherwise)
        if not robot.is_closed_chain:  # a closed chain runs robot.fk: nothing to load
            robot.ik_batch(Ts[: max(jit.IK_WARM_MIN, WARM_UP)], task=task)
        start = time.perf_counter()
        result = robot.ik_batch(Ts, task=task)
        per_solve = (time.perf_counter() - start) / n
        line = (
            f"  {name:<20} task {task:<11} numerical {100 * result.success.mean():6.2f}%"
            + (f" of {n}" if n != TARGETS else "")
            + f" {per_solve * 1e3:7.3f} ms/solve"
        )
        if solver is not None:
            rows = task_rows(task)
            revolute = np.isin(np.arange(robot.nq), _revolute_columns(robot))
            counts, distinct, found, worst = [], [], 0, 0.0
            for q, T in zip(Q[:CLOSED_FORM_TARGETS], Ts[:CLOSED_FORM_TARGETS], strict=True):
                sols = robot.ik_all(T, task=task)  # configurations: one per 2 pi class
                counts.append(len(ik_all(robot, T, task=task, copies=True)))
                distinct.append(len(sols))
                if len(sols):
                    S = np.array(sols)
                    found += bool((_gaps(S, q, revolute) < SAME).any())
                    poses = robot.fk_batch(S)
                    e = task_error_from_poses(poses, np.broadcast_to(T, poses.shape))[:, rows]
                    worst = max(worst, float(np.abs(e).max()))
            copies = ""
            if np.mean(counts) > np.mean(distinct):
                copies = f" ({np.mean(counts):.2f} with their 2 pi copies in the limits)"
            line += (
                f"; closed form ({solver.structure}): {np.mean(distinct):.2f} solutions/target"
                + copies
                + f", own q found {100 * found / CLOSED_FORM_TARGETS:.0f}%"
                + f", max FK error {worst:.1e}"
            )
        lines.append(line)
    return "\n".join(lines)


def _task_of(robot) -> str:
    """The natural task of an arm without a closed form: its full pose if it has 6+ joints."""
    if robot.nq >= 6:
        return "pose"
    return "planar_pose" if robot.is_closed_chain else "position"


def _gaps(A: np.ndarray, b: np.ndarray, revolute: np.ndarray) -> np.ndarray:
    """Largest joint difference (...,) of A (..., nq) from b, revolute angles modulo 2 pi."""
    d = A - b
    d = np.where(revolute, (d + np.pi) % (2 * np.pi) - np.pi, d)
    return np.abs(d).max(axis=-1)


def _revolute_columns(robot) -> list[int]:
    table = robot.table
    return [k for k, i in enumerate(table.active_rows) if table.rows[i - 1].joint == "revolute"]
