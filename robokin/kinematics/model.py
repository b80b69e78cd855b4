"""The frozen kinematic model of a robot's base -> tool chain: joint axes as lines, placements.

:func:`kinematic_model` reads it from the Pinocchio model (so a robot from a
DH table, through its URDF, and a foreign URDF give the same description):
for each joint of the chain, in order from the base, its kind, its axis as a
line at q = 0 in the base frame (a point on it and a unit direction), its
fixed placement in the previous joint's frame, the column of q that drives
it and its limits; then the tool frame's placement in the last joint's frame.
The DH table is kept beside it when the robot was built from one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robokin.dh.table import DHTable
from robokin.kinematics.tree import PRISMATIC


@dataclass(frozen=True)
class KinematicModel:
    """A robot's base -> tool chain (K joints), SI units, base frame = the robot's world.

    Attributes:
        base: The base frame's name (the URDF's root link).
        tool: The tool frame's name (the robot's default frame).
        joint_names: The K joints of the chain, base to tool.
        kinds: ``revolute`` or ``prismatic`` per joint.
        columns: (K,) column of q driving each joint.
        axis_points: (K, 3) a point of each joint axis at q = 0 [m].
        axis_directions: (K, 3) unit direction of each axis at q = 0.
        placements: (K, 4, 4) fixed placement of each joint in the previous one's frame.
        T_joint_tool: (4, 4) the tool frame in the last joint's frame (the base if K = 0).
        lower: (K,) lower limits [rad or m].
        upper: (K,) upper limits [rad or m].
        table: The DH table, or None.

    """

    base: str
    tool: str
    joint_names: tuple[str, ...]
    kinds: tuple[str, ...]
    columns: np.ndarray
    axis_points: np.ndarray
    axis_directions: np.ndarray
    placements: np.ndarray
    T_joint_tool: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    table: DHTable | None = None


def _transform(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


def kinematic_model(robot, frame: str | None = None) -> KinematicModel:
    """The :class:`KinematicModel` of ``robot``'s chain to ``frame`` (default: its tool).

    Raises:
        RobokinError: A joint on the path is not a one-DoF joint driven by q.

    """
    frame = robot.default_frame if frame is None else frame
    chain = robot.chain(frame)
    tree = robot.qmap.tree
    fid = robot.frame_id(frame)
    path = tree.support.get(robot.model.frames[fid].parentJoint, [])
    R, p = np.eye(3), np.zeros(3)
    points, directions, placements = [], [], []
    for k in range(len(chain.kind)):
        p = p + R @ chain.p[k]
        R = R @ chain.R[k]
        points.append(p.copy())
        directions.append(R @ chain.axis[k])
        placements.append(_transform(chain.R[k], chain.p[k]))
    names = tuple(robot.model.names[j] for j in path)
    column_of = {name: k for k, name in enumerate(robot.joint_names)}
    lo, hi = robot.lower, robot.upper
    free = (-np.inf, np.inf)  # a passive joint of a closed chain: not limited by q
    limits = [(lo[column_of[n]], hi[column_of[n]]) if n in column_of else free for n in names]
    arrays = {
        "columns": np.array(chain.column, dtype=np.int64),
        "axis_points": np.array(points).reshape(-1, 3),
        "axis_directions": np.array(directions).reshape(-1, 3),
        "placements": np.array(placements).reshape(-1, 4, 4),
        "T_joint_tool": _transform(chain.R_frame, chain.p_frame),
        "lower": np.array([a for a, _ in limits], dtype=float),
        "upper": np.array([b for _, b in limits], dtype=float),
    }
    for value in arrays.values():
        value.setflags(write=False)
    return KinematicModel(
        base=robot.model.frames[1].name if len(robot.model.frames) > 1 else "universe",
        tool=frame,
        joint_names=names,
        kinds=tuple("prismatic" if kind == PRISMATIC else "revolute" for kind in chain.kind),
        table=robot.table,
        **arrays,
    )


__all__ = ["KinematicModel", "kinematic_model"]
