"""A serial chain read from a URDF: its joints between two links.

Only the kinematic part of the URDF is read (links, joints, origins, axes,
limits, mimic tags), with :mod:`xml.etree.ElementTree`; nothing in the file is
evaluated.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from robokin.description.model_io import check_urdf_text
from robokin.dh.transforms import T_from_xyz_rpy
from robokin.errors import DescriptionError, FrameNotFound
from robokin.limits import MAX_URDF_BYTES
from robokin.textfile import read_text

JOINT_KINDS = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")


@dataclass(frozen=True)
class UrdfJoint:
    """One URDF joint, SI units.

    Attributes:
        name: Joint name.
        kind: URDF type (revolute, continuous, prismatic, fixed, floating, planar).
        parent: Parent link name.
        child: Child link name.
        origin: (4, 4) pose of the joint frame in the parent link.
        axis: Unit axis in the joint frame (URDF default x).
        lower: Lower limit, or None when the URDF gives none.
        upper: Upper limit, or None.
        mimic: Name of the joint this one mimics, or None.
    """

    name: str
    kind: str
    parent: str
    child: str
    origin: np.ndarray
    axis: np.ndarray
    lower: float | None = None
    upper: float | None = None
    mimic: str | None = None

    @property
    def is_moving(self) -> bool:
        """Whether the joint has one degree of freedom (revolute, continuous, prismatic)."""
        return self.kind in ("revolute", "continuous", "prismatic")


@dataclass(frozen=True)
class UrdfTree:
    """The links and joints of a URDF.

    Attributes:
        name: The robot name.
        links: Link names, in file order.
        joints: Joint by child link name (a tree has one parent joint per link).
        source: The file, for error messages.
    """

    name: str
    links: tuple[str, ...]
    joints: dict[str, UrdfJoint]
    source: str

    @property
    def root(self) -> str:
        """The root link (no parent joint)."""
        return next(link for link in self.links if link not in self.joints)

    @cached_property
    def _children(self) -> dict[str, list[UrdfJoint]]:
        """Child joints of every link, in file order (built once: linear)."""
        out: dict[str, list[UrdfJoint]] = {link: [] for link in self.links}
        for joint in self.joints.values():
            out[joint.parent].append(joint)
        return out

    def children(self, link: str) -> list[UrdfJoint]:
        """Joints whose parent is ``link``, in file order."""
        return list(self._children.get(link, ()))

    def check_link(self, link: str, option: str) -> None:
        """Raise FrameNotFound (listing the links) unless ``link`` exists."""
        if link not in self.links:
            shown = ", ".join(self.links[:50]) + (" ..." if len(self.links) > 50 else "")
            raise FrameNotFound(f"no link {link!r} ({option}); valid: {shown}", source=self.source)

    def path(self, base: str, tip: str) -> list[UrdfJoint]:
        """Joints from ``base`` down to ``tip`` (``base`` must be an ancestor of ``tip``)."""
        out = []
        link = tip
        while link != base:
            joint = self.joints.get(link)
            if joint is None or len(out) > len(self.links):
                below = self.descendants(base)
                shown = ", ".join(below[:50]) + (" ..." if len(below) > 50 else "")
                raise DescriptionError(
                    f"no chain from {base!r} to {tip!r}: {tip!r} is not below {base!r} "
                    f"(links below {base!r}: {shown or 'none'})",
                    source=self.source,
                )
            out.append(joint)
            link = joint.parent
        return out[::-1]

    def descendants(self, link: str) -> list[str]:
        """Links below ``link``, depth first (an explicit stack: no recursion)."""
        out: list[str] = []
        seen = {link}
        stack = list(reversed(self._children.get(link, ())))
        while stack:
            joint = stack.pop()
            if joint.child in seen:  # a cycle: stop instead of looping
                continue
            seen.add(joint.child)
            out.append(joint.child)
            stack.extend(reversed(self._children.get(joint.child, ())))
        return out

    def default_tip(self, base: str) -> str:
        """The deepest leaf below ``base`` (most moving joints, then most joints).

        One pass over the subtree (linear also for wide trees).

        Raises:
            DescriptionError: No link below ``base``, or several leaves tie (they are listed).
        """
        depth = {base: (0, 0)}
        leaves = []
        for link in self.descendants(base):  # parents come before their children
            joint = self.joints[link]
            moving, total = depth[joint.parent]
            depth[link] = (moving + joint.is_moving, total + 1)
            if not self._children.get(link):
                leaves.append(link)
        if not leaves:
            raise DescriptionError(f"link {base!r} has no links below it", source=self.source)
        best = max(depth[leaf] for leaf in leaves)
        deepest = [leaf for leaf in leaves if depth[leaf] == best]
        if len(deepest) > 1:
            shown = ", ".join(leaves[:50]) + (" ..." if len(leaves) > 50 else "")
            raise DescriptionError(
                f"the tree below {base!r} has several deepest leaves "
                f"({', '.join(deepest[:20])}); choose one with --tip (all leaves: {shown})",
                source=self.source,
            )
        return deepest[0]


def _floats(text: str | None, n: int, default: tuple[float, ...], where: str, source: str):
    if text is None:
        return np.array(default, dtype=float)
    try:
        values = [float(v) for v in text.split()]
    except ValueError as err:
        raise DescriptionError(f"not numbers: {text[:60]!r}", source=source, where=where) from err
    if len(values) != n or not all(math.isfinite(v) for v in values):
        raise DescriptionError(
            f"expected {n} finite numbers, got {text[:60]!r}", source=source, where=where
        )
    return np.array(values)


def _limit(element, key: str, where: str, source: str) -> float | None:
    if element is None or element.get(key) is None:
        return None
    return float(_floats(element.get(key), 1, (0.0,), f"{where} limit {key}", source)[0])


def tree_from_urdf_text(text: str, source: str = "<urdf>") -> UrdfTree:
    """Parse URDF text into a :class:`UrdfTree`.

    Raises:
        DescriptionError: Not XML, not a ``<robot>``, a joint without parent or
            child, an unknown link, a link with two parents, a cycle, a zero axis.
    """
    check_urdf_text(text, source)  # size, counts, axes and origins
    try:
        root = ET.fromstring(text)
    except ET.ParseError as err:
        raise DescriptionError(f"not XML: {err}", source=source) from err
    if root.tag != "robot":
        raise DescriptionError(
            f"not a URDF: the root element is <{root.tag}>, not <robot>", source=source
        )
    links = tuple(el.get("name") for el in root.findall("link"))
    if not links or any(not name for name in links):
        raise DescriptionError("no named <link> in the URDF", source=source)
    if len(set(links)) != len(links):
        raise DescriptionError("two links have the same name", source=source)
    joints: dict[str, UrdfJoint] = {}
    for el in root.findall("joint"):
        name = el.get("name") or "?"
        where = f"joint {name!r}"
        kind = el.get("type")
        if kind not in JOINT_KINDS:
            raise DescriptionError(
                f"unknown joint type {kind!r}; valid: {', '.join(JOINT_KINDS)}",
                source=source,
                where=where,
            )
        parent_el, child_el = el.find("parent"), el.find("child")
        if parent_el is None or child_el is None:
            raise DescriptionError("joint without <parent> or <child>", source=source, where=where)
        parent, child = parent_el.get("link"), child_el.get("link")
        for link in (parent, child):
            if link not in links:
                raise DescriptionError(f"unknown link {link!r}", source=source, where=where)
        if child in joints:
            raise DescriptionError(
                f"link {child!r} has two parent joints", source=source, where=where
            )
        origin_el = el.find("origin")
        xyz = _floats(
            None if origin_el is None else origin_el.get("xyz"),
            3,
            (0, 0, 0),
            f"{where} origin xyz",
            source,
        )
        rpy = _floats(
            None if origin_el is None else origin_el.get("rpy"),
            3,
            (0, 0, 0),
            f"{where} origin rpy",
            source,
        )
        axis_el = el.find("axis")
        axis = _floats(
            None if axis_el is None else axis_el.get("xyz"), 3, (1, 0, 0), f"{where} axis", source
        )
        norm = math.sqrt(math.fsum(float(a) * float(a) for a in axis))  # no overflow warning
        if kind in ("revolute", "continuous", "prismatic") and norm < 1e-12:
            raise DescriptionError("zero joint axis", source=source, where=where)
        limit_el = el.find("limit")
        mimic_el = el.find("mimic")
        joints[child] = UrdfJoint(
            name=name,
            kind=kind,
            parent=parent,
            child=child,
            origin=T_from_xyz_rpy(xyz, rpy),
            axis=axis / norm if 0 < norm < math.inf else axis,
            lower=_limit(limit_el, "lower", where, source),
            upper=_limit(limit_el, "upper", where, source),
            mimic=None if mimic_el is None else (mimic_el.get("joint") or "?"),
        )
    roots = [link for link in links if link not in joints]
    if len(roots) != 1:
        raise DescriptionError(
            f"expected one root link, found {len(roots)}"
            + (f" ({', '.join(roots[:10])})" if roots else " (the joints form a cycle)"),
            source=source,
        )
    tree = UrdfTree(name=root.get("name") or "robot", links=links, joints=joints, source=source)
    reached = {tree.root, *tree.descendants(tree.root)}
    if len(reached) != len(links):
        raise DescriptionError("the joints form a cycle", source=source)
    return tree


def tree_from_urdf_file(path: str | Path) -> UrdfTree:
    """Read a URDF file into a :class:`UrdfTree` (see :func:`tree_from_urdf_text`).

    Raises:
        DescriptionError: Missing, unreadable, too large, or not a URDF.
    """
    source = str(path)
    text = read_text(path, DescriptionError, MAX_URDF_BYTES)
    return tree_from_urdf_text(text, source=source)
