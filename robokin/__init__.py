"""robokin: DH tables to verified xacro/URDF, Pinocchio kinematics and more.

>>> import robokin
>>> robot = robokin.load("stanford")   # doctest: +SKIP
"""

from robokin.errors import (
    ChoiceError,
    ConvergenceError,
    DescriptionError,
    FrameNotFound,
    JointError,
    MeasurementError,
    NotSupported,
    RobokinError,
    SingularityError,
    TableError,
    TargetError,
)

__version__ = "0.1.0"


def load(source, base: str | None = None, tip: str | None = None, strict: bool = False):
    """Load a robot from a catalog name, a table file or a URDF file.

    Args:
        source: Catalog name, table file, URDF file or DHTable.
        base: A foreign URDF's base link (default: its root link).
        tip: The tool link, the default frame (default: ``tool0``, else a
            link named like an end effector, else the end of the longest
            chain without gripper joints; :mod:`robokin.kinematics.tip`).
        strict: Out-of-limit joint values raise instead of warning.

    Returns:
        A :class:`robokin.robot.Robot`.

    """
    from robokin.robot import Robot

    return Robot.load(source, strict=strict, base=base, tip=tip)


__all__ = [
    "ChoiceError",
    "ConvergenceError",
    "DescriptionError",
    "FrameNotFound",
    "JointError",
    "MeasurementError",
    "NotSupported",
    "TargetError",
    "RobokinError",
    "SingularityError",
    "TableError",
    "load",
]
