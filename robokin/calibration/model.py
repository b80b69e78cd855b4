"""The parameterised kinematic model: parameter vector <-> DH table, and its FK.

The parameter vector follows the notes (section 2.11): gamma = [a^T alpha^T
d^T theta^T] over every row of the table (fixed rows included), then Hayati's
beta^T (Hayati), followed by the base pose (x, y, z, roll, pitch, yaw) of
``link_0`` in ``base_link`` and the tool pose (x, y, z, roll, pitch, yaw) of
``tool0`` in ``link_N``, exactly the numbers a table file stores. So the
vector always has 5 N + 12 entries; ``--identify`` and the parameterisation
(:func:`hayati_rows`) choose which of them are candidates for estimation.

In an ``mdh`` table the ``a`` and ``alpha`` of row i are the notes' a_{i-1}
and alpha_{i-1}; the parameter names (``a_2``, ``alpha_2``) use the row number.

The FK is :meth:`robokin.kinematics.dh_chain.DHChain.frames` (each row split
as the URDF writer splits it, the joint motion applied by the batch FK's
``apply_joint``); the tests check it against the Pinocchio model built from
the URDF.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robokin.dh.table import DHTable, Pose
from robokin.dh.transforms import T_from_xyz_rpy, rpy_from_R
from robokin.errors import TableError
from robokin.kinematics.dh_chain import DHChain, DHParams

KINDS = ("a", "alpha", "d", "theta", "beta")
PARAMETERIZATIONS = ("auto", "dh", "hayati")
AUTO_SIN_TOL = 0.05  # auto: Hayati rows where |sin(angle between axes)| is below this
HAYATI_SIN_TOL = 0.7071  # hayati: every consecutive pair within 45 degrees of parallel
FRAME_KEYS = ("x", "y", "z", "roll", "pitch", "yaw")
GROUPS = ("dh", "base", "tool", "offsets")
# for a table the measurement frame is link_0's pose (base) and the one marker is tool0 (tool)
TABLE_ALIASES = {"frame": "base", "markers": "tool"}
LENGTH_KINDS = ("a", "d", "x", "y", "z")


@dataclass(frozen=True)
class Parameter:
    """One scalar of the parameter vector.

    Attributes:
        name: ``a_3``, ``theta_1``, ``base.x``, ``tool.yaw`` ...
        group: ``dh``, ``base`` or ``tool``.
        kind: ``a``, ``alpha``, ``d``, ``theta``, ``beta`` or one of x, y, z, roll,
            pitch, yaw.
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
    """Parse ``--identify`` (``dh,base,tool,offsets`` in any combination) into groups.

    ``offsets`` are the joint zeros only (theta of a revolute row, d of a
    prismatic one); ``frame`` and ``markers`` are accepted as ``base`` and
    ``tool`` (for a table the measurement frame is base_link).

    Raises:
        RobokinError: An unknown or empty group list.
    """
    from robokin.errors import RobokinError

    items = text.split(",") if isinstance(text, str) else list(text)
    groups = []
    for item in items:
        item = TABLE_ALIASES.get(item.strip(), item.strip())
        if item not in GROUPS:
            valid = ", ".join(GROUPS + tuple(TABLE_ALIASES))
            raise RobokinError(f"unknown group {item!r}; valid: {valid}", source="--identify")
        if item not in groups:
            groups.append(item)
    if not groups:
        raise RobokinError("give at least one of dh, base, tool, offsets", source="--identify")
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
        # Row structure used by the FK (and by the identification Jacobian).
        self.dh = DHChain(table)
        self.parents, self.q_index = self.dh.parents, self.dh.q_index
        self.revolute, self.prismatic = self.dh.revolute, self.dh.prismatic
        self.chain = self.dh.path  # rows on the path link_0 -> link_N

    @property
    def size(self) -> int:
        """Length of the parameter vector (5 N + 12)."""
        return len(self.parameters)

    def index(self, kind: str, row: int = 0, group: str = "dh") -> int:
        """Index of a parameter in the vector."""
        if group == "dh":
            return KINDS.index(kind) * self.n_rows + row - 1
        return 5 * self.n_rows + (0 if group == "base" else 6) + FRAME_KEYS.index(kind)

    def candidates(self, groups: tuple[str, ...], hayati: tuple[int, ...] = ()) -> np.ndarray:
        """Boolean mask of the parameters in the given groups.

        Args:
            groups: ``dh``, ``base``, ``tool``.
            hayati: Rows parameterised with beta instead of d (Hayati rows);
                every other row's beta is not a candidate.
        """
        mask = np.array([p.group in groups for p in self.parameters])
        if "offsets" in groups:  # joint zeros only: theta of revolute, d of prismatic rows
            for i in self.table.active_rows:
                kind = "theta" if self.revolute[i - 1] else "d"
                mask[self.index(kind, i)] = True
        for i in range(1, self.n_rows + 1):
            hay = i in hayati
            mask[self.index("beta", i)] &= hay
            mask[self.index("d", i)] &= not hay or self.prismatic[i - 1]
        return mask

    def gamma_from_table(self, table: DHTable) -> np.ndarray:
        """The parameter vector of a table with this model's structure."""
        n = self.n_rows
        gamma = np.empty(5 * n + 12)
        for k, kind in enumerate(KINDS):
            gamma[k * n : (k + 1) * n] = [getattr(r, kind) for r in table.rows]
        gamma[5 * n : 5 * n + 3] = table.base.xyz
        gamma[5 * n + 3 : 5 * n + 6] = table.base.rpy
        gamma[5 * n + 6 : 5 * n + 9] = table.tool.xyz
        gamma[5 * n + 9 : 5 * n + 12] = table.tool.rpy
        return gamma

    def table_from_gamma(self, gamma: np.ndarray) -> DHTable:
        """The nominal table with the numbers of ``gamma`` (same name, rows, limits)."""
        from dataclasses import replace

        n = self.n_rows
        g = [float(v) for v in gamma]
        rows = [
            replace(
                r, a=g[i], alpha=g[n + i], d=g[2 * n + i], theta=g[3 * n + i], beta=g[4 * n + i]
            )
            for i, r in enumerate(self.table.rows)
        ]
        base = Pose(xyz=tuple(g[5 * n : 5 * n + 3]), rpy=tuple(g[5 * n + 3 : 5 * n + 6]))
        tool = Pose(xyz=tuple(g[5 * n + 6 : 5 * n + 9]), rpy=tuple(g[5 * n + 9 : 5 * n + 12]))
        return replace(self.table, rows=tuple(rows), base=base, tool=tool)

    def split(self, gamma: np.ndarray):
        """(a, alpha, d, theta, beta) arrays (N,), base (4, 4), tool (4, 4) of ``gamma``."""
        n = self.n_rows
        a, alpha, d, theta, beta = (gamma[k * n : (k + 1) * n] for k in range(5))
        base = T_from_xyz_rpy(gamma[5 * n : 5 * n + 3], gamma[5 * n + 3 : 5 * n + 6])
        tool = T_from_xyz_rpy(gamma[5 * n + 6 : 5 * n + 9], gamma[5 * n + 9 : 5 * n + 12])
        return a, alpha, d, theta, beta, base, tool

    def params(self, gamma: np.ndarray) -> DHParams:
        """The table numbers of ``gamma`` (the FK's input)."""
        a, alpha, d, theta, beta, base, tool = self.split(gamma)
        return DHParams(a, alpha, d, theta, beta, base, tool)

    def frames(self, gamma: np.ndarray, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World poses of every DH frame and of ``tool0``.

        Args:
            gamma: Parameter vector (5 N + 12,).
            Q: Active joint values (l, nq), SI.

        Returns:
            ``T`` (N + 1, l, 4, 4): poses of link_0 .. link_N in base_link;
            ``T_tool`` (l, 4, 4): pose of tool0 in base_link.
        """
        return self.dh.frames(self.params(gamma), Q)

    def tool_poses(self, gamma: np.ndarray, Q: np.ndarray) -> np.ndarray:
        """Poses (l, 4, 4) of tool0 in base_link for configurations Q (l, nq)."""
        return self.frames(gamma, Q)[1]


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


def hayati_rows(table: DHTable, parameterization: str = "auto") -> tuple[int, ...]:
    """Rows calibrated with Hayati's beta instead of d.

    A pair of consecutive moving rows (i, j = i + 1, row j hanging on row i)
    whose axes are (nearly) parallel is parameterised by the row that holds the
    transform between the two axes: row i in ``dh`` (z_{i-1} -> z_i), row j in
    ``mdh`` (z_i -> z_j). ``auto``: pairs with |sin angle| < AUTO_SIN_TOL, and
    rows that are already Hayati rows in the nominal table; ``hayati``: every
    such pair within 45 degrees of parallel, and the nominal Hayati rows;
    ``dh``: none (a nominal beta is then held at its value).

    Raises:
        RobokinError: An unknown parameterisation (the valid names are listed).
    """
    from robokin.errors import RobokinError

    if parameterization not in PARAMETERIZATIONS:
        raise RobokinError(
            f"unknown parameterization {parameterization!r}; valid: "
            + ", ".join(PARAMETERIZATIONS),
            source="--parameterization",
        )
    if parameterization == "dh":
        return ()
    tol = AUTO_SIN_TOL if parameterization == "auto" else HAYATI_SIN_TOL
    rows = {i for i, r in enumerate(table.rows, 1) if r.beta}
    for i, j, _angle in parallel_axes(table, tol):
        if j == i + 1 and table.rows[j - 1].parent == i:
            rows.add(i if table.convention == "dh" else j)
    return tuple(sorted(rows))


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
