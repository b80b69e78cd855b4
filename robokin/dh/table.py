"""The DH table model: frozen value objects, always in SI units.

A :class:`DHTable` is what a table file (contract section 1) describes, after
parsing, unit conversion and validation. Rows are numbered 1..N as in the
notes; row ``i`` places DH frame ``i`` relative to the frame of its parent row
(frame 0 for the first row, or for any row whose parent is ``base``).

Standard DH (``convention="dh"``), one row:
    A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i) Ry(beta_i), joint axis z_{i-1}.
Modified DH (``convention="mdh"``, the notes' ZDH), one row:
    A_i = Rx(alpha_{i-1}) Ry(beta_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i), joint axis z_i.
For a revolute row theta_i = theta + q_i, for a prismatic row d_i = d + q_i.
beta is Hayati's parameter for (nearly) parallel consecutive axes (default 0:
the plain conventions); a row with a nonzero beta is a Hayati row.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np

Convention = Literal["dh", "mdh"]
JointType = Literal["revolute", "prismatic", "fixed"]
CONVENTIONS: tuple[str, ...] = ("dh", "mdh")
JOINT_TYPES: tuple[str, ...] = ("revolute", "prismatic", "fixed")


@dataclass(frozen=True)
class Pose:
    """A rigid transform as URDF writes it.

    Attributes:
        xyz: Translation [m].
        rpy: Roll, pitch, yaw [rad], R = Rz(yaw) Ry(pitch) Rx(roll).

    """

    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def matrix(self) -> np.ndarray:
        """Return the (4, 4) homogeneous matrix of this pose."""
        from robokin.dh.transforms import T_from_xyz_rpy

        return T_from_xyz_rpy(self.xyz, self.rpy)

    @property
    def is_identity(self) -> bool:
        """Whether the pose is exactly the identity."""
        return not any(self.xyz) and not any(self.rpy)


@dataclass(frozen=True)
class DHRow:
    """One row of a DH table, in SI units.

    Attributes:
        alpha: Link twist [rad] (alpha_i in dh, alpha_{i-1} in mdh).
        a: Link length [m] (a_i in dh, a_{i-1} in mdh).
        d: Link offset [m]; for a prismatic row the constant part of d_i.
        theta: Joint angle [rad]; for a revolute row the constant part of theta_i.
        joint: ``revolute``, ``prismatic`` or ``fixed``.
        lower: Lower limit of q_i ([rad] or [m]); None for a fixed row.
        upper: Upper limit of q_i ([rad] or [m]); None for a fixed row.
        label: The row's name in the table (e.g. ``"1'"``), or None.
        parent: Frame index this row hangs on (0 = frame 0, k = row k's frame).
        passive: True for a joint solved from loop closures, not given in q.
        beta: Hayati's twist about y [rad] (0 for a plain DH row).

    """

    alpha: float
    a: float
    d: float
    theta: float
    joint: JointType = "revolute"
    lower: float | None = None
    upper: float | None = None
    label: str | None = None
    parent: int = 0
    passive: bool = False
    beta: float = 0.0

    @property
    def is_moving(self) -> bool:
        """Whether the row has a revolute or prismatic joint."""
        return self.joint != "fixed"


@dataclass(frozen=True)
class Loop:
    """A loop closure: the origins of two DH frames coincide.

    Attributes:
        frames: The two frame indices (0..N) whose origins must coincide.

    """

    frames: tuple[int, int]


@dataclass(frozen=True)
class DHTable:
    """A whole DH table in SI units.

    Attributes:
        name: Robot name, ``[A-Za-z][A-Za-z0-9_]*``.
        convention: ``dh`` (standard) or ``mdh`` (modified, the notes' ZDH).
        rows: Rows 1..N (``rows[0]`` is row 1).
        base: Pose of frame 0 (``link_0``) in ``base_link``.
        tool: Pose of ``tool0`` in frame N (``link_N``).
        loops: Loop closures of a closed chain (empty for a tree).
        description: Free text carried along (sources, notes).
        source: Where the table came from (file path or catalog name), for errors.

    """

    name: str
    convention: Convention
    rows: tuple[DHRow, ...]
    base: Pose = field(default_factory=Pose)
    tool: Pose = field(default_factory=Pose)
    loops: tuple[Loop, ...] = ()
    description: str | None = None
    source: str | None = field(default=None, compare=False)

    @property
    def n_rows(self) -> int:
        """Number of rows N (frames 1..N)."""
        return len(self.rows)

    @property
    def active_rows(self) -> tuple[int, ...]:
        """Row numbers (1-based) of the joints given in q, in row order."""
        return tuple(i for i, r in enumerate(self.rows, 1) if r.is_moving and not r.passive)

    @property
    def passive_rows(self) -> tuple[int, ...]:
        """Row numbers (1-based) of the passive joints (closed chains)."""
        return tuple(i for i, r in enumerate(self.rows, 1) if r.is_moving and r.passive)

    @property
    def moving_rows(self) -> tuple[int, ...]:
        """Row numbers (1-based) of all revolute and prismatic joints."""
        return tuple(i for i, r in enumerate(self.rows, 1) if r.is_moving)

    @property
    def nq(self) -> int:
        """Number of active joint coordinates."""
        return len(self.active_rows)

    @property
    def is_closed_chain(self) -> bool:
        """Whether the table has loop closures."""
        return bool(self.loops)

    @property
    def is_serial(self) -> bool:
        """Whether every row hangs on the row above (a simple chain)."""
        return all(r.parent == i for i, r in enumerate(self.rows))

    def lower_limits(self) -> np.ndarray:
        """Lower limits of the active joints, shape (nq,), SI."""
        return np.array([self.rows[i - 1].lower for i in self.active_rows], dtype=float)

    def upper_limits(self) -> np.ndarray:
        """Upper limits of the active joints, shape (nq,), SI."""
        return np.array([self.rows[i - 1].upper for i in self.active_rows], dtype=float)

    def with_rows(self, rows: tuple[DHRow, ...] | list[DHRow]) -> DHTable:
        """Return a copy with other rows (same name, convention, frames)."""
        return replace(self, rows=tuple(rows))
