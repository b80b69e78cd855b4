"""A serial DH table as a product of exponentials, and its geometry.

Every serial table (standard or modified DH, fixed rows, theta/d offsets, base
and tool poses) reads, at q = 0, as

    T_base_tool(q) = exp(xi_1 q_1) ... exp(xi_n q_n) M,

with joint i's axis a line (point ``p[i]``, unit direction ``w[i]``) in
``base_link`` and M the pose of ``tool0`` at q = 0. The closed forms work on
these lines, so what they see is the geometry (which axes are parallel, which
intersect), whatever the table's convention or numbering.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robokin.dh.table import DHTable
from robokin.dh.transforms import row_matrix, split_row

GEOMETRY_TOL = 1e-9  # [m] and [rad]: how exactly axes must be parallel or meet


@dataclass(frozen=True)
class Chain:
    """Joint axes of a serial table at q = 0, in ``base_link``.

    Attributes:
        prismatic: Per active joint, True for a prismatic joint.
        w: (n, 3) unit axis directions.
        p: (n, 3) a point on each axis [m].
        M: (4, 4) pose of tool0 at q = 0.
        lower: (n,) lower limits [rad] or [m].
        upper: (n,) upper limits.

    """

    prismatic: tuple[bool, ...]
    w: np.ndarray
    p: np.ndarray
    M: np.ndarray
    lower: np.ndarray
    upper: np.ndarray

    @classmethod
    def from_table(cls, table: DHTable) -> Chain | None:
        """The chain of a serial table; None for a tree or a closed chain."""
        if not table.is_serial or table.is_closed_chain or table.passive_rows:
            return None
        pose = table.base.matrix()
        w, p, prismatic = [], [], []
        for row in table.rows:
            if not row.is_moving:
                pose = pose @ row_matrix(row, 0.0, table.convention)
                continue
            pre, post = split_row(row, table.convention)
            frame = pose @ pre
            w.append(frame[:3, 2] / np.linalg.norm(frame[:3, 2]))
            p.append(frame[:3, 3].copy())
            prismatic.append(row.joint == "prismatic")
            pose = frame @ post
        return cls(
            prismatic=tuple(prismatic),
            w=np.array(w, dtype=float).reshape(-1, 3),
            p=np.array(p, dtype=float).reshape(-1, 3),
            M=pose @ table.tool.matrix(),
            lower=table.lower_limits(),
            upper=table.upper_limits(),
        )

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.prismatic)

    def move(self, i: int, q: np.ndarray, x: np.ndarray) -> np.ndarray:
        """Points x (..., 3) moved by joint i at q (...) [m]."""
        q = np.asarray(q, dtype=float)
        if self.prismatic[i]:
            return x + q[..., None] * self.w[i]
        c, s = np.cos(q), np.sin(q)
        return rotate(self.w[i], x - self.p[i], c, s) + self.p[i]

    def rotation(self, i: int, q: np.ndarray) -> np.ndarray:
        """(..., 3, 3) rotation of joint i at q (identity for a prismatic joint)."""
        q = np.asarray(q, dtype=float)
        if self.prismatic[i]:
            return np.broadcast_to(np.eye(3), q.shape + (3, 3)).copy()
        return rotation_about(self.w[i], np.cos(q), np.sin(q))

    def fk(self, Q: np.ndarray) -> np.ndarray:
        """(..., 4, 4) poses of tool0 in base_link at Q (..., n)."""
        Q = np.asarray(Q, dtype=float)
        lead = Q.shape[:-1]
        R = np.broadcast_to(np.eye(3), lead + (3, 3)).copy()
        t = np.zeros(lead + (3,))
        for i in range(self.n):  # T <- T exp(xi_i q_i)
            q = Q[..., i]
            if self.prismatic[i]:
                t = t + np.einsum("...ij,j->...i", R, self.w[i]) * q[..., None]
                continue
            Ri = rotation_about(self.w[i], np.cos(q), np.sin(q))
            ti = self.p[i] - np.einsum("...ij,j->...i", Ri, self.p[i])
            t = t + np.einsum("...ij,...j->...i", R, ti)
            R = R @ Ri
        T = np.zeros(lead + (4, 4))
        T[..., :3, :3] = R @ self.M[:3, :3]
        T[..., :3, 3] = np.einsum("...ij,j->...i", R, self.M[:3, 3]) + t
        T[..., 3, 3] = 1.0
        return T


def rotate(w: np.ndarray, v: np.ndarray, c: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Vectors v (..., 3) rotated about the unit axis w (3,) by the angle (cos c, sin s)."""
    c = np.asarray(c)[..., None]
    s = np.asarray(s)[..., None]
    wx = np.stack(
        [
            w[1] * v[..., 2] - w[2] * v[..., 1],
            w[2] * v[..., 0] - w[0] * v[..., 2],
            w[0] * v[..., 1] - w[1] * v[..., 0],
        ],
        axis=-1,
    )
    wv = (v @ w)[..., None]
    return v * c + wx * s + w * wv * (1.0 - c)


def skew(w: np.ndarray) -> np.ndarray:
    """(3, 3) cross-product matrix of w."""
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def rotation_about(w: np.ndarray, c: np.ndarray, s: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotations about the unit axis w by angles given by cos c, sin s."""
    K = skew(w)
    c = np.asarray(c)[..., None, None]
    s = np.asarray(s)[..., None, None]
    return np.eye(3) + s * K + (1.0 - c) * (K @ K)


def parallel(w1: np.ndarray, w2: np.ndarray, tol: float = GEOMETRY_TOL) -> bool:
    """Whether two unit directions are parallel (or anti-parallel)."""
    return bool(np.linalg.norm(np.cross(w1, w2)) < tol)


def perpendicular_unit(w: np.ndarray) -> np.ndarray:
    """A unit vector perpendicular to the unit vector w."""
    e = np.eye(3)[int(np.argmin(np.abs(w)))]
    e = e - w * (e @ w)
    return e / np.linalg.norm(e)


def closest_points(p1, w1, p2, w2) -> tuple[np.ndarray, np.ndarray]:
    """Closest points on two lines (for parallel lines, p1 and its foot on line 2)."""
    n = np.cross(w1, w2)
    if np.linalg.norm(n) < GEOMETRY_TOL:
        return p1, p2 + w2 * ((p1 - p2) @ w2)
    d = p2 - p1
    nn = n @ n
    t1 = np.cross(d, w2) @ n / nn
    t2 = np.cross(d, w1) @ n / nn
    return p1 + t1 * w1, p2 + t2 * w2


def common_point(ps, ws, tol: float = GEOMETRY_TOL) -> np.ndarray | None:
    """The point where all the lines (p, w) meet, or None.

    Lines that are pairwise parallel have no single common point (None).
    """
    A = np.zeros((3, 3))
    b = np.zeros(3)
    for p, w in zip(ps, ws, strict=True):
        P = np.eye(3) - np.outer(w, w)
        A += P
        b += P @ p
    if np.linalg.svd(A, compute_uv=False)[-1] < 1e-6:
        return None
    x = np.linalg.solve(A, b)
    for p, w in zip(ps, ws, strict=True):
        r = x - p
        if np.linalg.norm(r - w * (r @ w)) > tol * max(1.0, np.linalg.norm(r)):
            return None
    return x
