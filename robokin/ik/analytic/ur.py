"""UR-type arms: axes 2, 3, 4 parallel (direction n), axes 5 and 6 meeting.

The closed form of Hawkins' UR solution, written for any such axis layout:

1. Joints 2-4 move in planes normal to n, so a point P on axes 5 and 6 (fixed
   by joints 5, 6) keeps its height along n above axis 1:
   (R1(q1) n) . (P_t - o1) = n . (P0 - o1): two q1 (shoulder left/right).
2. Axis 6's direction w6' = R_T R_M^T w6 keeps its n-component too:
   n . R5(q5) w6 = (R1 n) . w6': two q5 (wrist up/down).
3. R6 (R_d^T R1 n) = R5^T n gives q6 (subproblem 1); at q5 where w6 is along n
   (the wrist singularity) q6 is free and takes its representative.
4. R2 R3 R4 = R1^T R_d R6^T R5^T is a rotation about n by s2 q2 + s3 q3 + s4 q4.
5. A point on axis 4, Q_t = T M^-1 e6^-1 e5^-1 Q0 (e5^-1 first), brought back by e1^-1, is
   placed by the planar pair 2, 3 (cosine law: elbow up/down), and q4 is
   the rest of the sum. 2 x 2 x 2 = 8 branches.
"""

from __future__ import annotations

import numpy as np

from robokin.ik.analytic.base import AnalyticSolver, Unsolvable
from robokin.ik.analytic.chain import (
    AxisLines,
    closest_points,
    parallel,
    perpendicular_unit,
    rotate,
)
from robokin.ik.analytic.planar import TwoParallel
from robokin.ik.analytic.subproblems import angle_to, solve_cos_sin


def point_of_axes_5_6(chain: AxisLines) -> np.ndarray:
    """The point where axes 5 and 6 meet [m].

    Raises:
        Unsolvable: They are parallel or do not meet.
    """
    w, p = chain.w, chain.p
    if parallel(w[4], w[5]):
        raise Unsolvable("axes 5 and 6 are parallel")
    a5, a6 = closest_points(p[4], w[4], p[5], w[5])
    if np.linalg.norm(a5 - a6) > 1e-9:
        raise Unsolvable("axes 5 and 6 do not meet")
    return a5


class ThreeParallel(AnalyticSolver):
    """A 6R arm with three consecutive parallel axes 2-4 (UR3/5/10...), task ``pose``."""

    structure = "ur_parallel"
    task = "pose"
    branches = 8

    def __init__(self, name, chain: AxisLines):
        super().__init__(name, chain)
        w, p = chain.w, chain.p
        if parallel(w[3], w[4]):
            raise Unsolvable("axes 4 and 5 are parallel")
        a5 = point_of_axes_5_6(chain)
        self.n0 = w[1]
        self.s = w[1:4] @ self.n0  # +-1
        self.P0 = a5
        self.delta = float(self.n0 @ (self.P0 - p[0]))
        self.pair = TwoParallel(chain, 1, 2, p[3], self.ref)
        self.e = perpendicular_unit(self.n0)
        w1, n0 = w[0], self.n0
        self.q1A = n0 - w1 * (w1 @ n0)
        self.q1B = np.cross(w1, n0)
        self.k5 = np.array([n0 @ w[5] - (n0 @ w[4]) * (w[4] @ w[5]), n0 @ np.cross(w[4], w[5])])
        if np.hypot(*self.k5) < 1e-9:
            raise Unsolvable("joint 5 does not tilt axis 6 out of the parallel planes")
        k = (n0 @ w[4]) * (w[4] @ w[5])
        g5 = float(self.k5 @ self.k5 - 1.0 - k * k)  # 0 for perpendicular axes (UR)
        self.g5 = 0.0 if abs(g5) < 1e-12 else g5

    def _candidates(self, Ts):
        chain, n0, w = self.chain, self.n0, self.chain.w
        N = Ts.shape[0]
        Minv = np.linalg.inv(chain.M)
        TM = Ts @ Minv  # T M^-1 = e1 ... e6
        Rd = TM[:, :3, :3]
        # 1. q1
        P = TM[:, :3, :3] @ self.P0 + TM[:, :3, 3]
        x = P - chain.p[0]
        w1n = w[0] @ n0
        q1, ok1, _ = solve_cos_sin(x @ self.q1A, x @ self.q1B, self.delta - w1n * (x @ w[0]))
        # 2. q5, for each q1: n(q1) = R1 n0
        c1, s1 = np.cos(q1), np.sin(q1)
        n1 = rotate(w[0], n0, c1, s1)  # (N, 2, 3)
        w6t = Rd @ w[5]  # (N, 3)
        a = np.sum(n1 * w6t[:, None, :], axis=-1)
        k = (n0 @ w[4]) * (w[4] @ w[5])
        # h^2 - (a - k)^2 with 1 - a^2 = |n1 x w6t|^2: the sine of q5 keeps its digits
        # near q5 = 0 or pi, where the cosine a is 1 - q5^2 / 2
        s2 = np.sum(np.cross(n1, w6t[:, None, :]) ** 2, axis=-1)
        disc = self.g5 + s2 + 2.0 * a * k
        h = np.hypot(*self.k5)
        half = np.arctan2(np.sqrt(np.maximum(disc, 0.0)), a - k)
        base = np.arctan2(self.k5[1], self.k5[0])
        q5 = np.stack([base + half, base - half], axis=-1)  # (N, 2, 2)
        ok5 = np.broadcast_to((disc >= -1e-12 * h * h)[..., None], q5.shape)
        ok = ok1[..., None] & ok5
        c5, s5 = np.cos(q5), np.sin(q5)
        # 3. q6: R6 (Rd^T n1) = R5^T n0
        u = np.einsum("nji,naj->nai", Rd, n1)[:, :, None, :]
        v = rotate(w[4], n0, c5, -s5)
        q6, free6 = angle_to(w[5], np.broadcast_to(u, v.shape), v)
        q6 = np.where(free6, self.ref[5], q6)
        # 4. the sum about n0: R2 R3 R4 e = R1^T Rd R6^T R5^T e
        e = rotate(w[5], rotate(w[4], self.e, c5, -s5), np.cos(q6), -np.sin(q6))
        e = rotate(w[0], np.einsum("nij,nabj->nabi", Rd, e), c1[..., None], -s1[..., None])
        theta, _ = angle_to(n0, np.broadcast_to(self.e, e.shape), e)
        q1 = np.broadcast_to(q1[..., None], q5.shape)
        # 5. the planar pair 2, 3 places a point on axis 4
        Q0 = chain.p[3]
        Qb = chain.move(5, -q6, chain.move(4, -q5, Q0))
        Qt = np.einsum("nij,nabj->nabi", TM[:, :3, :3], Qb) + TM[:, None, None, :3, 3]
        Qt = chain.move(0, -q1, Qt)
        Q23, ok23 = self.pair.solve(Qt)  # (N, 2, 2, 2, 2)
        s2, s3, s4 = self.s
        shape = ok23.shape
        q2, q3 = Q23[..., 0], Q23[..., 1]
        q4 = s4 * (theta[..., None] - s2 * q2 - s3 * q3)
        Q = np.stack(
            [
                np.broadcast_to(q1[..., None], shape),
                q2,
                q3,
                q4,
                np.broadcast_to(q5[..., None], shape),
                np.broadcast_to(q6[..., None], shape),
            ],
            axis=-1,
        )
        return Q.reshape(N, -1, 6), (ok[..., None] & ok23).reshape(N, -1)
