"""A necessary reach test from forward kinematics on a joint grid: no IK for far targets.

A numerical IK spends its whole budget (every restart) on a target it cannot
reach; a closed chain, whose every evaluation solves its loops, takes about a
second per such target. Most unreachable targets of a reachability map are
far from the workspace, and a bound says so without IK.

A grid of k nodes per joint over the joint box (spacing h_i; the ``grid``
samples of :mod:`robokin.analysis.sampling`) has a node g within h_i / 2 of
any q of the box on every axis, so the tool origin p(q) satisfies

    |p(q) - p(g)| <= sum_i M_i h_i / 2,   M_i = max over the box of |dp / dq_i|,

the task's position coordinates only (x, y for a planar task). M_i is the
largest finite difference |p(g + h_i e_i) - p(g)| / h_i of the grid, times
``SAFETY``: a difference quotient under-estimates M_i only by the change of
dp/dq_i within one step, a small fraction of it on a grid this fine. A target
farther than ``radius = SAFETY sum_i M_i h_i / 2 + TOL`` from the tool origin
of every node is out of reach in every orientation (TOL: the IK's success
tolerance, 1e-6 m, so no target the IK would count is turned away).

The bound is built only where it is tight: a numerical IK, at most
``MAX_JOINTS`` joints (k >= 16 nodes per joint for ``NODES`` nodes), every
node assembled (a closed chain whose loop cannot close somewhere in its box
gets no bound), finite differences.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robokin.analysis.ik_oracle import TOL
from robokin.analysis.sampling import joint_samples
from robokin.analysis.workspace import tool_positions
from robokin.errors import RobokinError
from robokin.kinematics.task import task_rows

NODES = 2**16  # grid nodes (k = 256 per joint for 2 joints, 40 for 3, 16 for 4)
MAX_JOINTS = 4
SAFETY = 2.0


@dataclass
class ReachBound:
    """Targets provably out of reach of the tool origin (a necessary reach test).

    Attributes:
        points: (k^n, d) tool origins of the grid nodes, on the task's position axes.
        axes: The position axes tested (indices into x, y, z).
        radius: [m] no target farther than this from every point is reachable.
    """

    points: np.ndarray
    axes: np.ndarray
    radius: float

    def __post_init__(self):
        from scipy.spatial import cKDTree

        self._tree = cKDTree(self.points)

    def admits(self, P: np.ndarray) -> np.ndarray:
        """(n,) bool: position P[i] (3,) may be reachable (False: provably not)."""
        P = np.asarray(P, float).reshape(-1, 3)[:, self.axes]
        d, _ = self._tree.query(P, k=1, distance_upper_bound=self.radius)
        return np.isfinite(d)


def reach_bound(robot, task: str, nodes: int = NODES) -> ReachBound | None:
    """The :class:`ReachBound` of ``robot``'s tool0 for ``task``, or None (no tight bound).

    Args:
        robot: The robot (finite joint limits).
        task: The IK task (``pose``, ``position``, ``planar``, ``planar_pose``).
        nodes: Grid nodes (about; k = round(nodes ** (1 / nq)) per joint).
    """
    n = robot.nq
    axes = np.array([r for r in task_rows(task) if r < 3], dtype=int)
    if not 1 <= n <= MAX_JOINTS or len(axes) == 0:
        return None
    try:
        Q = joint_samples(robot, nodes, "grid")
        P = tool_positions(robot, Q)[:, axes]
    except RobokinError:  # infinite limits, or a node where the loop cannot close
        return None
    k = round(len(Q) ** (1.0 / n))
    if k < 16 or k**n != len(Q) or not np.all(np.isfinite(P)):
        return None
    h = (np.asarray(robot.upper, float) - np.asarray(robot.lower, float)) / (k - 1)
    grid = P.reshape((k,) * n + (len(axes),))
    slope = np.zeros(n)
    for i in range(n):
        if h[i] > 0:
            step = np.linalg.norm(np.diff(grid, axis=i), axis=-1)
            slope[i] = float(step.max()) / h[i]
    radius = SAFETY * float(np.sum(slope * h)) / 2.0 + TOL
    if not np.isfinite(radius):
        return None
    return ReachBound(P, axes, radius)


__all__ = ["MAX_JOINTS", "NODES", "SAFETY", "ReachBound", "reach_bound"]
