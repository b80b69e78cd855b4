"""The loops of a closed chain, as a table or a URDF describes them.

A table lists its loops and passive rows (contract section 1); a URDF robokin
wrote records them as ``<robokin_loop>`` and ``<robokin_passive>`` children of
``<robot>`` (tags in :mod:`robokin.names`). Both are read here into
:class:`LoopSpec` records and joint names, which the factory hands to the
loop-closure q-map (:mod:`robokin.kinematics.loops`).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass

import pinocchio as pin

from robokin import names
from robokin.dh.table import DHTable
from robokin.errors import DescriptionError
from robokin.kinematics.joints import JointMap
from robokin.limits import MAX_LOOPS

LOOP_TAG, PASSIVE_TAG = names.LOOP_TAG, names.PASSIVE_TAG


@dataclass(frozen=True)
class LoopSpec:
    """One loop closure on the Pinocchio model.

    Attributes:
        frame_a: Name of the first frame (e.g. ``link_3``).
        frame_b: Name of the second frame (e.g. ``link_4``).
        label: How the loop is named in messages (the table's frame names).

    """

    frame_a: str
    frame_b: str
    label: str


def _row_label(table: DHTable, index: int) -> str:
    if index == 0:
        return "base"
    return table.rows[index - 1].label or str(index)


def specs_from_table(table: DHTable) -> tuple[list[str], list[str], list[LoopSpec]]:
    """Active joint names, passive joint names and loops of a closed-chain table."""
    active = [names.joint(i) for i in table.active_rows]
    passive = [names.joint(i) for i in table.passive_rows]
    loops = []
    for k, loop in enumerate(table.loops, 1):
        a, b = loop.frames
        label = (
            f"loop {k} (frames {_row_label(table, a)!s} and {_row_label(table, b)!s}:"
            f" {names.link(a)}, {names.link(b)})"
        )
        loops.append(LoopSpec(names.link(a), names.link(b), label))
    return active, passive, loops


def loop_records_from_urdf(
    urdf: str, source: str | None = None
) -> tuple[list[str], list[LoopSpec]]:
    """Read the passive joints and loops recorded in a URDF robokin wrote.

    robokin writes ``<robokin_loop frame_a="link_3" frame_b="link_4"/>`` and
    ``<robokin_passive joint="joint_2"/>`` as children of ``<robot>``; URDF
    parsers ignore them.

    Returns:
        (passive joint names, loops); both empty for a URDF without loops.

    """
    if LOOP_TAG not in urdf:
        return [], []
    try:
        root = ET.fromstring(urdf)
    except ET.ParseError as err:
        raise DescriptionError(f"not valid XML: {err}", source=source) from err
    loops, passive = [], []
    if len(root.findall(LOOP_TAG)) > MAX_LOOPS:
        raise DescriptionError(f"more than {MAX_LOOPS} <{LOOP_TAG}> records", source=source)
    for k, element in enumerate(root.findall(LOOP_TAG), 1):
        a, b = element.get("frame_a"), element.get("frame_b")
        if not a or not b or a == b:
            raise DescriptionError(
                f"<{LOOP_TAG}> {k} needs two different frames frame_a, frame_b", source=source
            )
        loops.append(LoopSpec(a, b, f"loop {k} (frames {a}, {b})"))
    for element in root.findall(PASSIVE_TAG):
        name = element.get("joint")
        if not name:
            raise DescriptionError(f"<{PASSIVE_TAG}> needs a joint", source=source)
        passive.append(name)
    return passive, loops


def active_joints_from_urdf(model: pin.Model, passive: list[str], source: str | None) -> JointMap:
    """The active joints of a closed-chain URDF: every other one-DoF joint, in row order."""
    rows = {}
    for j in range(1, model.njoints):
        name = model.names[j]
        if name in passive or model.nvs[j] == 0:
            continue
        row = names.row_of_joint(name)
        if row is None or model.nqs[j] != 1:
            raise DescriptionError(
                f"closed chain: active joint {name!r} must be a one-"
                "coordinate joint named joint_<row>",
                source=source,
            )
        rows[row] = name
    return JointMap.of_joints(model, [rows[r] for r in sorted(rows)], source=source)


__all__ = ["LoopSpec", "active_joints_from_urdf", "loop_records_from_urdf", "specs_from_table"]
