"""Loading robots: the one place that chooses a robot's joint map and q-map.

- A table with ``loops`` (or a URDF with ``<robokin_loop>`` records) gets a
  :class:`~robokin.kinematics.loops.LoopClosure` q-map whose q lists the active
  joints in row order.
- Any other table gets an :class:`~robokin.kinematics.qmap.OpenChain` over its
  active joints ``joint_i`` in row order, with the table's limits.
- Any other URDF gets an OpenChain over its one-DoF joints in Pinocchio's order.

A new kind of robot plugs in here: a new q-map built in :func:`assemble`.
"""

from __future__ import annotations

from pathlib import Path

from robokin import names, robots_by_name
from robokin.description.model_io import model_from_urdf
from robokin.description.urdf import urdf_from_table
from robokin.dh.table import DHTable
from robokin.errors import DescriptionError
from robokin.kinematics.joints import JointMap
from robokin.kinematics.qmap import OpenChain
from robokin.limits import MAX_URDF_BYTES
from robokin.sources import is_urdf, table_from_source
from robokin.textfile import read_text


def assemble(urdf: str, table: DHTable | None = None, source: str | None = None):
    """The Pinocchio model, joint map and q-map of a URDF (and its table, if known).

    Returns:
        (model, joints, qmap, table): ``table`` is None for a URDF without one.

    Raises:
        DescriptionError: Pinocchio cannot read the URDF, or a joint is missing
            or has more than one DoF.

    """
    model = model_from_urdf(urdf, source)
    if table is not None and not table.loops:
        joints = JointMap.of_joints(
            model,
            [names.joint(i) for i in table.active_rows],
            table.lower_limits(),
            table.upper_limits(),
            source=source,
        )
        return model, joints, OpenChain(model, joints), table
    closed = table is not None or f"<{names.LOOP_TAG}" in urdf
    if not closed:
        return model, *_open(model, source), None
    from robokin.kinematics import loop_specs, loops  # the loop-closure q-map: closed chains only

    if table is not None:
        active, passive, specs = loop_specs.specs_from_table(table)
        joints = JointMap.of_joints(
            model, active, table.lower_limits(), table.upper_limits(), source=source
        )
    else:
        passive, specs = loop_specs.loop_records_from_urdf(urdf, source=source)
        if not specs:
            return model, *_open(model, source), None
        joints = loop_specs.active_joints_from_urdf(model, passive, source)
    return model, joints, loops.LoopClosure(model, joints, passive, specs, source=source), table


def _open(model, source):
    joints = JointMap.of_model(model, source=source)
    return joints, OpenChain(model, joints)


def from_table(table: DHTable, strict: bool = False, source: str | None = None):
    """A :class:`~robokin.kinematics.robot.Robot` from a DH table (via its xacro model and URDF).

    ``source`` names the robot in messages (default: the table's source or name).
    """
    from robokin.kinematics.robot import Robot

    source = source or table.source or table.name
    return Robot(urdf_from_table(table), table=table, source=source, strict=strict)


def from_urdf(path: str | Path, strict: bool = False):
    """A Robot from any URDF file (also ones robokin did not write)."""
    from robokin.kinematics.robot import Robot

    path = Path(path)
    text = read_text(path, DescriptionError, MAX_URDF_BYTES)  # bounded while reading
    return Robot(text, source=str(path), strict=strict)


def load(source, strict: bool = False):
    """A Robot from a catalog name, a table file, a URDF file or a DHTable.

    ``robot.source`` (used in error messages) is then SOURCE as given.
    """
    source = robots_by_name.resolve(source)  # an example-robot-data name -> its URDF
    if isinstance(source, DHTable):
        return from_table(source, strict=strict)
    if is_urdf(source):
        return from_urdf(source, strict=strict)
    return from_table(table_from_source(source), strict=strict, source=str(source))


__all__ = ["assemble", "from_table", "from_urdf", "load"]
