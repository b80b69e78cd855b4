"""Position of a point moved by three joints R, R, R|P: Pieper's reduction.

The point P0 (the tool0 origin, or the wrist centre of a decoupled arm) is
moved by joints 1, 2, 3 to e1 e2 e3 P0 = P. Rotations about axis 1 keep two
things: the distance from a point o1 on axis 1 and the height along w1, so

    |x|^2       = |u|^2 + |w|^2 + 2 u . R2 w        (x = P - o1, u = o2 - o1)
    w1 . x      = w1 . u + w1 . R2 w                (w = e3(q3) P0 - o2)

two equations in q2, q3 only. With o1, o2 the feet of the common normal of
axes 1 and 2, u is perpendicular to both axes, and in the plane normal to w2
(complex numbers, zeta = W e^{i q2}, W the in-plane part of w) they read
Re(conj(U_k) zeta) = r_k - C_k(q3), k = 1, 2, with U_1 = u and U_2 = w1 in
that plane (always perpendicular to each other):

- axes 1, 2 intersect (U_1 = 0): the first equation is in q3 alone (cosine
  law; quadratic in d3 for a prismatic joint 3): 2 roots, then zeta lies on a
  line and a circle: 2 more (the shoulder's branches);
- axes 1, 2 parallel (U_2 = 0): the second equation is in q3 alone;
- skew axes (the general case): zeta = U^-1 (r - C(q3)) and |zeta| = |W(q3)|
  is a trigonometric polynomial of degree 2 in q3 (Pieper's quartic in
  tan(q3/2)), or a quartic in d3, solved as a companion matrix and polished.

Then q2 = arg zeta - arg W and q1 by subproblem 1. 4 branches at most.
"""

from __future__ import annotations

import numpy as np

from robokin.ik.analytic.base import Unsolvable
from robokin.ik.analytic.chain import AxisLines, closest_points, perpendicular_unit
from robokin.ik.analytic.subproblems import (
    ZERO_TOL,
    angle_to,
    fit_basis,
    poly_roots,
    solve_cos_sin,
    trig_poly_roots,
)

BRANCHES = 4


class ThreeJointPosition:
    """Every (q1, q2, q3) placing a point, for joints ``i, i+1, i+2`` of a chain.

    Args:
        chain: The arm.
        point: (3,) the point at q = 0 [m], in base_link.
        ref: (n,) representatives for joints whose value is free (a continuum).

    Raises:
        Unsolvable: Joints 1, 2 not revolute, axes 1 and 2 coincident, or the
            equation in q3 degenerate (e.g. three parallel axes).

    """

    def __init__(self, chain: AxisLines, point: np.ndarray, ref: np.ndarray):
        if chain.prismatic[0] or chain.prismatic[1]:
            raise Unsolvable("joints 1 and 2 must be revolute")
        self.chain, self.P0, self.ref = chain, np.asarray(point, dtype=float), ref
        w1, w2 = chain.w[0], chain.w[1]
        self.o1, self.o2 = closest_points(chain.p[0], w1, chain.p[1], w2)
        self.u = self.o2 - self.o1
        self.ea = perpendicular_unit(w2)
        self.eb = np.cross(w2, self.ea)
        U1 = np.array([self.u @ self.ea, self.u @ self.eb])
        U2 = np.array([w1 @ self.ea, w1 @ self.eb])
        n1, n2 = np.linalg.norm(U1), np.linalg.norm(U2)
        if n1 < 1e-9 and n2 < 1e-9:
            raise Unsolvable("axes 1 and 2 coincide")
        self.kind = "intersect" if n1 < 1e-9 else "parallel" if n2 < 1e-9 else "skew"
        self.U = np.stack([U1, U2])
        prismatic = chain.prismatic[2]
        self.prismatic = prismatic

        def C(q3):
            w = chain.move(2, q3, self.P0) - self.o2
            return self._C(w)

        if self.kind == "skew":
            Uinv = np.linalg.inv(self.U)
            self.G = Uinv.T @ Uinv
            self.Uinv = Uinv
            Cc = fit_basis(C, prismatic, 1)  # (2, 3)
            self.Cc = np.pad(Cc, ((0, 0), (0, 2)))

            def K(q3):
                w = chain.move(2, q3, self.P0) - self.o2
                c = self._C(w)
                W2 = (w @ self.ea) ** 2 + (w @ self.eb) ** 2
                return np.einsum("ki,ij,kj->k", c, self.G, c) - W2

            self.K = fit_basis(K, prismatic, 2)[0]
            scale = np.max(np.abs(self.K)) + 1e-300
            self.degree = 4 if np.max(np.abs(self.K[3:])) > 1e-9 * scale else 2
            if not prismatic and self.degree == 2:
                self.K = self.K[:3]
        else:
            j = 0 if self.kind == "intersect" else 1  # the equation free of q2
            Cj = fit_basis(lambda q3: C(q3)[:, j], prismatic, 1)[0]
            scale = np.max(np.abs(Cj)) + 1.0
            if np.max(np.abs(Cj[1:])) < 1e-9 * scale:
                raise Unsolvable("the equation in joint 3 is degenerate")
            self.j, self.Cj = j, Cj
            other = self.U[1 - j]
            self.Uhat = other / np.linalg.norm(other)
            self.Unorm = np.linalg.norm(other)

    def _C(self, w):
        w1, w2 = self.chain.w[0], self.chain.w[1]
        w2w = w @ w2
        C1 = 0.5 * np.sum(w * w, axis=-1) + (self.u @ w2) * w2w
        C2 = (w1 @ w2) * w2w
        return np.stack([C1, C2], axis=-1)

    def _q3(self, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Roots in q3, (N, m) and ok."""
        if self.kind == "skew":
            Gr = r @ self.G
            k = self.K.shape[0]
            coef = np.broadcast_to(self.K, r.shape[:-1] + (k,)).copy()
            coef[..., 0] += np.sum(Gr * r, axis=-1)
            coef -= 2.0 * (Gr @ self.Cc[:, :k])
            if self.prismatic:
                return poly_roots(coef[..., : self.degree + 1])
            if self.degree == 4:
                return trig_poly_roots(coef)
            x, ok, _ = solve_cos_sin(coef[..., 1], coef[..., 2], -coef[..., 0])
            return x, ok
        g = -np.broadcast_to(self.Cj, r.shape[:-1] + (3,)).copy()
        g[..., 0] += r[..., self.j]
        if not self.prismatic:
            x, ok, _ = solve_cos_sin(g[..., 1], g[..., 2], -g[..., 0])
            return x, ok
        return quadratic_roots(g[..., 0], g[..., 1], g[..., 2])

    def solve(self, P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(Q (N, 4, 3), ok (N, 4)) for targets P (N, 3) of the point."""
        chain = self.chain
        x = P - self.o1
        w1 = chain.w[0]
        r = np.stack(
            [0.5 * (np.sum(x * x, axis=-1) - self.u @ self.u), x @ w1 - w1 @ self.u], axis=-1
        )
        q3, ok3 = self._q3(r)  # (N, m)
        v3 = chain.move(2, q3, self.P0)
        w = v3 - self.o2
        Wa, Wb = w @ self.ea, w @ self.eb
        D = r[:, None, :] - self._C(w)  # (N, m, 2)
        if self.kind == "skew":
            zeta = D @ self.Uinv.T
            zeta = zeta[..., None, :]  # one branch per root
            okz = ok3[..., None]
            q3, v3 = q3[..., None], v3[..., None, :]
            Wa, Wb = Wa[..., None], Wb[..., None]
        else:
            d = D[..., 1 - self.j] / self.Unorm
            h2 = Wa**2 + Wb**2 - d**2
            okh = h2 >= -1e-9 * (Wa**2 + Wb**2 + 1e-300) - 1e-18
            h = np.sqrt(np.maximum(h2, 0.0))
            perp = np.array([-self.Uhat[1], self.Uhat[0]])
            zeta = (
                d[..., None, None] * self.Uhat + np.stack([h, -h], axis=-1)[..., None] * perp
            )  # (N, m, 2, 2)
            okz = (ok3 & okh)[..., None] & np.array([True, True])
            q3 = q3[..., None] * np.ones(2)
            v3 = v3[..., None, :] * np.ones((2, 1))
            Wa, Wb = Wa[..., None], Wb[..., None]
        N = P.shape[0]
        Wa, Wb = np.broadcast_to(Wa, okz.shape), np.broadcast_to(Wb, okz.shape)
        q3 = np.broadcast_to(q3, okz.shape).reshape(N, -1)
        v3 = np.broadcast_to(v3, okz.shape + (3,)).reshape(N, -1, 3)
        zeta = zeta.reshape(N, -1, 2)
        okz = okz.reshape(N, -1)
        free2 = (Wa**2 + Wb**2).reshape(N, -1) < ZERO_TOL**2
        q2 = np.arctan2(zeta[..., 1], zeta[..., 0]) - np.arctan2(Wb, Wa).reshape(N, -1)
        q2 = np.where(free2, self.ref[1], q2)
        v2 = chain.move(1, q2, v3)
        q1, free1 = angle_to(w1, v2 - self.o1, x[:, None, :])
        q1 = np.where(free1, self.ref[0], q1)
        return np.stack([q1, q2, q3], axis=-1), okz


def quadratic_roots(c0, c1, c2) -> tuple[np.ndarray, np.ndarray]:
    """Real roots of c0 + c1 t + c2 t^2 (both; a linear equation gives its root twice)."""
    c0, c1, c2 = np.broadcast_arrays(c0, c1, c2)
    linear = np.abs(c2) < 1e-12 * (np.abs(c1) + np.abs(c0) + 1e-300)
    disc = c1 * c1 - 4 * c2 * c0
    ok = disc >= -1e-12 * (c1 * c1 + np.abs(4 * c2 * c0))
    sq = np.sqrt(np.maximum(disc, 0.0))
    # numerically stable pair: q = -(c1 + sign(c1) sq) / 2
    qv = -0.5 * (c1 + np.where(c1 >= 0, sq, -sq))
    safe_c2 = np.where(linear, 1.0, c2)
    safe_q = np.where(qv == 0, 1.0, qv)
    t1 = np.where(qv == 0, 0.0, qv / safe_c2)
    t2 = np.where(qv == 0, 0.0, c0 / safe_q)
    lin = np.where(np.abs(c1) > 1e-300, -c0 / np.where(c1 == 0, 1.0, c1), 0.0)
    t = np.stack([np.where(linear, lin, t1), np.where(linear, lin, t2)], axis=-1)
    okl = np.abs(c1) > 1e-300
    ok = np.where(linear, okl, ok)
    return t, np.stack([ok, ok], axis=-1)
