"""Kinematics through Pinocchio: the Robot, FK, Jacobians, operational space, batch FK.

The layer under every algorithm: it imports nothing from ``ik``, ``analysis``,
``calibration``, ``viewer``, ``parallel`` or ``cli`` (the facade users get,
:class:`robokin.robot.Robot`, sits on top).

Layout: ``robot.py`` (:class:`RobotModel`), ``factory.py`` (loading: picks the joint
map and q-map; models come from :mod:`robokin.description.model_io`), ``joints.py``
(:class:`JointMap`, the q checks), ``qmap.py`` (:class:`QMap`,
:class:`OpenChain`), ``loops.py`` (:class:`LoopClosure`, :class:`LoopSettings`),
``tree.py`` (:class:`Tree`, :class:`Chain`, the kind codes), ``engines.py``
(the batch-FK registry), ``opspace.py`` (ZYZ / RPY, analytic Jacobian).
"""

from robokin.kinematics.engines import ENGINE_NAMES, ENGINES
from robokin.kinematics.joints import LIMIT_TOL, MAX_ABS_Q, JointLimitWarning, JointMap
from robokin.kinematics.loops import LoopClosure, LoopSettings
from robokin.kinematics.opspace import (
    REPRESENTATIONS,
    ChoiceError,
    ReferenceNotFound,
    RepresentationNotFound,
)
from robokin.kinematics.qmap import OpenChain, QMap
from robokin.kinematics.robot import REFERENCES, RobotModel
from robokin.kinematics.tree import PRISMATIC, REV_X, REV_Y, REV_Z, REVOLUTE, Chain, Tree

__all__ = [
    "ENGINES",
    "ENGINE_NAMES",
    "LIMIT_TOL",
    "MAX_ABS_Q",
    "PRISMATIC",
    "REFERENCES",
    "REPRESENTATIONS",
    "REVOLUTE",
    "REV_X",
    "REV_Y",
    "REV_Z",
    "Chain",
    "ChoiceError",
    "JointLimitWarning",
    "JointMap",
    "LoopClosure",
    "LoopSettings",
    "OpenChain",
    "QMap",
    "ReferenceNotFound",
    "RepresentationNotFound",
    "RobotModel",
    "Tree",
]
