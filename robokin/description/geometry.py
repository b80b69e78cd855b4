"""Visual primitives of a generated arm, and the inertials computed from them.

The layout (which link carries which shape) follows the DH structure so that a
viewer shows a recognisable arm: a cylinder housing along every revolute axis,
a box sleeve and ram for every prismatic joint, bars between successive frame
origins, a node sphere at every DH frame, and a red gripper-like tool marker.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robokin.dh.table import DHTable
from robokin.dh.transforms import rot_x, rot_z, rpy_from_R, trans

DENSITY = 1000.0  # [kg/m^3], a light solid; gives masses of a few kg for a 1 m arm
EPS = 1e-9
MATERIALS = {
    "robokin_base": (0.25, 0.25, 0.28, 1.0),
    "robokin_link_a": (0.20, 0.45, 0.80, 1.0),
    "robokin_link_b": (0.90, 0.60, 0.15, 1.0),
    "robokin_joint": (0.15, 0.15, 0.15, 1.0),
    "robokin_prismatic": (0.35, 0.70, 0.35, 1.0),
    "robokin_tool": (0.85, 0.10, 0.10, 1.0),
}


@dataclass(frozen=True)
class Shape:
    """One visual primitive in its link's frame.

    Attributes:
        kind: ``cylinder`` (along its local z), ``box`` or ``sphere``.
        size: Cylinder (radius, length); box (x, y, z); sphere (radius,) [m].
        T: (4, 4) pose of the shape's centre in the link frame.
        material: One of :data:`MATERIALS`.

    """

    kind: str
    size: tuple[float, ...]
    T: np.ndarray
    material: str

    @property
    def xyz(self) -> tuple[float, float, float]:
        """Centre [m]."""
        return tuple(float(v) for v in self.T[:3, 3])

    @property
    def rpy(self) -> tuple[float, float, float]:
        """Orientation [rad], URDF roll-pitch-yaw."""
        return rpy_from_R(self.T)

    def mass_properties(self) -> tuple[float, np.ndarray]:
        """Mass [kg] and inertia about the centre in the shape's frame [kg m^2]."""
        if self.kind == "cylinder":
            r, h = self.size
            m = DENSITY * np.pi * r * r * h
            i_xy = m * (3 * r * r + h * h) / 12.0
            return m, np.diag([i_xy, i_xy, m * r * r / 2.0])
        if self.kind == "box":
            x, y, z = self.size
            m = DENSITY * x * y * z
            return m, np.diag([y * y + z * z, x * x + z * z, x * x + y * y]) * m / 12.0
        (r,) = self.size
        m = DENSITY * 4.0 / 3.0 * np.pi * r**3
        return m, np.eye(3) * 0.4 * m * r * r


@dataclass(frozen=True)
class Inertial:
    """Mass [kg], centre of mass [m] and inertia about it [kg m^2] (link axes)."""

    mass: float
    com: tuple[float, float, float]
    inertia: np.ndarray


def inertial_from_shapes(shapes: list[Shape]) -> Inertial:
    """Combine the shapes' solid mass properties (parallel axis theorem)."""
    parts = [(s.mass_properties(), s.T) for s in shapes]
    mass = sum(m for (m, _), _ in parts)
    com = sum(m * T[:3, 3] for (m, _), T in parts) / mass
    inertia = np.zeros((3, 3))
    for (m, I_local), T in parts:
        R = T[:3, :3]
        r = T[:3, 3] - com
        inertia += R @ I_local @ R.T + m * (np.dot(r, r) * np.eye(3) - np.outer(r, r))
    return Inertial(mass=float(mass), com=tuple(float(v) for v in com), inertia=inertia)


def _frame_along(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Pose at the midpoint of p-q with z along q - p."""
    axis = (q - p) / np.linalg.norm(q - p)
    helper = np.array([1.0, 0, 0]) if abs(axis[0]) < 0.9 else np.array([0, 1.0, 0])
    x = np.cross(helper, axis)
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, :3] = np.column_stack([x, np.cross(axis, x), axis])
    T[:3, 3] = (p + q) / 2.0
    return T


class _Builder:
    """Collects the shapes of every link of a table."""

    def __init__(self, table: DHTable):
        self.table = table
        reach = sum(
            abs(r.a) + abs(r.d) + (r.upper if r.joint == "prismatic" else 0.0) for r in table.rows
        ) + float(np.linalg.norm(table.tool.xyz))
        self.s = float(np.clip(0.03 * max(reach, 0.1), 0.004, 0.06))  # housing radius [m]
        self.shapes: dict[str, list[Shape]] = {}

    def add(self, link: str, shape: Shape) -> None:
        self.shapes.setdefault(link, []).append(shape)

    def bar(self, link: str, p, q, material: str) -> None:
        p, q = np.asarray(p, float), np.asarray(q, float)
        length = float(np.linalg.norm(q - p))
        if length > EPS:
            self.add(link, Shape("cylinder", (0.55 * self.s, length), _frame_along(p, q), material))

    def node(self, link: str, material: str, T=None) -> None:
        self.add(link, Shape("sphere", (0.75 * self.s,), np.eye(4) if T is None else T, material))

    def housing(self, link: str, T: np.ndarray) -> None:
        self.add(link, Shape("cylinder", (self.s, 2.6 * self.s), T, "robokin_joint"))

    def sleeve(self, link: str, T: np.ndarray) -> None:
        size = (2.4 * self.s, 2.4 * self.s, 3.0 * self.s)
        self.add(link, Shape("box", size, T, "robokin_joint"))

    def ram(self, link: str, row, T_end: np.ndarray) -> None:
        """A box ram ending at T_end's origin, reaching back along -z (or +z)."""
        ends = (row.d + row.lower, row.d + row.upper)
        length = max(abs(ends[0]), abs(ends[1]), 3.0 * self.s)
        direction = -1.0 if sum(ends) >= 0 else 1.0
        T = T_end @ trans(z=direction * length / 2.0)
        self.add(link, Shape("box", (1.5 * self.s, 1.5 * self.s, length), T, "robokin_prismatic"))


def body_link(table: DHTable, i: int) -> str:
    """Name of the link that the moving joint of row ``i`` drives.

    In standard DH the joint axis is z_{i-1}, so the joint's child is an extra
    link ``body_i`` (frame i-1 turned by q_i) and ``link_i`` hangs on it by a
    fixed joint; in modified DH the child is ``link_i`` itself.
    """
    row = table.rows[i - 1]
    return f"body_{i}" if table.convention == "dh" and row.is_moving else f"link_{i}"


def shapes_from_table(table: DHTable) -> dict[str, list[Shape]]:
    """Visual shapes per link name (``base_link``, ``link_i``, ``body_i``, ``tool0``)."""
    b = _Builder(table)
    s = b.s
    b.add("base_link", Shape("cylinder", (2.4 * s, 0.8 * s), trans(z=-0.4 * s), "robokin_base"))
    b.bar("base_link", (0, 0, 0), table.base.xyz, "robokin_base")
    b.node("link_0", "robokin_base")
    n = table.n_rows
    for i, row in enumerate(table.rows, 1):
        color = "robokin_link_a" if i % 2 else "robokin_link_b"
        link, parent = f"link_{i}", f"link_{row.parent}"
        b.node(link, color)
        if table.convention == "dh":
            if row.joint == "fixed":
                A = rot_z(row.theta) @ trans(z=row.d) @ trans(x=row.a) @ rot_x(row.alpha)
                b.bar(link, (0, 0, 0), np.linalg.inv(A)[:3, 3], color)
                continue
            body = body_link(table, i)
            b.bar(link, (0, 0, 0), (-row.a, 0, 0), color)  # J_i origin is at -a x_i
            if row.joint == "revolute":
                b.housing(body, trans(z=-row.d))
                b.bar(body, (0, 0, -row.d), (0, 0, 0), color)
            else:
                b.sleeve(parent, rot_z(row.theta))
                b.ram(body, row, np.eye(4))
                b.node(body, "robokin_prismatic")
        else:
            if row.joint == "revolute":
                b.housing(link, np.eye(4))
            elif row.joint == "prismatic":
                b.sleeve(parent, rot_x(row.alpha) @ trans(x=row.a) @ rot_z(row.theta))
                b.ram(link, row, np.eye(4))
            # the parent draws the bar to this row's joint (modified DH: known in its frame)
            elbow = (row.a, 0.0, 0.0)
            b.bar(parent, (0, 0, 0), elbow, color)
            if row.joint != "prismatic":
                axis_point = (rot_x(row.alpha) @ trans(x=row.a) @ trans(z=row.d))[:3, 3]
                b.bar(parent, elbow, axis_point, color)
    tip = f"link_{n}"
    b.bar(tip, (0, 0, 0), table.tool.xyz, "robokin_tool")
    b.node("tool0", "robokin_tool")
    for y in (-1.0, 1.0):
        b.add(
            "tool0",
            Shape(
                "box", (0.5 * s, 0.4 * s, 1.8 * s), trans(y=y * 0.9 * s, z=0.9 * s), "robokin_tool"
            ),
        )
    return b.shapes
