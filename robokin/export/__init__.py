"""Exports of a robot to other tools: MJCF for MuJoCo, a ROS 2 description package.

``FORMATS`` maps a format name to its writer ``files(robot, output, frame=,
actuators=)`` -> {path relative to OUTPUT's folder: text or bytes};
:func:`export` checks the target, builds the files and writes them all or
none (:mod:`robokin.export.write`). SDF is not written (see docs/export.md).

Example:
    >>> import robokin, robokin.export
    >>> xml = robokin.export.mjcf(robokin.load("parallelogram"), actuators=True)
"""

from __future__ import annotations

from pathlib import Path

from robokin.errors import ChoiceError
from robokin.export.mjcf_xml import mjcf, mjcf_export_files, mjcf_files
from robokin.export.ros2_package import check_package_name, ros2_files
from robokin.export.write import check_target, write_export

FORMATS = {"mjcf": mjcf_export_files, "ros2": ros2_files}


def writer(fmt: str):
    """The writer of a format name (:data:`FORMATS`); ChoiceError lists the valid ones."""
    try:
        return FORMATS[fmt]
    except (KeyError, TypeError):
        raise ChoiceError(
            f"unknown export format {str(fmt)[:40]!r}; valid: {', '.join(sorted(FORMATS))}",
            where="--format",
        ) from None


def export(
    robot,
    fmt: str,
    output: str | Path,
    force: bool = False,
    frame: str | None = None,
    actuators: bool = False,
) -> list[Path]:
    """Write ``robot`` in format ``fmt`` to ``output``, all or nothing.

    Args:
        robot: A :class:`~robokin.kinematics.robot.Robot`.
        fmt: A name in :data:`FORMATS` (``mjcf``: OUTPUT is the ``.xml`` file, its
            meshes go to ``<stem>_meshes/`` beside it; ``ros2``: OUTPUT is the
            package folder, named as the package).
        output: The file or folder to write.
        force: Replace an existing file or non-empty folder.
        frame: The link that carries the MJCF ``tool0`` site (default: the robot's default frame).
        actuators: MJCF: a position actuator on every active joint.

    Returns:
        The paths written.

    Raises:
        ChoiceError: Unknown format. OutputError: the target is refused or
        not writable. ExportError: the robot or name does not fit the format.
    """
    make = writer(fmt)
    output = Path(output)
    if output.name in ("", ".", ".."):
        output = output.resolve()
    folder = output.parent
    inputs = [robot.source, getattr(robot.table, "source", None)]
    check_target(folder, {output.name: b""}, force, str(output), inputs)  # before any work
    files = make(robot, output, frame=frame, actuators=actuators)
    return write_export(folder, files, force=force, source=str(output), inputs=inputs)


__all__ = [
    "FORMATS",
    "check_package_name",
    "export",
    "mjcf",
    "mjcf_files",
    "ros2_files",
    "writer",
]
