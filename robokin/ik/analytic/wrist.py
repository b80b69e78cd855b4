"""The spherical wrist: three revolute axes through one point (orientation only).

R4 R5 R6 = Rd. Axis 6's direction is kept by R6, so R4 R5 w6 = Rd w6:
subproblem 2 (two rotations about intersecting axes take one vector to
another) gives two (q4, q5), the wrist's flip; then q6 by subproblem 1 on a
vector normal to w6. The third coordinate of the intersection comes from
the part of Rd w6 normal to w4 (kept by R4), not from 1 - |...|^2, so it
keeps full precision near the aligned wrist. When the wrist is aligned (R5 w6 along +-w4) only
q4 +- q6 is defined: q4 takes its representative and q6 the rest, then both
slide along that continuum until q6 is inside its limits (when it can).
"""

from __future__ import annotations

import numpy as np

from robokin.ik.analytic.base import AnalyticSolver, Unsolvable, wrap
from robokin.ik.analytic.chain import AxisLines, parallel, perpendicular_unit, rotate
from robokin.ik.analytic.subproblems import angle_to


class Wrist:
    """Every (q_i, q_i+1, q_i+2) of three intersecting revolute axes giving a rotation.

    Args:
        chain: The arm.
        i: Index of the wrist's first joint.
        ref: Representatives of free joints.

    """

    def __init__(self, chain: AxisLines, i: int, ref: np.ndarray):
        w4, w5, w6 = chain.w[i : i + 3]
        if parallel(w4, w5) or parallel(w5, w6):
            raise Unsolvable("consecutive wrist axes are parallel")
        self.chain, self.i, self.ref = chain, i, ref
        self.c45 = float(w4 @ w5)
        self.w45 = np.cross(w4, w5)
        self.x6 = perpendicular_unit(w6)

    def solve(self, Rd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(Q (..., 2, 3), ok (..., 2)) for rotations Rd (..., 3, 3) = R_i R_i+1 R_i+2."""
        w6 = self.chain.w[self.i + 2]
        return self.solve_vectors(Rd @ w6, Rd @ self.x6)

    def solve_vectors(self, y: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """As :meth:`solve`, given only y = Rd w6 and u = Rd x6 (..., 3)."""
        i, chain = self.i, self.chain
        w4, w5, w6 = chain.w[i : i + 3]
        c = self.c45
        a = (y @ w4 - c * (w6 @ w5)) / (1 - c * c)
        b = (w6 @ w5 - c * (y @ w4)) / (1 - c * c)
        # |z| = 1 fixes gamma; rotations about w4 keep |y_perp|, the precise way to
        # say it when the wrist is nearly aligned (y, z close to w4)
        y_perp = y - np.multiply.outer(y @ w4, w4)
        g2 = np.sum(y_perp * y_perp, axis=-1) / (1 - c * c) - b * b
        ok = (1.0 - a * a - b * b - 2 * a * b * c) / (self.w45 @ self.w45) >= -1e-12
        g = np.sqrt(np.maximum(g2, 0.0))
        z = (
            a[..., None, None] * w4
            + b[..., None, None] * w5
            + np.stack([g, -g], axis=-1)[..., None] * self.w45
        )  # (..., 2, 3)
        q5, _ = angle_to(w5, np.broadcast_to(w6, z.shape), z)
        q4, free4 = angle_to(w4, z, y[..., None, :])
        q4 = np.where(free4, self.ref[i], q4)
        # R6 x6 = R5^T R4^T u
        y6 = rotate(
            w5, rotate(w4, u[..., None, :], np.cos(q4), -np.sin(q4)), np.cos(q5), -np.sin(q5)
        )
        q6, _ = angle_to(w6, np.broadcast_to(self.x6, y6.shape), y6)
        if np.any(free4):  # on the continuum q4 + sigma q6 = const, bring q6 into its limits
            lo, hi = chain.lower[i + 2], chain.upper[i + 2]
            q6w = wrap(q6, 0.5 * (lo + hi))
            q6c = np.clip(q6w, lo, hi)
            sigma = np.sign(z @ w4)
            q4 = np.where(free4, q4 - sigma * (q6c - q6w), q4)
            q6 = np.where(free4, q6c, q6)
        return np.stack([q4, q5, q6], axis=-1), np.broadcast_to(ok[..., None], q4.shape)


class SphericalWrist(AnalyticSolver):
    """A 3-joint spherical wrist, task ``wx,wy,wz`` (2 branches)."""

    structure = "spherical_wrist"
    task = "wx,wy,wz"
    branches = 2

    def __init__(self, name, chain):
        super().__init__(name, chain)
        self.wrist = Wrist(chain, 0, self.ref)

    def _candidates(self, Ts):
        return self.wrist.solve(Ts[:, :3, :3] @ self.chain.M[:3, :3].T)
