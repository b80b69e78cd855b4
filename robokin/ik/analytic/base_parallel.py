"""Axes 1, 2, 3 parallel (direction n) and axes 5, 6 meeting: a planar 3R carrying a 3R wrist.

T M^-1 = e1 ... e6, and R_d = R_T R_M^T = Rot(n, theta) R4 R5 R6 with theta
= s1 q1 + s2 q2 + s3 q3 (s_i = w_i . n = +-1). Then:

1. the point P0 where axes 5, 6 meet is not moved by joints 5, 6, so
   P_t = T M^-1 P0 = e1 e2 e3 e4 P0, and joints 1-3 keep its height along n:
   n . (e4(q4) P0 - p1) = n . (P_t - p1), a cosine equation: two q4;
2. Rot(n, theta) keeps n: R5 R6 (R_d^T n) = R4^T n, subproblem 2 for the
   pair 5, 6 (two rotations taking one direction to another): two (q5, q6);
3. Rot(n, theta) = R_d R6^T R5^T R4^T: theta by subproblem 1;
4. a point Q0 on axis 4 is moved by e1 e2 e3 only: e1 e2 (p3) = Q_t -
   Rot(n, theta)(Q0 - p3) with Q_t = T M^-1 e6^-1 e5^-1 Q0, the planar pair
   1, 2 (cosine law: elbow up and down), and q3 the rest of theta.

2 x 2 x 2 = 8 branches.
"""

from __future__ import annotations

import numpy as np

from robokin.ik.analytic.base import AnalyticSolver, Unsolvable
from robokin.ik.analytic.chain import (
    AxisLines,
    parallel,
    perpendicular_unit,
    rotate,
)
from robokin.ik.analytic.planar import TwoParallel
from robokin.ik.analytic.subproblems import angle_to, solve_cos_sin
from robokin.ik.analytic.ur import point_of_axes_5_6


def rotation_pair(wa, wb, v, u):
    """Subproblem 2: every (qa, qb) with Ra(qa) Rb(qb) v = u (unit directions v, u (..., 3)).

    Returns (qa (..., 2), qb (..., 2), ok (..., 2)): z = Rb v = Ra^T u has z . wb = v . wb,
    z . wa = u . wa and |z| = 1 (two z, mirror images through the plane of wa, wb).
    """
    c = float(wa @ wb)
    cross = np.cross(wa, wb)
    x, y = u @ wa, v @ wb
    a = (x - c * y) / (1 - c * c)
    b = (y - c * x) / (1 - c * c)
    g2 = (1.0 - a * a - b * b - 2 * a * b * c) / (cross @ cross)
    ok = g2 >= -1e-12
    g = np.sqrt(np.maximum(g2, 0.0))
    z = (
        a[..., None, None] * wa
        + b[..., None, None] * wb
        + np.stack([g, -g], axis=-1)[..., None] * cross
    )
    qb, _ = angle_to(wb, np.broadcast_to(v[..., None, :], z.shape), z)
    qa, _ = angle_to(wa, z, np.broadcast_to(u[..., None, :], z.shape))
    return qa, qb, np.broadcast_to(ok[..., None], qa.shape)


class BaseParallel(AnalyticSolver):
    """A 6R arm with axes 1-3 parallel and axes 5, 6 meeting, task ``pose`` (8 branches)."""

    structure = "base_parallel"
    task = "pose"
    branches = 8

    def __init__(self, name, chain: AxisLines):
        super().__init__(name, chain)
        w, p = chain.w, chain.p
        self.n0 = w[0]
        if parallel(w[3], self.n0):
            raise Unsolvable("axis 4 is parallel to axes 1-3")
        self.P0 = point_of_axes_5_6(chain)
        self.s = w[:3] @ self.n0
        self.e = perpendicular_unit(self.n0)
        self.pair = TwoParallel(chain, 0, 1, p[2], self.ref)
        # height of e4(q4) P0 along n: A cos q4 + B sin q4 + K
        r = self.P0 - p[3]
        n, w4 = self.n0, w[3]
        self.A = float(n @ (r - w4 * (w4 @ r)))
        self.B = float(n @ np.cross(w4, r))
        self.K = float(n @ (p[3] - p[0]) + (n @ w4) * (w4 @ r))
        if np.hypot(self.A, self.B) < 1e-9:
            raise Unsolvable("joint 4 does not change the height of the wrist point")

    def _candidates(self, Ts):
        chain, n, w, p = self.chain, self.n0, self.chain.w, self.chain.p
        N = Ts.shape[0]
        TM = Ts @ np.linalg.inv(chain.M)
        Rd, td = TM[:, :3, :3], TM[:, :3, 3]
        # 1. q4 from the wrist point's height
        Pt = Rd @ self.P0 + td
        q4, ok4, _ = solve_cos_sin(self.A, self.B, (Pt - p[0]) @ n - self.K)  # (N, 2)
        # 2. (q5, q6): R5 R6 (Rd^T n) = R4^T n
        v = np.broadcast_to((n @ Rd)[:, None, :], q4.shape + (3,))  # Rd^T n
        u = rotate(w[3], np.broadcast_to(n, q4.shape + (3,)), np.cos(q4), -np.sin(q4))
        q5, q6, ok56 = rotation_pair(w[4], w[5], v, u)  # (N, 2, 2)
        q4 = np.broadcast_to(q4[..., None], q5.shape)
        ok = ok4[..., None] & ok56
        # 3. theta: Rot(n, theta) e = Rd R6^T R5^T R4^T e
        e = np.broadcast_to(self.e, q5.shape + (3,))
        f = rotate(w[3], e, np.cos(q4), -np.sin(q4))
        f = rotate(w[4], f, np.cos(q5), -np.sin(q5))
        f = rotate(w[5], f, np.cos(q6), -np.sin(q6))
        f = np.einsum("nij,nabj->nabi", Rd, f)
        theta, _ = angle_to(n, e, f)
        # 4. the planar pair 1, 2 places p3
        Q0 = p[3]
        Qb = chain.move(5, -q6, chain.move(4, -q5, np.broadcast_to(Q0, q5.shape + (3,))))
        Qt = np.einsum("nij,nabj->nabi", Rd, Qb) + td[:, None, None, :]
        X = Qt - rotate(n, np.broadcast_to(Q0 - p[2], Qt.shape), np.cos(theta), np.sin(theta))
        Q12, ok12 = self.pair.solve(X)  # (N, 2, 2, 2, 2)
        s1, s2, s3 = self.s
        q1, q2 = Q12[..., 0], Q12[..., 1]
        q3 = s3 * (theta[..., None] - s1 * q1 - s2 * q2)
        shape = ok12.shape
        Q = np.stack(
            [q1, q2, q3] + [np.broadcast_to(v[..., None], shape) for v in (q4, q5, q6)],
            axis=-1,
        )
        return Q.reshape(N, -1, 6), (ok[..., None] & ok12).reshape(N, -1)
