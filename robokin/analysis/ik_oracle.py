"""Reachability of target poses by the inverse-kinematics solvers (an "oracle").

``IKOracle(robot, task).reachable(Ts, rng)`` says, for each target (N, 4, 4)
of tool0 in base_link, whether some configuration *inside the joint limits*
puts tool0 there on the task's coordinates. Engines, chosen by name:

- ``analytic``: the closed form (``robokin.ik.analytic.solver_for``) when the
  arm has one for this task; every branch it returns is wrapped into the limits
  (revolute joints, by multiples of 2 pi) and re-checked with forward
  kinematics, so a solver slip cannot count as a reachable target.
- ``numerical``: :func:`robokin.ik.ik_batch` from mid-limits (with its own
  seeded restarts), then one attempt from each of ``restarts - 1`` seeded
  random configurations for the targets still unsolved; success is the
  solver's (inside the limits, within 1e-6 m / 1e-6 rad). The solver's
  restart draws depend on the target alone (:mod:`robokin.ik.restarts`), not
  on its first start, so after the first call they would only repeat attempts
  that already failed: the later calls run no restarts (``restarts=0``), which
  answers the same. A numerical failure can be a missed solution, so this
  engine can only under-count.
- ``auto`` (default): ``analytic`` if available, else ``numerical``.

Tasks: ``pose`` (all six coordinates), ``position`` (x, y, z), ``planar``
(x, y) and ``planar_pose`` (x, y and the rotation about z), as in the contract.
"""

from __future__ import annotations

import numpy as np

from robokin.errors import IKUnavailable, RobokinError  # noqa: F401 (re-exported)
from robokin.kinematics.task import task_error_from_poses, task_rows
from robokin.kinematics.tree import PRISMATIC
from robokin.registry import Registry

TASKS: tuple[str, ...] = ("pose", "position", "planar", "planar_pose")
TOL = 1e-6


def revolute_mask(robot) -> np.ndarray:
    """(nq,) True where q_i is an angle (a revolute joint; wraps by 2 pi)."""
    table = robot.table
    if table is not None:
        return np.array([table.rows[i - 1].joint == "revolute" for i in table.active_rows])
    mask = np.zeros(robot.nq, bool)
    if robot.is_closed_chain:
        return mask
    try:  # a foreign URDF: the joint kinds of its tool's chain
        chain = robot.chain()
    except RobokinError:  # a joint batch FK cannot evaluate: nothing wraps
        return mask
    mask[chain.column[chain.kind != PRISMATIC]] = True
    return mask


def wrap_into_limits(Q: np.ndarray, lower, upper, revolute, tol: float = 1e-9):
    """(inside (...,), Q wrapped): revolute angles shifted by 2 pi k towards [lower, upper]."""
    Q = np.array(Q, float)
    lower, upper = np.asarray(lower, float), np.asarray(upper, float)
    if np.any(revolute):
        r = np.asarray(revolute, bool)
        shifted = lower[r] + np.mod(Q[..., r] - lower[r] + tol, 2 * np.pi) - tol
        Q[..., r] = shifted
    inside = np.all((Q >= lower - tol) & (Q <= upper + tol), axis=-1) & np.all(
        np.isfinite(Q), axis=-1
    )
    return inside, Q


def task_errors(T: np.ndarray, Ts: np.ndarray, task: str) -> tuple[np.ndarray, np.ndarray]:
    """(position error [m], orientation error [rad]) of poses T against targets Ts.

    The norms of the task's position rows and of its angular rows of the task
    error :func:`robokin.kinematics.task.task_error_from_poses` (``position``
    ignores rotation, ``planar`` uses x, y, ``planar_pose`` x, y and wz).
    """
    e = task_error_from_poses(np.asarray(T, float), np.asarray(Ts, float))
    rows = task_rows(task)
    linear, angular = [r for r in rows if r < 3], [r for r in rows if r >= 3]
    return np.linalg.norm(e[:, linear], axis=1), np.linalg.norm(e[:, angular], axis=1)


def _analytic_solver(robot, task: str):
    """The closed-form solver for ``task`` or None (no closed form for this robot and task).

    A robot from a DH table is read through its table, a foreign URDF through
    its kinematic model (:func:`robokin.ik.analytic.solver_for`).
    """
    from robokin.ik.analytic import solver_for

    solver = solver_for(robot.table if robot.table is not None else robot)
    return solver if solver is not None and solver.task == task else None


def reach_analytic(oracle: IKOracle, Ts: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Every closed-form branch wrapped into the limits and re-checked with FK."""
    Q, valid = oracle.solver.solve_batch(Ts)
    oracle.queries += len(Ts)
    Q, valid = np.asarray(Q, float), np.asarray(valid, bool)
    n, s, nq = Q.shape
    robot = oracle.robot
    inside, Qw = wrap_into_limits(Q, robot.lower, robot.upper, oracle.revolute)
    cand = valid & inside
    ok = np.zeros((n, s), bool)
    idx = np.argwhere(cand)
    if len(idx):
        T = robot.fk_batch(Qw[idx[:, 0], idx[:, 1]])
        pe, oe = task_errors(T, Ts[idx[:, 0]], oracle.task)
        ok[idx[:, 0], idx[:, 1]] = (pe <= TOL) & (oe <= TOL)
    return ok.any(axis=1)


def reach_numerical(oracle: IKOracle, Ts: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """The numerical IK from mid-limits, then from seeded random starts for the unsolved."""
    from robokin.ik.solve import ik_batch

    robot = oracle.robot
    lo, hi = np.asarray(robot.lower, float), np.asarray(robot.upper, float)
    ok = np.zeros(len(Ts), bool)
    for k in range(oracle.restarts):
        todo = np.flatnonzero(~ok)
        if len(todo) == 0:
            break
        if k == 0:  # from mid-limits, then the solver's own restarts
            res = ik_batch(robot, Ts[todo], task=oracle.task)
        else:  # those restarts failed already: one attempt from the random start
            q0 = lo + rng.random((len(todo), len(lo))) * (hi - lo)
            res = ik_batch(robot, Ts[todo], q0=q0, task=oracle.task, restarts=0)
        oracle.queries += len(todo)
        oracle.iterations += int(np.sum(res.iterations))
        ok[todo] = np.asarray(res.success, bool)
    return ok


#: Relative cost of one target, in closed-form queries (~5 us each): a numerical
#: start on the chain arrays costs ~100 of them (0.1-5 ms), and a closed chain's
#: evaluation, which solves its loops for every configuration (~0.5 ms against
#: ~5 us), ~100 times more again (measured on the parallelogram arm: 5-50 ms for
#: a reachable target, ~1 s for an unreachable one).
NUMERICAL_COST = 100.0
CLOSED_CHAIN_COST = 100.0


def query_cost(kind: str, restarts: int, closed_chain: bool = False) -> float:
    """Cost of one target of an oracle (engine ``kind``), in closed-form queries."""
    if kind == "analytic":
        return 1.0
    return NUMERICAL_COST * max(1, int(restarts)) * (CLOSED_CHAIN_COST if closed_chain else 1.0)


def _auto(solver=None) -> str:
    return "analytic" if solver is not None else "numerical"


#: The oracle's engines: ``engine(oracle, Ts, rng) -> (N,) bool``.
ORACLE_ENGINES: Registry = Registry("IK engine", auto=_auto)
ORACLE_ENGINES.register("analytic", reach_analytic)
ORACLE_ENGINES.register("numerical", reach_numerical)
ENGINES: tuple[str, ...] = ORACLE_ENGINES.names()


class IKOracle:
    """Reachable-or-not for batches of targets, from the IK solvers.

    Args:
        robot: The robot (tool0 is the solved frame).
        task: One of :data:`TASKS`.
        engine: One of :data:`ENGINES`.
        restarts: Numerical engine: IK starts per target (mid-limits + random).

    Attributes:
        kind: ``analytic`` or ``numerical`` (the engine actually used).
        queries: IK queries answered so far (targets x starts tried).
        iterations: Numerical engine: solver iterations spent so far.
        cost: Relative cost of one target (:func:`query_cost`), for chunk sizes.

    Raises:
        IKUnavailable: An unknown task, or ``analytic`` without a closed form.
        ChoiceError: An unknown engine (the message lists the valid ones).
    """

    def __init__(self, robot, task: str = "pose", engine: str = "auto", restarts: int = 4):
        if task not in TASKS:
            raise IKUnavailable(f"unknown task {task!r}; valid: {', '.join(TASKS)}")
        self.robot, self.task, self.restarts = robot, task, max(1, int(restarts))
        self.queries = self.iterations = 0
        ORACLE_ENGINES.check(engine, robot.source, "engine")
        self.solver = None if engine == "numerical" else _analytic_solver(robot, task)
        self.kind = ORACLE_ENGINES.resolve(engine, solver=self.solver)
        if self.kind == "analytic" and self.solver is None:
            raise IKUnavailable(
                f"no closed-form inverse kinematics for task {task!r}", source=robot.source
            )
        self._reach = ORACLE_ENGINES.get(self.kind)
        self.revolute = revolute_mask(robot)
        self.cost = query_cost(self.kind, self.restarts, robot.is_closed_chain)

    def reachable(self, Ts: np.ndarray, rng: np.random.Generator | None = None) -> np.ndarray:
        """(N,) bool: target Ts[n] (4x4, tool0 in base_link) reachable inside the limits."""
        Ts = np.asarray(Ts, float).reshape(-1, 4, 4)
        if len(Ts) == 0:
            return np.zeros(0, bool)
        return self._reach(self, Ts, rng if rng is not None else np.random.default_rng(0))


def targets(P: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Poses (n * K, 4, 4): every point P (n, 3) with every rotation R (K, 3, 3), point-major."""
    n, K = len(P), len(R)
    T = np.zeros((n, K, 4, 4))
    T[:, :, :3, :3] = R[None]
    T[:, :, :3, 3] = P[:, None, :]
    T[:, :, 3, 3] = 1.0
    return T.reshape(n * K, 4, 4)


__all__ = [
    "CLOSED_CHAIN_COST",
    "ENGINES",
    "NUMERICAL_COST",
    "ORACLE_ENGINES",
    "TASKS",
    "IKOracle",
    "IKUnavailable",
    "query_cost",
    "revolute_mask",
    "targets",
    "task_errors",
    "wrap_into_limits",
]
