"""Exact membership "is the tool point p reachable?" for a planar 3R arm under joint limits.

The tool position of a planar 3R is a redundant task (2 coordinates, 3
joints): no finite set of IK solutions, so no closed form to test against.
In the arm's plane (complex numbers, joint angles theta_i = s_i q_i with
s_i = +-1 the sign of axis i along the plane normal) the tool point is

    z = o + e^{i t1} A + e^{i (t1 + t2)} B + e^{i phi} C,   phi = t1 + t2 + t3,

A, B, C the links from axis 1 to 2, 2 to 3, 3 to the tool0 origin at q = 0.
For a tool angle phi the wrist point W = z - o - e^{i phi} C is placed by the
2R closed form (two branches), then t3 = phi - t1 - t2. p is reachable iff
some (phi, branch) puts q1, q2, q3 inside their limits.

Exact test, no sweep: for each branch the admissible phi form a closed subset
F of the circle (the 2R reach |A|-|B| <= |W| <= |A|+|B| and the three limit
arcs, continuous in phi). If F is not empty, either it is the whole circle or
it has a boundary point, where one constraint is *active*. Every active
constraint fixes phi in closed form (at most 2 values each):

- |W| = |A| +- |B| (the 2R reach): a cosine law in phi;
- q2 at a limit: |W| fixed, the same cosine law;
- q1 at a limit: |X - e^{i t1} A - e^{i phi} C| = |B|, a cosine law;
- q3 at a limit: a 2R arm (A, B + e^{i t3} C) places X, phi = t1 + t2 + t3.

So p is reachable iff one of these <= 16 candidate angles, or phi = 0, gives
a solution inside the limits in one of the two branches: 34 closed-form 2R
evaluations per point, vectorised. Tolerance: joint limits are met to
``LIMIT_TOL`` = 1e-9 rad (the active constraint holds to rounding at its
candidate), so the set tested is W with its limits widened by 1e-9 rad: its
area differs from W's by under (perimeter x reach x 1e-9) m^2, negligible
next to the sampling error of a refinement (docs/workspace.md). Each hit is
confirmed by the forward map in the plane (``VERIFY_TOL``).

Detected from the table's geometry (:func:`planar_3r_chain`: three revolute
axes, all parallel, links of non-zero length), never from its name.
"""

from __future__ import annotations

import numpy as np

LIMIT_TOL = 1e-9  # [rad]: slack at a joint limit (the active constraint's rounding)
REACH_TOL = 1e-12  # relative slack of the cosine laws
VERIFY_TOL = 1e-6  # [m]: a hit's forward-map error in the plane
CHUNK = 8192  # points per vectorised pass
TWO_PI = 2.0 * np.pi


def planar_3r_chain(table):
    """The :class:`~robokin.ik.analytic.chain.AxisLines` of a planar 3R, or None.

    Three revolute joints with parallel axes and links 1-2, 2-3 of non-zero
    length (in the plane); the tool0 origin anywhere.
    """
    try:
        from robokin.ik.analytic.chain import AxisLines, parallel
    except ImportError:  # pragma: no cover - the IK package is part of robokin
        return None
    chain = AxisLines.from_table(table) if table is not None else None
    if chain is None or chain.n != 3 or any(chain.prismatic):
        return None
    if not all(parallel(chain.w[0], chain.w[i]) for i in (1, 2)):
        return None
    return chain


class Planar3RMembership:
    """Reachable-or-not for tool points of a planar 3R inside its limits (exact).

    Args:
        chain: From :func:`planar_3r_chain`.

    Attributes:
        kind: ``planar_3r``.
        levels: 1 (an exact test: one answer per point).
        queries: Points answered so far.
    """

    kind = "planar_3r"
    levels = 1
    budget = 1.0e5  # points per refinement (up to 34 closed-form 2R evaluations each)

    def __init__(self, chain):
        from robokin.ik.analytic.chain import perpendicular_unit

        n = chain.w[0]
        self.n, self.e1 = n, perpendicular_unit(n)
        self.e2 = np.cross(n, self.e1)
        self.s = np.sign(chain.w @ n)
        m = chain.M[:3, 3]
        self.plane_offset = float(m @ n)
        self.o = self._c(chain.p[0])
        self.A = self._c(chain.p[1] - chain.p[0])
        self.B = self._c(chain.p[2] - chain.p[1])
        self.C = self._c(m - chain.p[2])
        if abs(self.A) < 1e-9 or abs(self.B) < 1e-9:
            raise ValueError("a link of the planar 3R has no length")
        self.lo, self.hi = np.asarray(chain.lower, float), np.asarray(chain.upper, float)
        self.limited = self.hi - self.lo < TWO_PI - 1e-12  # a full turn constrains nothing
        self.queries = 0

    def _c(self, v):
        return v @ self.e1 + 1j * (v @ self.e2)

    def reachable(self, Ts: np.ndarray, rng=None) -> np.ndarray:
        """(N,) bool: the tool0 origin of target Ts[n] (its in-plane part) is reachable."""
        P = np.asarray(Ts, float).reshape(-1, 4, 4)[:, :3, 3]
        out = np.zeros(len(P), bool)
        for k in range(0, len(P), CHUNK):
            out[k : k + CHUNK] = self._chunk(self._c(P[k : k + CHUNK]) - self.o)
        self.queries += len(P)
        return out

    # -- closed forms -------------------------------------------------------------

    @staticmethod
    def _cos_law(X, C, rho2):
        """Phi (N, 2) with |X - e^{i phi} C|^2 = rho2, and ok (N, 2)."""
        X, rho2 = np.broadcast_arrays(X, rho2)
        r = np.abs(X) * abs(C)
        kappa = (np.abs(X) ** 2 + abs(C) ** 2 - rho2) / (2 * np.where(r > 0, r, 1.0))
        ok = (r > 0) & (np.abs(kappa) <= 1 + REACH_TOL)
        base = np.angle(X) - np.angle(C)
        a = np.arccos(np.clip(kappa, -1.0, 1.0))
        phi = np.stack([base + a, base - a], axis=-1)
        return phi, np.stack([ok, ok], axis=-1)

    def _two_link(self, X, A, B):
        """(t1, t2) (N, 2) of the 2R (A, B) placing X, both branches, and ok (N, 2)."""
        AB = np.conj(A) * B
        mag = np.abs(AB)
        kappa = (np.abs(X) ** 2 - np.abs(A) ** 2 - np.abs(B) ** 2) / (2 * mag)
        ok = np.abs(kappa) <= 1 + REACH_TOL
        a = np.arccos(np.clip(kappa, -1.0, 1.0))
        t2 = np.stack([a, -a], axis=-1) - np.angle(AB)[..., None]
        t1 = np.angle(X)[..., None] - np.angle(A[..., None] + B[..., None] * np.exp(1j * t2))
        return t1, t2, np.stack([ok, ok], axis=-1)

    def _candidates(self, X):
        """Candidate tool angles phi (N, K) and their flags."""
        A, B, C = self.A, self.B, self.C
        phis, oks = [np.zeros((len(X), 1))], [np.ones((len(X), 1), bool)]
        for rho in (abs(A) + abs(B), abs(abs(A) - abs(B))):  # the 2R reach
            p, k = self._cos_law(X, C, rho**2)
            phis.append(p), oks.append(k)
        for L in self._limit_angles(1):  # q2 at a limit: |W| fixed
            rho2 = abs(A) ** 2 + abs(B) ** 2 + 2 * (np.conj(A) * B * np.exp(1j * L)).real
            p, k = self._cos_law(X, C, rho2)
            phis.append(p), oks.append(k)
        for L in self._limit_angles(0):  # q1 at a limit
            p, k = self._cos_law(X - np.exp(1j * L) * A, C, abs(B) ** 2)
            phis.append(p), oks.append(k)
        for L in self._limit_angles(2):  # q3 at a limit: 2R (A, B + e^{i t3} C)
            Bp = B + np.exp(1j * L) * C
            if abs(Bp) < 1e-12:
                continue
            t1, t2, k = self._two_link(X, np.full(len(X), A), np.full(len(X), Bp))
            phis.append(t1 + t2 + L), oks.append(k)
        return np.concatenate(phis, axis=1), np.concatenate(oks, axis=1)

    def _limit_angles(self, i: int) -> list[float]:
        """theta_i at joint i's limits (none when it turns fully)."""
        if not self.limited[i]:
            return []
        return [self.s[i] * self.lo[i], self.s[i] * self.hi[i]]

    def _chunk(self, X: np.ndarray) -> np.ndarray:
        phi, okc = self._candidates(X)  # (N, K)
        N, K = phi.shape
        W = X[:, None] - np.exp(1j * phi) * self.C  # (N, K)
        t1, t2, ok = self._two_link(
            W.ravel(), np.full(N * K, self.A), np.full(N * K, self.B)
        )  # (N K, 2)
        t1, t2, ok = t1.reshape(N, K, 2), t2.reshape(N, K, 2), ok.reshape(N, K, 2)
        t3 = phi[..., None] - t1 - t2
        Q = np.stack([t1, t2, t3], axis=-1) * self.s  # q_i = s_i theta_i
        Qw = self.lo + np.mod(Q - self.lo + LIMIT_TOL, TWO_PI) - LIMIT_TOL
        inside = np.all(Qw <= self.hi + LIMIT_TOL, axis=-1)
        cand = ok & okc[..., None] & inside
        # confirm by the forward map in the plane
        th = Qw * self.s
        z = np.exp(1j * th[..., 0]) * (
            self.A + np.exp(1j * th[..., 1]) * (self.B + np.exp(1j * th[..., 2]) * self.C)
        )
        cand &= np.abs(z - X[:, None, None]) <= VERIFY_TOL
        return cand.any(axis=(1, 2))


__all__ = ["Planar3RMembership", "planar_3r_chain"]
