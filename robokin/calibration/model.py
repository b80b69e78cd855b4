"""The parameterised kinematic model: parameter vector <-> DH table, and its FK.

The parameter vector follows the notes (section 2.11): gamma = [a^T alpha^T
d^T theta^T] over every row of the table (fixed rows included), followed by
the base pose (x, y, z, roll, pitch, yaw) of ``link_0`` in ``base_link`` and
the tool pose (x, y, z, roll, pitch, yaw) of ``tool0`` in ``link_N``, exactly
the numbers a table file stores. So the vector always has 4 N + 12 entries;
``--identify`` chooses which of them are candidates for estimation.

In an ``mdh`` table the ``a`` and ``alpha`` of row i are the notes' a_{i-1}
and alpha_{i-1}; the parameter names (``a_2``, ``alpha_2``) use the row number.

The FK here is the library's own vectorised numpy product of the DH rows
(the same formulas as :func:`robokin.dh.transforms.dh_matrix`); the tests
check it against the Pinocchio model built from the URDF.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robokin.dh.table import DHTable, Pose
from robokin.dh.transforms import T_from_xyz_rpy, rpy_from_R
from robokin.errors import TableError

KINDS = ("a", "alpha", "d", "theta")
FRAME_KEYS = ("x", "y", "z", "roll", "pitch", "yaw")
GROUPS = ("dh", "base", "tool")
LENGTH_KINDS = ("a", "d", "x", "y", "z")


@dataclass(frozen=True)
class Parameter:
    """One scalar of the parameter vector.

    Attributes:
        name: ``a_3``, ``theta_1``, ``base.x``, ``tool.yaw`` ...
        group: ``dh``, ``base`` or ``tool``.
        kind: ``a``, ``alpha``, ``d``, ``theta`` or one of x, y, z, roll, pitch, yaw.
        row: Row number (1-based) for a DH parameter, else 0.
        unit: ``m`` or ``rad``.
    """

    name: str
    group: str
    kind: str
    row: int
    unit: str


def check_calibratable(table: DHTable) -> None:
    """Raise TableError for tables this module cannot calibrate (closed chains)."""
    if table.is_closed_chain or table.passive_rows:
        raise TableError(
            "calibration of closed chains (loops, passive joints) is not supported; "
            "calibrate a serial chain or tree",
            source=table.source or table.name,
        )


def parse_identify(text: str | list[str] | tuple[str, ...]) -> tuple[str, ...]:
    """Parse ``--identify`` (``dh,base,tool`` in any combination) into groups.

    Raises:
        RobokinError: An unknown or empty group list.
    """
    from robokin.errors import RobokinError

    items = text.split(",") if isinstance(text, str) else list(text)
    groups = []
    for item in items:
        item = item.strip()
        if item not in GROUPS:
            raise RobokinError(
                f"unknown group {item!r}; valid: {', '.join(GROUPS)}", source="--identify"
            )
        if item not in groups:
            groups.append(item)
    if not groups:
        raise RobokinError("give at least one of dh, base, tool", source="--identify")
    return tuple(g for g in GROUPS if g in groups)


class ParamModel:
    """A serial (or tree) DH table with its parameters as one vector.

    Args:
        table: The nominal table (its structure: convention, joint types,
            parents, limits, is kept; only the numbers change).
    """

    def __init__(self, table: DHTable):
        check_calibratable(table)
        self.table = table
        self.n_rows = table.n_rows
        self.convention = table.convention
        params = []
        for kind in KINDS:
            for i in range(1, self.n_rows + 1):
                unit = "m" if kind in ("a", "d") else "rad"
                params.append(Parameter(f"{kind}_{i}", "dh", kind, i, unit))
        for group in ("base", "tool"):
            for key in FRAME_KEYS:
                unit = "m" if key in ("x", "y", "z") else "rad"
                params.append(Parameter(f"{group}.{key}", group, key, 0, unit))
        self.parameters: tuple[Parameter, ...] = tuple(params)
        self.names = [p.name for p in params]
        self.gamma0 = self.gamma_from_table(table)
        # Row structure used by the FK.
        self.parents = np.array([r.parent for r in table.rows], dtype=int)
        joint_of_row = {row: k for k, row in enumerate(table.active_rows)}
        self.q_index = np.array([joint_of_row.get(i, -1) for i in range(1, self.n_rows + 1)])
        self.revolute = np.array([r.joint == "revolute" for r in table.rows])
        self.prismatic = np.array([r.joint == "prismatic" for r in table.rows])
        chain, k = [], self.n_rows
        while k > 0:
            chain.append(k)
            k = int(self.parents[k - 1])
        self.chain = tuple(sorted(chain))  # rows on the path link_0 -> link_N

    @property
    def size(self) -> int:
        """Length of the parameter vector (4 N + 12)."""
        return len(self.parameters)

    def index(self, kind: str, row: int = 0, group: str = "dh") -> int:
        """Index of a parameter in the vector."""
        if group == "dh":
            return KINDS.index(kind) * self.n_rows + row - 1
        return 4 * self.n_rows + (0 if group == "base" else 6) + FRAME_KEYS.index(kind)

    def candidates(self, groups: tuple[str, ...]) -> np.ndarray:
        """Boolean mask of the parameters in the given groups."""
        return np.array([p.group in groups for p in self.parameters])

    def gamma_from_table(self, table: DHTable) -> np.ndarray:
        """The parameter vector of a table with this model's structure."""
        n = self.n_rows
        gamma = np.empty(4 * n + 12)
        for k, kind in enumerate(KINDS):
            gamma[k * n : (k + 1) * n] = [getattr(r, kind) for r in table.rows]
        gamma[4 * n : 4 * n + 3] = table.base.xyz
        gamma[4 * n + 3 : 4 * n + 6] = table.base.rpy
        gamma[4 * n + 6 : 4 * n + 9] = table.tool.xyz
        gamma[4 * n + 9 : 4 * n + 12] = table.tool.rpy
        return gamma

    def table_from_gamma(self, gamma: np.ndarray) -> DHTable:
        """The nominal table with the numbers of ``gamma`` (same name, rows, limits)."""
        from dataclasses import replace

        n = self.n_rows
        g = [float(v) for v in gamma]
        rows = [
            replace(r, a=g[i], alpha=g[n + i], d=g[2 * n + i], theta=g[3 * n + i])
            for i, r in enumerate(self.table.rows)
        ]
        base = Pose(xyz=tuple(g[4 * n : 4 * n + 3]), rpy=tuple(g[4 * n + 3 : 4 * n + 6]))
        tool = Pose(xyz=tuple(g[4 * n + 6 : 4 * n + 9]), rpy=tuple(g[4 * n + 9 : 4 * n + 12]))
        return replace(self.table, rows=tuple(rows), base=base, tool=tool)

    def split(self, gamma: np.ndarray):
        """(a, alpha, d, theta) arrays (N,), base (4, 4), tool (4, 4) of ``gamma``."""
        n = self.n_rows
        a, alpha, d, theta = (gamma[k * n : (k + 1) * n] for k in range(4))
        base = T_from_xyz_rpy(gamma[4 * n : 4 * n + 3], gamma[4 * n + 3 : 4 * n + 6])
        tool = T_from_xyz_rpy(gamma[4 * n + 6 : 4 * n + 9], gamma[4 * n + 9 : 4 * n + 12])
        return a, alpha, d, theta, base, tool

    def frames(self, gamma: np.ndarray, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World poses of every DH frame and of ``tool0``.

        Args:
            gamma: Parameter vector (4 N + 12,).
            Q: Active joint values (l, nq), SI.

        Returns:
            ``T`` (N + 1, l, 4, 4): poses of link_0 .. link_N in base_link;
            ``T_tool`` (l, 4, 4): pose of tool0 in base_link.
        """
        Q = np.atleast_2d(np.asarray(Q, dtype=float))
        n_poses = Q.shape[0]
        a, alpha, d, theta, base, tool = self.split(gamma)
        T = np.empty((self.n_rows + 1, n_poses, 4, 4))
        T[0] = base
        for i in range(self.n_rows):
            th = np.full(n_poses, theta[i])
            di = np.full(n_poses, d[i])
            if self.q_index[i] >= 0:
                if self.revolute[i]:
                    th = th + Q[:, self.q_index[i]]
                else:
                    di = di + Q[:, self.q_index[i]]
            A = dh_batch(alpha[i], a[i], di, th, self.convention)
            T[i + 1] = T[self.parents[i]] @ A
        return T, T[self.n_rows] @ tool

    def tool_poses(self, gamma: np.ndarray, Q: np.ndarray) -> np.ndarray:
        """Poses (l, 4, 4) of tool0 in base_link for configurations Q (l, nq)."""
        return self.frames(gamma, Q)[1]


def dh_batch(
    alpha: float, a: float, d: np.ndarray, theta: np.ndarray, convention: str
) -> np.ndarray:
    """Vectorised :func:`robokin.dh.transforms.dh_matrix`: (l, 4, 4) for d, theta (l,)."""
    n_poses = len(theta)
    ca, sa = np.cos(alpha), np.sin(alpha)
    ct, st = np.cos(theta), np.sin(theta)
    A = np.zeros((n_poses, 4, 4))
    A[:, 3, 3] = 1.0
    if convention == "dh":
        A[:, 0, 0], A[:, 0, 1], A[:, 0, 2], A[:, 0, 3] = ct, -st * ca, st * sa, a * ct
        A[:, 1, 0], A[:, 1, 1], A[:, 1, 2], A[:, 1, 3] = st, ct * ca, -ct * sa, a * st
        A[:, 2, 1], A[:, 2, 2], A[:, 2, 3] = sa, ca, d
    else:
        A[:, 0, 0], A[:, 0, 1], A[:, 0, 3] = ct, -st, a
        A[:, 1, 0], A[:, 1, 1], A[:, 1, 2], A[:, 1, 3] = st * ca, ct * ca, -sa, -sa * d
        A[:, 2, 0], A[:, 2, 1], A[:, 2, 2], A[:, 2, 3] = st * sa, ct * sa, ca, ca * d
    return A


def rpy_axes(rpy) -> np.ndarray:
    """Unit axes (3, 3) of d(roll), d(pitch), d(yaw) for R = Rz(y) Ry(p) Rx(r).

    Row k is the axis, in the frame R is expressed in, of the small rotation
    that a change of the k-th angle causes: R(rpy + e_k h) = exp(h [u_k]) R.
    """
    _, p, y = rpy
    cy, sy, cp, sp = np.cos(y), np.sin(y), np.cos(p), np.sin(p)
    roll_axis = np.array([cy * cp, sy * cp, -sp])  # Rz(y) Ry(p) e_x
    pitch_axis = np.array([-sy, cy, 0.0])  # Rz(y) e_y
    yaw_axis = np.array([0.0, 0.0, 1.0])  # e_z
    return np.array([roll_axis, pitch_axis, yaw_axis])


def pose_from_T(T: np.ndarray) -> Pose:
    """A :class:`Pose` (xyz, rpy) from a (4, 4) matrix."""
    return Pose(xyz=tuple(float(v) for v in T[:3, 3]), rpy=rpy_from_R(T[:3, :3]))


def parallel_axes(table: DHTable, tol: float = 1e-2) -> list[tuple[int, int, float]]:
    """Consecutive moving joints whose axes are (nearly) parallel.

    The angle between the axes of two joints adjacent in the chain does not
    depend on q, so it is measured at q = 0.

    Args:
        table: The table.
        tol: Report pairs with |sin(angle)| below this.

    Returns:
        (row i, row j, angle [rad]) for each such pair of moving rows.
    """
    from robokin.dh.transforms import frames_from_table

    frames = frames_from_table(table, [0.0] * len(table.moving_rows))
    out = []
    for j in table.moving_rows:
        i = table.rows[j - 1].parent
        while i > 0 and not table.rows[i - 1].is_moving:
            i = table.rows[i - 1].parent
        if i == 0:
            continue

        # joint axis of row k: z_{k-1} (dh, the parent frame's z) or z_k (mdh)
        def axis(k: int) -> np.ndarray:
            frame = table.rows[k - 1].parent if table.convention == "dh" else k
            return frames[f"link_{frame}"][:3, 2]

        ui, uj = axis(i), axis(j)
        sin = float(np.linalg.norm(np.cross(ui, uj)))
        if sin < tol:
            out.append((i, j, float(np.arctan2(sin, abs(float(ui @ uj))))))
    return out
