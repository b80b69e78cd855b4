"""Kinematics through Pinocchio: the Robot, FK, Jacobians."""

from robokin.kinematics.robot import Robot

__all__ = ["Robot"]
