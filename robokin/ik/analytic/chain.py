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
from functools import cached_property

import numpy as np

from robokin import jit
from robokin.dh.table import DHTable
from robokin.dh.transforms import row_matrix, split_row
from robokin.kinematics import engines, tree

GEOMETRY_TOL = 1e-9  # [m] and [rad]: how exactly axes must be parallel or meet


@dataclass(frozen=True)
class AxisLines:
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
    def from_table(cls, table: DHTable) -> AxisLines | None:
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
        return cls._build(
            prismatic, w, p, pose @ table.tool.matrix(), table.lower_limits(), table.upper_limits()
        )

    @classmethod
    def from_model(cls, chain: tree.Chain, lower, upper) -> AxisLines | None:
        """The axis lines of one frame of a kinematic model, whatever it was loaded from.

        Args:
            chain: ``robot.chain(frame)`` (:class:`robokin.kinematics.tree.Chain`):
                per joint on the frame's path its fixed placement (R, p) in the
                previous joint's frame, kind, axis and q column; the frame's
                placement.
            lower: (nq,) lower limits of q [rad or m] (-inf: none).
            upper: (nq,) upper limits.

        Returns:
            The lines at q = 0, or None unless the path's joints are q's
            columns 0 ... nq - 1 in order (a serial arm to that frame).

        """
        nq = len(lower)
        if len(chain.kind) != nq or not np.array_equal(chain.column, np.arange(nq)):
            return None
        if np.any(chain.kind == tree.UNSUPPORTED):
            return None
        R, x = np.eye(3), np.zeros(3)
        w, p = [], []
        for k in range(nq):
            x = x + R @ chain.p[k]
            R = R @ chain.R[k]
            axis = chain.axis[k]
            w.append(R @ (axis / np.linalg.norm(axis)))
            p.append(x.copy())
        M = np.eye(4)
        M[:3, :3], M[:3, 3] = R @ chain.R_frame, x + R @ chain.p_frame
        return cls._build(list(chain.kind == tree.PRISMATIC), w, p, M, lower, upper)

    @classmethod
    def _build(cls, prismatic, w, p, M, lower, upper) -> AxisLines:
        lower, upper = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
        # a revolute joint without finite limits turns freely: one copy, in [-pi, pi]
        unbounded = ~np.array(prismatic, dtype=bool) & ~(np.isfinite(lower) & np.isfinite(upper))
        return cls(
            prismatic=tuple(bool(v) for v in prismatic),
            w=np.array(w, dtype=float).reshape(-1, 3),
            p=np.array(p, dtype=float).reshape(-1, 3),
            M=M,
            lower=np.where(unbounded, -np.pi, lower),
            upper=np.where(unbounded, np.pi, upper),
        )

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.prismatic)

    def with_joint_fixed(self, j: int, value: float) -> AxisLines:
        """The lines of the arm with joint j held at ``value`` [rad or m] (n - 1 joints).

        Joint j's motion at ``value`` is folded into the lines after it and into M:
        T = e_1 ... e_j(value) ... e_n M = e_1 ... e_(j-1) e'_(j+1) ... e'_n M' with
        e'_i = e_j e_i e_j^-1, the line of joint i moved by joint j, and M' = e_j M.
        """
        keep = [i for i in range(self.n) if i != j]
        w, p = self.w.copy(), self.p.copy()
        after = np.arange(self.n) > j
        p[after] = self.move(j, np.full(after.sum(), value), p[after])
        if not self.prismatic[j]:
            c, s = np.cos(value), np.sin(value)
            w[after] = rotate(self.w[j], w[after], c, s)
        return AxisLines(
            prismatic=tuple(self.prismatic[i] for i in keep),
            w=w[keep],
            p=p[keep],
            M=self.motion(j, value) @ self.M,
            lower=self.lower[keep],
            upper=self.upper[keep],
        )

    def motion(self, j: int, value: float) -> np.ndarray:
        """e_j(value) (4, 4): the rigid motion of joint j at ``value`` [rad or m] (base frame)."""
        E = np.eye(4)
        E[:3, 3] = self.move(j, np.asarray(value, dtype=float), np.zeros(3))
        if not self.prismatic[j]:
            E[:3, :3] = rotate(self.w[j], np.eye(3), np.cos(value), np.sin(value)).T
        return E

    def move(self, i: int, q: np.ndarray, x: np.ndarray) -> np.ndarray:
        """Points x (..., 3) moved by joint i at q (...) [m]."""
        q = np.asarray(q, dtype=float)
        if self.prismatic[i]:
            return x + q[..., None] * self.w[i]
        c, s = np.cos(q), np.sin(q)
        return rotate(self.w[i], x - self.p[i], c, s) + self.p[i]

    @cached_property
    def kernel_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(w, p, M, prismatic) as the kernels take them (writable C-order copies, built once).

        Writable: a read-only array is another type to numba (a second compilation).
        """
        W, P, M = (np.array(a, dtype=float, order="C") for a in (self.w, self.p, self.M))
        return W, P, M, np.array(self.prismatic, dtype=bool)

    @cached_property
    def tree_chain(self) -> tree.Chain:
        """The chain as the batch FK engines read it (built once).

        T = exp(xi_1 q_1) ... exp(xi_n q_n) M = Tr(p_1) Rot(w_1, q_1) Tr(p_2 - p_1) ...
        Rot(w_n, q_n) Tr(-p_n) M: joint k's placement is the translation
        p_k - p_(k-1) (p_0 = 0), its motion a rotation about (or translation
        along) w_k, and the frame's placement Tr(-p_n) M.
        """
        n = self.n
        kind = np.empty(n, dtype=np.int64)
        for i in range(n):
            kind[i] = tree.PRISMATIC if self.prismatic[i] else tree.REVOLUTE
            for code, e in ((tree.REV_X, 0), (tree.REV_Y, 1), (tree.REV_Z, 2)):
                if not self.prismatic[i] and np.array_equal(self.w[i], np.eye(3)[e]):
                    kind[i] = code
        points = np.vstack([np.zeros((1, 3)), self.p])
        chain = tree.Chain(
            R=np.ascontiguousarray(np.broadcast_to(np.eye(3), (n, 3, 3))),
            p=np.ascontiguousarray(np.diff(points, axis=0)),
            kind=kind,
            axis=np.ascontiguousarray(self.w),
            column=np.arange(n, dtype=np.int64),
            R_frame=np.ascontiguousarray(self.M[:3, :3]),
            p_frame=self.M[:3, 3] - points[-1],
        )
        for value in chain.__dict__.values():
            value.setflags(write=False)
        return chain

    def fk(self, Q: np.ndarray) -> np.ndarray:
        """(..., 4, 4) poses of tool0 in base_link at Q (..., n).

        The shared batch FK of :mod:`robokin.kinematics` on :attr:`tree_chain`:
        the compiled kernel on the calling thread when numba's cache of it is
        warm (the solvers run their own threads), else the numpy engine.
        """
        Q = np.asarray(Q, dtype=float)
        lead = Q.shape[:-1]
        qa = np.ascontiguousarray(Q.reshape(-1, self.n))
        out = np.empty((qa.shape[0], 4, 4))
        c = self.tree_chain
        # the kernel when its cache is warm, a few rows too (a single target's candidates:
        # ~0.15 ms in numpy's engine); compiled first only for a job worth it
        warm_min, cold_min = 1, engines.AUTO_NUMBA_COLD_MIN
        if (
            jit.use_numba(len(qa), warm_min, cold_min, jit.FK_KERNELS, "fk_chain_serial")
            and engines.numba_available()  # (after: use_numba reads the cache, no import)
        ):
            jit.announce(jit.FK_KERNELS, "fk_chain_serial", "batch FK kernel")
            free = np.full(self.n, np.inf)
            engines.numba_kernels().fk_chain_serial(
                qa, c.R, c.p, c.kind, c.axis, c.column, c.R_frame, c.p_frame, -free, free, out
            )
        else:
            tree.fk_chain(qa, c, out, chunk=engines.CHUNK)
        return out.reshape(lead + (4, 4))


def rotate(w: np.ndarray, v: np.ndarray, c: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Vectors v (..., 3) rotated about the unit axis w (3,) by the angle (cos c, sin s).

    Written per component, so numpy's loops run over the batch, not over 3 entries.
    """
    c, s = np.asarray(c), np.asarray(s)
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    k = (w[0] * x + w[1] * y + w[2] * z) * (1.0 - c)
    out = (
        x * c + (w[1] * z - w[2] * y) * s + w[0] * k,
        y * c + (w[2] * x - w[0] * z) * s + w[1] * k,
        z * c + (w[0] * y - w[1] * x) * s + w[2] * k,
    )
    return np.stack(np.broadcast_arrays(*out), axis=-1)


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
