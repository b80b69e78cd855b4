"""Membership of tool points in the position workspace of a 6-joint spherical-wrist arm.

Axes 4, 5, 6 meet in the wrist centre c, so (product of exponentials)

    p(q) = c(q1, q2, q3) + R1 R2 R3 R4 R5 R6 v,     v = m - c at q = 0,

m the tool0 origin. Two cases, recognised from the table's geometry
(:func:`robokin.ik.analytic.solver_for` finds the wrist centre):

- ``wrist_centre`` (v = 0, e.g. the PUMA 560 with tool0 at the wrist): p is
  reachable iff joints 1-3 place the centre at p inside their limits (the
  wrist joints take any value in theirs). Exact: the closed-form 3-joint
  position IK, every branch, wrapped into the limits and confirmed by the
  forward map.
- ``wrist_directions`` (v along axis 6, |v| = d > 0: the anthropomorphic 6R,
  the Stanford arm): R6 keeps v, so the tool offset points along
  u = R1..R5 v / d. p is reachable iff some unit u has the centre
  c = p - d u placed by joints 1-3 inside their limits *and* the wrist
  direction y = (R1 R2 R3)^T u reached by joints 4, 5 inside theirs
  (subproblem 2, two branches). u is *sampled*: K directions per point
  (``SETS`` randomly rotated Fibonacci sets of ``PER_SET`` points, a fresh
  rotation per point and set). Every hit is a real solution (confirmed by
  the forward map), so the test can only miss: its answer is a subset of W.
  The miss is measured, not assumed: the test reports level 1 (the first set
  alone, K/4 directions) and level 2 (all K), and the refinement uses the
  difference (:mod:`robokin.analysis.refine`).

Other 6-joint arms (no spherical wrist, e.g. the UR5; or v not along axis 6)
have no test here: :func:`wrist_membership` returns None.
"""

from __future__ import annotations

import numpy as np

LIMIT_TOL = 1e-9  # [rad] or [m]: slack at a joint limit
VERIFY_TOL = 1e-7  # [m]: a hit's forward-map error
SETS, PER_SET = 4, 32  # K = 128 sampled tool directions per point (level 1: 32)
CHUNK = 1024  # points per vectorised pass


def fibonacci_sphere(n: int) -> np.ndarray:
    """(n, 3) unit vectors spread evenly over the sphere (golden-angle spiral)."""
    k = np.arange(n) + 0.5
    z = 1.0 - 2.0 * k / n
    r = np.sqrt(1.0 - z * z)
    a = np.pi * (3.0 - np.sqrt(5.0)) * k
    return np.column_stack([r * np.cos(a), r * np.sin(a), z])


def random_rotations(rng: np.random.Generator, shape) -> np.ndarray:
    """Uniform random rotation matrices (*shape, 3, 3) from unit quaternions."""
    from robokin.spatial import R_from_quaternion

    q = rng.normal(size=tuple(shape) + (4,))  # drawn as (w, x, y, z)
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    R = R_from_quaternion(q.reshape(-1, 4)[:, [1, 2, 3, 0]])
    return R.reshape(tuple(shape) + (3, 3))


def wrist_membership(table):
    """The membership test of a spherical-wrist 6-joint table, or None."""
    try:
        from robokin.ik.analytic import solver_for
        from robokin.ik.analytic.arms import Decoupled
    except ImportError:  # pragma: no cover - the IK package is part of robokin
        return None
    solver = solver_for(table) if table is not None else None
    if not isinstance(solver, Decoupled):
        return None
    v = solver.chain.M[:3, 3] - solver.centre
    d = float(np.linalg.norm(v))
    if d < 1e-9:
        return WristMembership(solver, 0.0)
    w6 = solver.chain.w[5]
    if np.linalg.norm(np.cross(v / d, w6)) > 1e-9:
        return None  # the offset turns with joint 6: not handled
    return WristMembership(solver, d * float(np.sign(v @ w6)))


class WristMembership:
    """Reachable-or-not for tool points of a spherical-wrist 6-joint arm.

    Args:
        solver: The arm's :class:`~robokin.ik.analytic.arms.Decoupled` solver.
        offset: Signed length of v along axis 6 [m] (0: tool0 at the centre).

    Attributes:
        kind: ``wrist_centre`` (exact) or ``wrist_directions`` (sampled).
        levels: 1 (exact) or 2 (K/4 and K directions).
        directions: K, the sampled directions per point (0 when exact).
        queries: Points answered so far.
    """

    def __init__(self, solver, offset: float):
        from robokin.ik.analytic.base import wrap

        self.solver, self.chain, self.offset = solver, solver.chain, offset
        self._wrap = wrap
        self.exact = offset == 0.0
        self.kind = "wrist_centre" if self.exact else "wrist_directions"
        self.levels = 1 if self.exact else 2
        self.directions = 0 if self.exact else SETS * PER_SET
        self.budget = 4.0e5 if self.exact else 1.2e4  # points per refinement
        self.base = fibonacci_sphere(PER_SET)
        self.queries = 0

    def reachable(self, Ts: np.ndarray, rng: np.random.Generator | None = None) -> np.ndarray:
        """(N, levels) bool: tool0 origin of Ts[n] reachable (level 1: K/4 directions)."""
        P = np.asarray(Ts, float).reshape(-1, 4, 4)[:, :3, 3]
        rng = rng if rng is not None else np.random.default_rng(0)
        out = np.zeros((len(P), self.levels), bool)
        for k in range(0, len(P), CHUNK):
            out[k : k + CHUNK] = self._chunk(P[k : k + CHUNK], rng)
        self.queries += len(P)
        return out

    def _inside(self, Q: np.ndarray, idx) -> np.ndarray:
        """Joints ``idx`` of Q (..., len(idx)) inside their limits (revolute: any 2 pi copy)."""
        ch = self.chain
        lo, hi = ch.lower[idx], ch.upper[idx]
        rev = ~np.array(ch.prismatic)[idx]
        Qw = np.where(rev, self._wrap(Q, 0.5 * (lo + hi)), Q)
        ok = np.all((Qw >= lo - LIMIT_TOL) & (Qw <= hi + LIMIT_TOL), axis=-1)
        return ok & np.all(np.isfinite(Q), axis=-1)

    def _arm(self, C: np.ndarray):
        """(n, Q (k, 3)): joints 1-3 placing the centre at C[n] inside the limits, k candidates."""
        Q, ok = self.solver.position.solve(C)
        ok = np.asarray(ok, bool) & self._inside(Q, slice(0, 3))
        n, b = np.nonzero(ok)
        Q = Q[n, b]
        x = np.broadcast_to(self.solver.centre, Q.shape)
        for k in (2, 1, 0):  # confirm: the centre moved by joints 3, 2, 1
            x = self.chain.move(k, Q[:, k], x)
        good = np.linalg.norm(x - C[n], axis=-1) <= VERIFY_TOL
        return n[good], Q[good]

    def _chunk(self, P: np.ndarray, rng) -> np.ndarray:
        if self.exact:
            out = np.zeros((len(P), 1), bool)
            out[self._arm(P)[0], 0] = True
            return out
        n = len(P)
        hit = np.zeros(n, bool)
        out = np.zeros((n, 2), bool)
        R = random_rotations(rng, (n, SETS))  # drawn for every point: same stream always
        for s in range(SETS):
            todo = np.flatnonzero(~hit)
            if len(todo):
                U = np.einsum("nij,kj->nki", R[todo, s], self.base)  # (m, K0, 3)
                hit[todo] = self._directions(P[todo], U)
            if s == 0:
                out[:, 0] = hit
        out[:, 1] = hit
        return out

    def _directions(self, P: np.ndarray, U: np.ndarray) -> np.ndarray:
        """(m,) some direction U[i, k] (m, K0, 3) of the tool offset reaches P[i]."""
        from robokin.ik.analytic.arms import unmove
        from robokin.ik.analytic.chain import rotate

        m, K0 = U.shape[:2]
        ch, wrist = self.chain, self.solver.wrist
        U = U.reshape(-1, 3)
        idx, Q3 = self._arm(P.repeat(K0, axis=0) - abs(self.offset) * U)
        y = U[idx] * np.sign(self.offset)
        for k in range(3):  # y = (R1 R2 R3)^T u
            y = unmove(ch, k, Q3[:, k], y)
        x = np.cross(y, np.eye(3)[int(np.argmin(np.abs(ch.w[5])))])
        Qw, _ = wrist.solve_vectors(y, x)  # (k, 2, 3): R4 R5 w6 = y, both branches
        w6 = np.broadcast_to(ch.w[5], Qw.shape[:-1] + (3,))
        z = rotate(ch.w[4], w6, np.cos(Qw[..., 1]), np.sin(Qw[..., 1]))  # confirm
        z = rotate(ch.w[3], z, np.cos(Qw[..., 0]), np.sin(Qw[..., 0]))
        good = np.linalg.norm(z - y[:, None, :], axis=-1) <= 1e-9
        good &= self._inside(Qw[..., :2], slice(3, 5))
        out = np.zeros(m, bool)
        out[idx[good.any(axis=1)] // K0] = True
        return out


__all__ = ["WristMembership", "fibonacci_sphere", "random_rotations", "wrist_membership"]
