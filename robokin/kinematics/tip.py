"""Which part of a foreign URDF is the arm: its base link, its tool frame, the joints of q.

A URDF robokin did not write may describe a whole robot (a mobile base with
wheels, a head, a hand). :func:`select_arm` picks the serial arm in it:

- **base**: the given link, else the URDF's root link. With a base below the
  root, the robot is the subtree under that link (:func:`subtree_urdf`), so
  poses are in the base link's frame, as ``dh-from-urdf --base`` reads them.
- **tip** (the default tool frame), when none is given, the first rule that
  finds a link below the base:

  1. ``tool0``;
  2. a link named like a tool-centre point or end effector: a name token
     ``tcp``, ``ee``, ``eef``, ``end_effector`` / ``endeffector``
     (tokens are the name split at ``_``, ``-`` and ``.``);
  3. a link named like a tool mount: a token ``tool`` or ``flange``;
  4. the leaf that ends the longest chain (most moving joints, then most
     joints).

  Links past a gripper joint, and links named like fingers, are never
  candidates. Within a rule the deepest candidate wins (most moving joints,
  then most joints), the first in file order on a tie.
- **joints of q**: the moving joints on the path base -> tip, in path order,
  without mimic joints (driven by another joint). Every other joint (wheels,
  head, fingers) stays at Pinocchio's neutral value.

A gripper joint is a moving joint that mimics another or whose name or child
link contains ``finger``, ``gripper``, ``thumb``, ``knuckle``, ``claw``,
``jaw``, or has a token ``hand`` (TIAGo's ``hand_index_joint``).
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass

from robokin.errors import DescriptionError, FrameNotFound
from robokin.extract.urdf_chain import UrdfJoint, UrdfTree

#: A tool frame by convention (ROS-Industrial).
TOOL0 = "tool0"
#: Name tokens of a tool-centre point or end effector (rule 2).
END_EFFECTOR_TOKENS = frozenset({"tcp", "ee", "eef", "endeffector", "end_effector"})
#: Name tokens of a tool mount (rule 3).
TOOL_TOKENS = frozenset({"tool", "flange"})
#: Substrings of the name of a gripper joint or finger link.
GRIPPER_PATTERN = re.compile(r"finger|gripper|thumb|knuckle|claw|jaw", re.IGNORECASE)
_SPLIT = re.compile(r"[_\-.]+")


@dataclass(frozen=True)
class ArmSelection:
    """The arm chosen in a URDF.

    Attributes:
        base: The base link (poses are in its frame).
        tip: The tool link (the robot's default frame).
        joints: The joints of q, base to tip.

    """

    base: str
    tip: str
    joints: tuple[str, ...]


def tokens(name: str) -> set[str]:
    """Lower-case tokens of a name, with each pair of neighbours joined by ``_`` too."""
    parts = [p for p in _SPLIT.split(name.lower()) if p]
    return {*parts, *(f"{a}_{b}" for a, b in zip(parts, parts[1:], strict=False))}


def is_gripper_joint(joint: UrdfJoint) -> bool:
    """Whether a joint moves a gripper or a finger (see the module docstring)."""
    if not joint.is_moving:
        return False
    if joint.mimic is not None:
        return True
    text = f"{joint.name} {joint.child}"
    return bool(GRIPPER_PATTERN.search(text)) or "hand" in tokens(joint.name)


def _depths(tree: UrdfTree, base: str) -> dict[str, tuple[int, int]]:
    """(moving joints, joints) from ``base`` of every link reached without a gripper joint."""
    depth = {base: (0, 0)}
    for link in tree.descendants(base):  # parents come before their children
        joint = tree.joints[link]
        if joint.parent not in depth or is_gripper_joint(joint):
            continue
        if GRIPPER_PATTERN.search(link):
            continue
        moving, total = depth[joint.parent]
        depth[link] = (moving + joint.is_moving, total + 1)
    return depth


def default_tip(tree: UrdfTree, base: str) -> str:
    """The default tool link below ``base`` (rules 1-4 of the module docstring)."""
    depth = _depths(tree, base)
    below = [link for link in tree.descendants(base) if link in depth]
    if not below:
        return base
    rules = (
        lambda link: link == TOOL0,
        lambda link: bool(tokens(link) & END_EFFECTOR_TOKENS),
        lambda link: bool(tokens(link) & TOOL_TOKENS),
        lambda link: not any(j.child in depth for j in tree.children(link)),
    )
    for rule in rules:
        found = [link for link in below if rule(link)]
        if found:
            best = max(depth[link] for link in found)
            return next(link for link in found if depth[link] == best)
    return below[-1]  # not reached: a subtree always has a leaf


def select_arm(tree: UrdfTree, base: str | None = None, tip: str | None = None) -> ArmSelection:
    """The base, tip and joints of q of the arm in ``tree`` (module docstring).

    Raises:
        FrameNotFound: ``base`` or ``tip`` is not a link (the links are listed).
        DescriptionError: ``tip`` is not below ``base``, or a floating or
            planar joint lies between them.

    """
    if base is None:
        base = tree.root
    tree.check_link(base, "--base")
    if tip is None:
        tip = default_tip(tree, base)
    tree.check_link(tip, "--tip")
    path = tree.path(base, tip)
    multi = [j for j in path if j.kind in ("floating", "planar")]
    if multi:
        raise DescriptionError(
            f"joint {multi[0].name!r} ({multi[0].kind}) lies between {base!r} and {tip!r}: "
            "the arm may have revolute, continuous, prismatic and fixed joints; choose a "
            "--base below it",
            source=tree.source,
        )
    joints = tuple(j.name for j in path if j.is_moving and j.mimic is None)
    return ArmSelection(base, tip, joints)


def subtree_urdf(text: str, tree: UrdfTree, base: str) -> str:
    """The URDF text of the links below ``base`` (``base`` becomes the root link).

    Raises:
        FrameNotFound: ``base`` is not a link.

    """
    if base == tree.root:
        return text
    if base not in tree.links:
        raise FrameNotFound(f"no link {base!r}", source=tree.source)
    keep = {base, *tree.descendants(base)}
    root = ET.fromstring(text)
    for el in list(root):
        if el.tag == "link" and el.get("name") not in keep:
            root.remove(el)
        elif el.tag == "joint":
            parent, child = el.find("parent"), el.find("child")
            if parent.get("link") not in keep or child.get("link") not in keep:
                root.remove(el)
    return ET.tostring(root, encoding="unicode")


__all__ = [
    "END_EFFECTOR_TOKENS",
    "GRIPPER_PATTERN",
    "TOOL0",
    "TOOL_TOKENS",
    "ArmSelection",
    "default_tip",
    "is_gripper_joint",
    "select_arm",
    "subtree_urdf",
]
