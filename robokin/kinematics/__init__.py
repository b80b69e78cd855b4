"""Kinematics through Pinocchio: the Robot, FK, Jacobians, operational space, batch FK."""

from robokin.kinematics.opspace import (
    REPRESENTATIONS,
    ChoiceError,
    ReferenceNotFound,
    RepresentationNotFound,
)
from robokin.kinematics.robot import REFERENCES, JointLimitWarning, Robot

__all__ = [
    "REFERENCES",
    "REPRESENTATIONS",
    "ChoiceError",
    "JointLimitWarning",
    "ReferenceNotFound",
    "RepresentationNotFound",
    "Robot",
]
