"""Axes 2, 3, 4 parallel (direction n), axis 1 not, axes 5 and 6 skew: all 16 solutions.

With T M^-1 = e1 ... e6 and e234 = e2 e3 e4 (a planar motion normal to n,
which keeps every point's height n . x and turns directions about n):

1. Axis 5's point p5 is fixed by e5, so e234 p5 = e1^-1 T M^-1 e6^-1 p5 and
   its height along n is kept: (R1 n) . (y(q6) - p1) = n . (p5 - p1) with
   y(q6) = T M^-1 e6^-1 p5.
2. R234 keeps n, so R5^T n = R6 R_d^T R1 n, and a rotation about w5 keeps the
   w5-component: (R_d R6^T w5) . (R1 n) = w5 . n.

Both are A_k cos q1 + B_k sin q1 = C_k with A_k, B_k, C_k trigonometric
polynomials of degree 1 in q6. Solving the pair for (cos q1, sin q1) and
imposing cos^2 + sin^2 = 1 gives (B1 C2 - B2 C1)^2 + (A1 C2 - A2 C1)^2 =
(A1 B2 - A2 B1)^2, a trigonometric polynomial of degree 4 in q6: at most 8
real roots. Its coefficients come from 16 samples by an FFT (exact for
degree 4), its roots from the eigenvalues of the degree-8 companion matrix
in z = e^{i q6} (those within ROOT_TOL of the unit circle), polished by
Newton's method on the polynomial. EAIK and IK-Geo search q6 on a grid
instead; the polynomial finds every root, a double root included, with no
grid to step over.

Then q1 from the pair, q5 by subproblem 1 (R5^T n = v), and joints 2-4 as in
the UR type (:mod:`robokin.ik.analytic.ur`, steps 4 and 5): the sum of the
parallel angles from R2 R3 R4, and the planar pair 2, 3 (two elbows) placing
a point on axis 4. 8 x 2 = 16 branches; every candidate is checked by FK.

What can be lost: a root where the pair is singular (A1 B2 = A2 B1, then
q1 is the single-equation answer nearest the polynomial's and may be wrong;
FK drops it), and a root whose companion eigenvalue lies farther than
ROOT_TOL from the unit circle (a nearly double root pair split by rounding
into a complex pair, at targets where two branches meet).
"""

from __future__ import annotations

import numpy as np

from robokin.ik.analytic.base import AnalyticSolver, Unsolvable
from robokin.ik.analytic.chain import AxisLines, parallel, perpendicular_unit, rotate
from robokin.ik.analytic.planar import TwoParallel
from robokin.ik.analytic.subproblems import angle_to

SAMPLES = 16  # q6 samples for the degree-4 trigonometric polynomial's coefficients
DEGREE = 4
ROOT_TOL = 1e-6  # | |z| - 1 | below which an eigenvalue is a real angle q6
NEWTON = 3


class ThreeParallelSkew(AnalyticSolver):
    """A 6R arm with axes 2-4 parallel, axis 1 not, and axes 5, 6 skew; task ``pose``."""

    structure = "ur_parallel_skew"
    task = "pose"
    branches = 16
    polish_from = 1e-4

    def __init__(self, name, chain: AxisLines):
        super().__init__(name, chain)
        w, p = chain.w, chain.p
        n = w[1]
        if parallel(w[0], n) or parallel(w[4], n) or parallel(w[3], w[4]):
            raise Unsolvable("axis 1, 4 or 5 is parallel to a neighbour of the parallel set")
        self.n0 = n
        self.s = w[1:4] @ n  # +-1
        self.qA = n - w[0] * (w[0] @ n)  # R1 n = (w1 . n) w1 + cos q1 qA + sin q1 qB
        self.qB = np.cross(w[0], n)
        self.delta = float(n @ (p[4] - p[0]))
        self.pair = TwoParallel(chain, 1, 2, p[3], self.ref)
        self.e = perpendicular_unit(n)
        self.grid = np.linspace(-np.pi, np.pi, SAMPLES, endpoint=False)

    def _pair_coefficients(self, TM, q6):
        """(A, B, C) (..., 2) of the two equations A cos q1 + B sin q1 = C at q6 (N, K)."""
        chain, w, n = self.chain, self.chain.w, self.n0
        c6, s6 = np.cos(q6), np.sin(q6)
        y = chain.move(5, -q6, np.broadcast_to(chain.p[4], q6.shape + (3,)))
        y = np.einsum("nij,nkj->nki", TM[:, :3, :3], y) + TM[:, None, :3, 3] - chain.p[0]
        u = np.einsum("nij,nkj->nki", TM[:, :3, :3], rotate(w[5], w[4], c6, -s6))
        wn = w[0] @ n
        A = np.stack([y @ self.qA, u @ self.qA], axis=-1)
        B = np.stack([y @ self.qB, u @ self.qB], axis=-1)
        C = np.stack([self.delta - wn * (y @ w[0]), w[4] @ n - wn * (u @ w[0])], axis=-1)
        return A, B, C

    def _residual(self, TM, q6):
        """The degree-4 polynomial at q6 (N, K), and its (cos q1, sin q1) numerators, D."""
        A, B, C = self._pair_coefficients(TM, q6)
        cn = B[..., 1] * C[..., 0] - B[..., 0] * C[..., 1]  # D cos q1
        sn = A[..., 0] * C[..., 1] - A[..., 1] * C[..., 0]  # D sin q1
        D = A[..., 0] * B[..., 1] - A[..., 1] * B[..., 0]
        return cn * cn + sn * sn - D * D, cn, sn, D

    def _q6_roots(self, TM):
        N = len(TM)
        f, *_ = self._residual(TM, np.broadcast_to(self.grid, (N, SAMPLES)))
        # samples at x_j = -pi + 2 pi j / S: f(x) = sum_k c_k e^{ikx}
        c = np.fft.fft(f, axis=-1) / SAMPLES * np.exp(-1j * np.pi * np.arange(SAMPLES))
        k = np.arange(-DEGREE, DEGREE + 1)
        coef = c[:, k % SAMPLES]  # c_{-4} ... c_4: z^4 f = sum c_k z^(k + 4)
        scale = np.abs(coef).max(axis=-1, keepdims=True)
        lead = coef[:, -1]
        tiny = np.abs(lead) < 1e-13 * scale[:, 0]
        lead = np.where(tiny, 1e-13 * scale[:, 0], lead)  # a lost degree: roots go to 0 and inf
        m = 2 * DEGREE
        comp = np.zeros((N, m, m), dtype=complex)
        comp[:, 0, :] = -coef[:, -2::-1] / lead[:, None]
        comp[:, np.arange(1, m), np.arange(m - 1)] = 1.0
        z = np.linalg.eigvals(comp)
        ok = np.abs(np.abs(z) - 1.0) < ROOT_TOL
        x = np.angle(z)
        h = 1e-7
        for _ in range(NEWTON):  # on the polynomial itself (central differences)
            fp, *_ = self._residual(TM, x + h)
            fm, *_ = self._residual(TM, x - h)
            f0, *_ = self._residual(TM, x)
            df = (fp - fm) / (2 * h)
            step = np.where(np.abs(df) > 1e-300, f0 / np.where(df == 0, 1.0, df), 0.0)
            x = x - np.clip(step, -0.05, 0.05)
        return x, ok

    def _candidates(self, Ts):
        chain, n0, w = self.chain, self.n0, self.chain.w
        TM = Ts @ np.linalg.inv(chain.M)
        Rd = TM[:, :3, :3]
        q6, ok = self._q6_roots(TM)  # (N, 8)
        _, cn, sn, D = self._residual(TM, q6)
        sgn = np.where(D < 0, -1.0, 1.0)
        q1 = np.arctan2(sgn * sn, sgn * cn)
        c1, s1 = np.cos(q1), np.sin(q1)
        n1 = rotate(w[0], n0, c1, s1)  # R1 n
        # q5: R5^T n = R6 Rd^T R1 n
        v = rotate(w[5], np.einsum("nji,nkj->nki", Rd, n1), np.cos(q6), np.sin(q6))
        phi, _ = angle_to(w[4], np.broadcast_to(n0, v.shape), v)
        q5 = -phi
        return self._joints_2_to_4(TM, q1, q5, q6, ok)

    def _joints_2_to_4(self, TM, q1, q5, q6, ok):
        """Joints 2-4 (sum about n, then the planar pair) for each (q1, q5, q6) (N, K)."""
        chain, w = self.chain, self.chain.w
        N = len(TM)
        c1, s1, c5, s5 = np.cos(q1), np.sin(q1), np.cos(q5), np.sin(q5)
        e = rotate(w[5], rotate(w[4], self.e, c5, -s5), np.cos(q6), -np.sin(q6))
        e = rotate(w[0], np.einsum("nij,nkj->nki", TM[:, :3, :3], e), c1, -s1)
        theta, _ = angle_to(self.n0, np.broadcast_to(self.e, e.shape), e)
        Qb = chain.move(5, -q6, chain.move(4, -q5, chain.p[3]))
        Qt = np.einsum("nij,nkj->nki", TM[:, :3, :3], Qb) + TM[:, None, :3, 3]
        Q23, ok23 = self.pair.solve(chain.move(0, -q1, Qt))  # (N, K, 2, 2), (N, K, 2)
        s2, s3, s4 = self.s
        q2, q3 = Q23[..., 0], Q23[..., 1]
        q4 = s4 * (theta[..., None] - s2 * q2 - s3 * q3)
        shape = ok23.shape
        q1, q5, q6 = (np.broadcast_to(v[..., None], shape) for v in (q1, q5, q6))
        Q = np.stack([q1, q2, q3, q4, q5, q6], axis=-1)
        return Q.reshape(N, -1, 6), (ok[..., None] & ok23).reshape(N, -1)
