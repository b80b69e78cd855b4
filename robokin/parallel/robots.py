"""Robots travel to workers as a small picklable spec and are rebuilt once per process."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

_CACHE: dict[str, object] = {}


@dataclass(frozen=True)
class RobotSpec:
    """What a worker needs to rebuild a robot: its DH table, or its URDF text.

    Attributes:
        key: A digest of the URDF text and tip (the process-cache key).
        table: The DH table (frozen dataclass) or None.
        urdf: The URDF text when there is no table, else None.
        source: The robot's source (error messages).
        tip: The robot's default frame (its tool link).
        kind: The robot's class (the facade or the model under it).
    """

    key: str
    table: object | None
    urdf: str | None
    source: str | None
    tip: str | None = None
    kind: type | None = None


def spec_from_robot(robot) -> RobotSpec:
    """The spec of ``robot``; the robot itself is cached for in-process tasks."""
    key = hashlib.sha256(f"{robot.urdf}\0{robot.default_frame}".encode()).hexdigest()
    _CACHE.setdefault(key, robot)
    table = robot.table
    urdf = None if table is not None else robot.urdf
    return RobotSpec(key, table, urdf, robot.source, robot.default_frame, type(robot))


def robot_from_spec(spec: RobotSpec):
    """The robot of ``spec``, built at most once per process."""
    robot = _CACHE.get(spec.key)
    if robot is None:
        from robokin.kinematics import RobotModel

        Robot = spec.kind or RobotModel  # noqa: N806
        if spec.table is not None:
            robot = Robot.from_table(spec.table, tip=spec.tip)
        else:
            robot = Robot(spec.urdf, source=spec.source, tip=spec.tip)
        _CACHE[spec.key] = robot
    return robot


__all__ = ["RobotSpec", "robot_from_spec", "spec_from_robot"]
