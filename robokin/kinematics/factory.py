"""Loading robots: the one place that chooses a robot's joint map and q-map.

- A table with ``loops`` (or a URDF with ``<robokin_loop>`` records) gets a
  :class:`~robokin.kinematics.loops.LoopClosure` q-map whose q lists the active
  joints in row order.
- Any other table gets an :class:`~robokin.kinematics.qmap.OpenChain` over its
  active joints ``joint_i`` in row order, with the table's limits.
- Any other URDF gets an OpenChain over the arm :mod:`robokin.kinematics.tip`
  selects in it: the moving joints from the base link (default: the root) to
  the tool link (default: ``tool0``, else a link named like an end effector,
  else the end of the longest chain without gripper joints), in path order.

A new kind of robot plugs in here: a new q-map built in :func:`assemble`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from robokin import names, robots_by_name
from robokin.description.model_io import model_from_urdf
from robokin.description.urdf import urdf_from_table
from robokin.dh.table import DHTable
from robokin.errors import DescriptionError, FrameNotFound
from robokin.extract.urdf_chain import tree_from_urdf_text
from robokin.kinematics.joints import JointMap
from robokin.kinematics.qmap import OpenChain
from robokin.kinematics.tip import select_arm, subtree_urdf
from robokin.limits import MAX_URDF_BYTES
from robokin.sources import is_urdf, table_from_source
from robokin.textfile import read_text


@dataclass(frozen=True)
class Assembly:
    """What :func:`assemble` builds.

    Attributes:
        model: The ``pinocchio.Model``.
        joints: The joint map.
        qmap: The q-map.
        table: The DH table, or None.
        urdf: The URDF text of the model (the subtree under ``base`` if one was given).
        tip: The default frame: the tool link, or None for the model's own rule.

    """

    model: object
    joints: JointMap
    qmap: object
    table: DHTable | None
    urdf: str
    tip: str | None


def assemble(
    urdf: str,
    table: DHTable | None = None,
    source: str | None = None,
    base: str | None = None,
    tip: str | None = None,
) -> Assembly:
    """The Pinocchio model, joint map and q-map of a URDF (and its table, if known).

    Args:
        urdf: The URDF text.
        table: The DH table it was written from, if any.
        source: Where it came from, for error messages.
        base: A foreign URDF's base link (default: its root); the robot is the
            subtree under it.
        tip: The tool link (default: :func:`robokin.kinematics.tip.default_tip`).

    Raises:
        DescriptionError: Pinocchio cannot read the URDF, a joint is missing
            or has more than one DoF, or ``tip`` is not below ``base``.
        FrameNotFound: ``base`` or ``tip`` is not a link.

    """
    closed = table is not None and bool(table.loops) or f"<{names.LOOP_TAG}" in urdf
    if table is None and not closed:
        return _foreign(urdf, source, base, tip)
    check_table_base(base, source)
    model = model_from_urdf(urdf, source)
    if tip is not None and not model.existFrame(tip):
        raise FrameNotFound(f"no link {tip!r} (--tip)", source=source)
    model, joints, qmap, table = _robokin_model(model, urdf, table, source)
    return Assembly(model, joints, qmap, table, urdf, tip)


def check_table_base(base: str | None, source: str | None) -> None:
    """Raise DescriptionError unless ``base`` is None or ``base_link`` (a DH table's base)."""
    if base not in (None, names.BASE_LINK):
        raise DescriptionError(
            f"--base {base!r}: a robot written from a DH table has its base at {names.BASE_LINK!r}",
            source=source,
        )


def _foreign(urdf: str, source: str | None, base: str | None, tip: str | None) -> Assembly:
    tree = tree_from_urdf_text(urdf, source or "<urdf>")
    arm = select_arm(tree, base, tip)
    urdf = subtree_urdf(urdf, tree, arm.base)
    model = model_from_urdf(urdf, source)
    joints = JointMap.of_joints(model, list(arm.joints), source=source)
    return Assembly(model, joints, OpenChain(model, joints), None, urdf, arm.tip)


def _robokin_model(model, urdf: str, table: DHTable | None, source: str | None):
    """(model, joints, qmap, table) of a URDF robokin wrote (from a table or with loops)."""
    if table is not None and not table.loops:
        joints = JointMap.of_joints(
            model,
            [names.joint(i) for i in table.active_rows],
            table.lower_limits(),
            table.upper_limits(),
            source=source,
        )
        return model, joints, OpenChain(model, joints), table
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


def _robot_class(cls):
    if cls is None:
        from robokin.kinematics.robot import RobotModel as cls  # below the facade
    return cls


def from_table(
    table: DHTable,
    strict: bool = False,
    source: str | None = None,
    tip: str | None = None,
    cls=None,
    cache: bool = False,
):
    """A robot from a DH table (via its xacro model and URDF).

    ``source`` names the robot in messages (default: the table's source or
    name); ``tip`` a frame to use as the default instead of ``tool0``; ``cls``
    the class to build (default: :class:`robokin.kinematics.robot.RobotModel`);
    ``cache`` keeps the URDF on disk (:mod:`robokin.description.urdf_cache`).
    """
    source = source or table.source or table.name
    return _robot_class(cls)(
        urdf_from_table(table, cache=cache), table=table, source=source, strict=strict, tip=tip
    )


def from_urdf(
    path: str | Path,
    strict: bool = False,
    base: str | None = None,
    tip: str | None = None,
    cls=None,
):
    """A robot from any URDF file (also ones robokin did not write); see :func:`assemble`."""
    path = Path(path)
    text = read_text(path, DescriptionError, MAX_URDF_BYTES)  # bounded while reading
    return _robot_class(cls)(text, source=str(path), strict=strict, base=base, tip=tip)


def load(source, strict: bool = False, base: str | None = None, tip: str | None = None, cls=None):
    """A robot from a catalog name, a table file, a URDF file or a DHTable.

    ``robot.source`` (used in error messages) is then SOURCE as given.
    ``base`` and ``tip`` choose the arm in a foreign URDF
    (:mod:`robokin.kinematics.tip`); a DH table's robot takes only ``tip``
    (its default frame) and ``base`` ``base_link``.
    """
    source = robots_by_name.resolve(source)  # an example-robot-data name -> its URDF
    if is_urdf(source) and not isinstance(source, DHTable):
        return from_urdf(source, strict=strict, base=base, tip=tip, cls=cls)
    check_table_base(base, str(getattr(source, "name", source)))
    if isinstance(source, DHTable):
        return from_table(source, strict=strict, tip=tip, cls=cls)
    table = table_from_source(source)  # a catalog arm or a file: its URDF is worth keeping
    return from_table(table, strict=strict, source=str(source), tip=tip, cls=cls, cache=True)


__all__ = ["Assembly", "assemble", "from_table", "from_urdf", "load"]
