"""The inverse-kinematics part of ``robokin demo``: every catalog arm, both solvers."""

from __future__ import annotations

import time

import numpy as np

TARGETS = 200  # random reachable targets per arm
SAME = 1e-6  # [rad, m] largest joint difference of one configuration


def demo_section(out_dir, progress=None) -> str:
    """Solve random reachable targets of every catalog arm, numerically and in closed form.

    Targets are the FK of random q inside the limits (seeded). For each arm:
    the numerical batch solver's success rate and mean time per solve, and,
    where the table has a closed form, the structure found, the mean number of
    solutions per target, whether the generating q is among them, and the
    largest FK error of any returned solution (checked with ``robot.fk``).

    Args:
        out_dir: Unused (the section writes no file).
        progress: ``progress(message)`` before each arm (default: nothing).

    Returns:
        A short multi-line summary, one line per arm.
    """
    import robokin
    from robokin import catalog, jit
    from robokin.analysis.redundancy import task_rows
    from robokin.ik.analytic import solver_for

    lines = [f"inverse kinematics: {TARGETS} random reachable targets per arm (FK of q in limits)"]
    rng = np.random.default_rng(0)
    progress = progress or (lambda message: None)
    names = catalog.names()
    for k, name in enumerate(names, 1):
        robot = robokin.load(name)
        Q = robot.lower + rng.random((TARGETS, robot.nq)) * (robot.upper - robot.lower)
        Ts = robot.fk_batch(Q)
        solver = solver_for(robot.table) if not robot.is_closed_chain else None
        task = solver.task if solver is not None else _task_of(robot)
        progress(f"inverse kinematics: {name} ({k}/{len(names)})")
        # untimed: load the engine the timed batch runs (numba from IK_WARM_MIN targets
        # when its cache is warm; numpy, which needs no compilation, otherwise)
        if not robot.is_closed_chain:  # a closed chain runs robot.fk: nothing to load
            robot.ik_batch(Ts[: jit.IK_WARM_MIN], task=task)
        start = time.perf_counter()
        result = robot.ik_batch(Ts, task=task)
        per_solve = (time.perf_counter() - start) / TARGETS
        line = (
            f"  {name:<20} task {task:<11} numerical {100 * result.success.mean():6.2f}%"
            f" {per_solve * 1e3:7.3f} ms/solve"
        )
        if solver is not None:
            rows = task_rows(task)
            revolute = np.isin(np.arange(robot.nq), _revolute_columns(robot))
            counts, distinct, found, worst = [], [], 0, 0.0
            for q, T in zip(Q, Ts, strict=True):
                sols = np.reshape(robot.ik_all(T, task=task), (-1, robot.nq))
                counts.append(len(sols))
                distinct.append(_distinct(sols, revolute))
                found += bool(len(sols)) and bool((_gaps(sols, q, revolute) < SAME).any())
                if len(sols):
                    e = _task_errors(robot.fk_batch(sols), T)[:, rows]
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


def _task_errors(Ts: np.ndarray, T_target: np.ndarray) -> np.ndarray:
    """[p - p*; log3(R R*^T)] (N, 6) of poses Ts (N, 4, 4) [m, rad]."""
    from robokin.spatial import log3

    R = Ts[:, :3, :3] @ T_target[:3, :3].T
    return np.concatenate([Ts[:, :3, 3] - T_target[:3, 3], log3(R)], axis=1)


def _gaps(A: np.ndarray, b: np.ndarray, revolute: np.ndarray) -> np.ndarray:
    """Largest joint difference (..., ) of A (..., nq) from b, revolute angles modulo 2 pi."""
    d = A - b
    d = np.where(revolute, (d + np.pi) % (2 * np.pi) - np.pi, d)
    return np.abs(d).max(axis=-1)


def _distinct(S: np.ndarray, revolute: np.ndarray) -> int:
    """Configurations among solutions S (n, nq): the 2 pi copies of an angle counted once.

    Greedy in S's order: a solution is new unless within SAME of one kept before.
    Exact copies (equal to 1e-9 once the angles are wrapped) are dropped first, so
    the pairwise gaps are taken over a handful of rows, not over every 2 pi copy.
    """
    wrapped = np.where(revolute, (S + np.pi) % (2 * np.pi) - np.pi, S)
    _, first = np.unique(np.round(wrapped / 1e-9), axis=0, return_index=True)
    S = S[np.sort(first)]
    same = _gaps(S[:, None, :], S[None, :, :], revolute) < SAME
    kept: list[int] = []
    for i in range(len(S)):
        if not same[i, kept].any():
            kept.append(i)
    return len(kept)


def _revolute_columns(robot) -> list[int]:
    table = robot.table
    return [k for k, i in enumerate(table.active_rows) if table.rows[i - 1].joint == "revolute"]
