"""Planar arms: 2R (task x, y) and 3R (task x, y, phi), all axes parallel.

The plane is normal to the joint axes (base_link's xy plane for the notes'
arms); the task's coordinates are the tool0 origin's components in it, and
for 3R the tool's angle about the normal. The target's other components are
ignored: the out-of-plane coordinate is fixed by the arm.

Two parallel joints a, b moving a point P0 to P: the distance from axis a
gives the cosine law in q_b (elbow up and down), then q_a by subproblem 1.
For 3R the tool angle fixes q1 + q2 + q3 and the point on axis 3 is placed by
joints 1, 2.
"""

from __future__ import annotations

import numpy as np

from robokin.ik.analytic.base import AnalyticSolver, Unsolvable
from robokin.ik.analytic.chain import AxisLines, perpendicular_unit, rotate
from robokin.ik.analytic.subproblems import angle_to, solve_cos_sin


class TwoParallel:
    """Every (q_a, q_b) of two parallel revolute joints placing a point in their plane.

    Args:
        chain: The arm.
        a: Index of the first joint (nearer the base).
        b: Index of the second joint.
        point: (3,) the point at q = 0, moved by b then a [m].
        ref: Representatives of free joints (a continuum).

    """

    def __init__(self, chain: AxisLines, a: int, b: int, point: np.ndarray, ref: np.ndarray):
        self.chain, self.a, self.b, self.ref = chain, a, b, ref
        n = chain.w[a]
        self.n = n
        self.sb = float(chain.w[b] @ n)
        self.e1 = perpendicular_unit(n)
        self.e2 = np.cross(n, self.e1)
        self.P0 = np.asarray(point, dtype=float)
        A = self._c(chain.p[b] - chain.p[a])
        B = self._c(self.P0 - chain.p[b])
        if abs(A) < 1e-9 or abs(B) < 1e-9:
            raise Unsolvable("a link of the planar pair has no length")
        self.A2B2 = abs(A) ** 2 + abs(B) ** 2
        self.AB = np.conj(A) * B

    def _c(self, v):
        return v @ self.e1 + 1j * (v @ self.e2)

    def solve(self, P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(Q (..., 2, 2) as (q_a, q_b), ok (..., 2)) for targets P (..., 3)."""
        chain = self.chain
        X = P - chain.p[self.a]
        X2 = np.abs(self._c(X)) ** 2
        phi, ok, _ = solve_cos_sin(self.AB.real, -self.AB.imag, 0.5 * (X2 - self.A2B2))
        qb = self.sb * phi
        moved = chain.move(self.b, qb, self.P0)
        qa, free = angle_to(self.n, moved - chain.p[self.a], X[..., None, :])
        qa = np.where(free, self.ref[self.a], qa)
        return np.stack([qa, qb], axis=-1), ok


class Planar(AnalyticSolver):
    """Planar 2R (task ``planar``) or 3R (task ``planar_pose``)."""

    def __init__(self, name, chain):
        super().__init__(name, chain)
        n = chain.n
        self.structure = f"planar_{n}r"
        self.task = "planar" if n == 2 else "planar_pose"
        self.branches = 2
        self.m0 = chain.M[:3, 3]
        self.e = perpendicular_unit(self.normal)
        point = self.m0 if n == 2 else chain.p[2]
        self.pair = TwoParallel(chain, 0, 1, point, self.ref)
        self.signs = chain.w @ self.normal

    def _candidates(self, Ts):
        n, chain = self.normal, self.chain
        P = Ts[:, :3, 3]
        P = P - np.multiply.outer((P - self.m0) @ n, n)  # in the arm's plane
        if chain.n == 2:
            return self.pair.solve(P)
        Rd = Ts[:, :3, :3] @ chain.M[:3, :3].T
        phi, _ = angle_to(n, self.e, Rd @ self.e)
        c, s = np.cos(phi), np.sin(phi)
        P3 = P + rotate(n, np.broadcast_to(chain.p[2] - self.m0, P.shape), c, s)
        Q12, ok = self.pair.solve(P3)
        s1, s2, s3 = self.signs
        q3 = s3 * (phi[:, None] - s1 * Q12[..., 0] - s2 * Q12[..., 1])
        return np.concatenate([Q12, q3[..., None]], axis=-1), ok
