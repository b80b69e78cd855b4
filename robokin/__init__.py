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
)

__version__ = "0.1.0"


def load(source):
    """Load a robot from a catalog name, a table file or a URDF file.

    Returns:
        A :class:`robokin.kinematics.Robot`.

    """
    from robokin.kinematics import Robot

    return Robot.load(source)


__all__ = [
    "ChoiceError",
    "ConvergenceError",
    "DescriptionError",
    "FrameNotFound",
    "JointError",
    "MeasurementError",
    "NotSupported",
    "RobokinError",
    "SingularityError",
    "TableError",
    "load",
]
