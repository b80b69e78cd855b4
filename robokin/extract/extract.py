"""URDF serial chain -> DH table: choose the chain, read its axes, fit the frames.

The table's q is the chain's q: one entry per moving URDF joint between base
and tip, in chain order, with the same sign. Fixed joints are folded into the
neighbouring rows' constants (or into base and tool). Continuous joints get
limits [-pi, pi]. Mimic, floating and planar joints in the chain are rejected.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from robokin.dh.parse import LABEL_PATTERN, NAME_PATTERN
from robokin.dh.table import CONVENTIONS, DHTable
from robokin.errors import DescriptionError
from robokin.extract.dh_fit import Axis, table_from_axes
from robokin.extract.urdf_chain import UrdfTree, tree_from_urdf_file, tree_from_urdf_text


def _name(text: str) -> str:
    name = re.sub(r"[^A-Za-z0-9_]", "_", text)
    if not name or not name[0].isalpha():
        name = "robot_" + name
    name = name[:64]
    return name if NAME_PATTERN.fullmatch(name) else "robot"


def _limits(joint, source: str) -> tuple[float, float]:
    if joint.kind == "continuous":
        return -math.pi, math.pi
    lower, upper = joint.lower, joint.upper
    if lower is not None and upper is not None and lower < upper:
        return lower, upper
    if joint.kind == "revolute":  # URDF without a usable <limit>: a full turn
        return -math.pi, math.pi
    raise DescriptionError(
        "a prismatic joint needs <limit lower upper> with lower < upper (a DH table "
        "row must give its stroke)",
        source=source,
        where=f"joint {joint.name!r}",
    )


def table_from_tree(
    tree: UrdfTree,
    base: str | None = None,
    tip: str | None = None,
    convention: str = "dh",
    name: str | None = None,
) -> DHTable:
    """Extract the DH table of the chain from ``base`` to ``tip``.

    Args:
        tree: The parsed URDF.
        base: Base link (default: the root).
        tip: Tip link (default: the deepest leaf below base, if unique).
        convention: ``dh`` (standard) or ``mdh`` (modified, Craig).
        name: Table name (default: the URDF robot name, made a valid name).

    Returns:
        The table; its ``base_link`` is the URDF's base link, its ``tool0`` the
        tip link, and its q the chain's moving joints in order, same sign.

    Raises:
        FrameNotFound: Unknown base or tip link (the links are listed).
        DescriptionError: No chain from base to tip, no moving joint on it,
            an ambiguous default tip, or a mimic/floating/planar joint on it.
    """
    source = tree.source
    if convention not in CONVENTIONS:
        raise DescriptionError(f"unknown convention {convention!r}; valid: dh, mdh", source=source)
    base = tree.root if base is None else base
    tree.check_link(base, "--base")
    if tip is not None:
        tree.check_link(tip, "--tip")
    tip = tree.default_tip(base) if tip is None else tip
    chain = tree.path(base, tip)
    T = np.eye(4)
    axes = []
    for joint in chain:
        where = f"joint {joint.name!r}"
        if joint.mimic is not None:
            raise DescriptionError(
                f"mimics joint {joint.mimic!r}: a DH table has independent joints only; "
                "choose a tip that does not pass through a mimic joint",
                source=source,
                where=where,
            )
        if joint.kind in ("floating", "planar"):
            raise DescriptionError(
                f"a {joint.kind} joint has more than one degree of freedom; a DH row has one",
                source=source,
                where=where,
            )
        T = T @ joint.origin
        if joint.is_moving:
            lower, upper = _limits(joint, source)
            label = joint.name if LABEL_PATTERN.fullmatch(joint.name) else None
            axes.append(
                Axis(
                    point=T[:3, 3].copy(),
                    direction=T[:3, :3] @ joint.axis,
                    joint="prismatic" if joint.kind == "prismatic" else "revolute",
                    lower=lower,
                    upper=upper,
                    label=label,
                )
            )
    if not axes:
        raise DescriptionError(f"no moving joint between {base!r} and {tip!r}", source=source)
    labels = [a.label for a in axes if a.label]
    if len(set(labels)) != len(labels) or "base" in labels:
        axes = [Axis(a.point, a.direction, a.joint, a.lower, a.upper) for a in axes]
    continuous = [j.name for j in chain if j.kind == "continuous"]
    text = (
        f"Extracted by robokin dh-from-urdf from {Path(source).name}, base {base}, tip {tip}"
        f" ({convention}); q = URDF joints {', '.join(j.name for j in chain if j.is_moving)}."
    )
    if continuous:
        text += f" Continuous joints given limits [-pi, pi]: {', '.join(continuous)}."
    return table_from_axes(
        _name(name or tree.name), convention, axes, T, description=text, source=source
    )


def table_from_urdf(
    path: str | Path,
    base: str | None = None,
    tip: str | None = None,
    convention: str = "dh",
    name: str | None = None,
) -> DHTable:
    """Extract a DH table from a URDF file (see :func:`table_from_tree`)."""
    return table_from_tree(tree_from_urdf_file(path), base, tip, convention, name)


def table_from_urdf_text(
    text: str,
    base: str | None = None,
    tip: str | None = None,
    convention: str = "dh",
    name: str | None = None,
    source: str = "<urdf>",
) -> DHTable:
    """Extract a DH table from URDF text (see :func:`table_from_tree`)."""
    return table_from_tree(tree_from_urdf_text(text, source), base, tip, convention, name)
