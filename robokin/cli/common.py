"""Helpers shared by the subcommands: joint vectors, option values, JSON, output files."""

from __future__ import annotations

import argparse
import json
import math
import os
import stat
import sys
import tempfile
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

from robokin.errors import JointError, OutputError, RobokinError
from robokin.limits import MAX_PORT, MAX_SEED, MIN_PORT
from robokin.outputs import write_files


def q_from_text(
    text: str | None, option: str = "--q", source: str | None = None
) -> np.ndarray | None:
    """Parse ``--q`` (comma-separated SI values, e.g. ``-0.5,1.2``).

    Errors read ``<source>: <option>: <what>`` (the SOURCE argument, if given).
    An empty text is no values (an arm whose rows are all fixed has nq = 0).
    """
    if text is None:
        return None
    if not text.strip():
        return np.zeros(0)
    values = []
    for k, part in enumerate(text.split(","), 1):
        part = part.strip()
        try:
            value = float(part)
        except ValueError as err:
            raise JointError(
                f"value {k} is not a number: {part[:40]!r}", source=source, where=option
            ) from err
        if not math.isfinite(value):
            raise JointError(f"value {k} is not finite: {part[:40]!r}", source=source, where=option)
        values.append(value)
    return np.array(values)


# ----------------------------------------------------------------- option types


def bounded_int(lower: int, upper: int, what: str = "a whole number"):
    """An argparse ``type`` accepting integers in [lower, upper] (errors are one line)."""

    def parse(text: str) -> int:
        try:
            value = int(text.strip(), 10)
        except ValueError as err:
            raise argparse.ArgumentTypeError(
                f"expected {what} in [{lower}, {upper}], got {text[:40]!r}"
            ) from err
        if not lower <= value <= upper:
            raise argparse.ArgumentTypeError(
                f"expected {what} in [{lower}, {upper}], got {text[:40]}"
            )
        return value

    return parse


seed_value = bounded_int(0, MAX_SEED, "a seed")
port_value = bounded_int(MIN_PORT, MAX_PORT, "a TCP port")


# ----------------------------------------------------------------- JSON


def jsonable(obj: Any) -> Any:
    """Numpy arrays and scalars to plain lists and floats."""
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, dict):
        return {k: jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [jsonable(v) for v in obj]
    return obj


def json_text(obj: Any, indent: int | None = None) -> str:
    """Strict JSON text of ``obj``: NaN and infinities are an error, never printed.

    Raises:
        RobokinError: A value is not finite (the input gave a degenerate result).
    """
    try:
        return json.dumps(jsonable(obj), allow_nan=False, indent=indent)
    except ValueError as err:
        raise RobokinError(
            "the result has a value that is not finite (NaN or infinity); not printed as JSON"
        ) from err


def print_json(obj: Any) -> None:
    """Print one JSON object on stdout (strict JSON, see :func:`json_text`)."""
    sys.stdout.write(json_text(obj) + "\n")


# ----------------------------------------------------------------- output files


def _same_file(a: os.stat_result, b: os.stat_result) -> bool:
    return (a.st_dev, a.st_ino) == (b.st_dev, b.st_ino)


def check_outputs(paths: Iterable[str | Path | None], inputs: Iterable[Any] = ()) -> None:
    """Refuse outputs that cannot be written safely, before any work or writing.

    Args:
        paths: The output files (None entries are ignored).
        inputs: The command's input files (anything that is not an existing
            file, e.g. a catalog name, is ignored).

    Raises:
        OutputError: An output's folder is missing, an output exists and is
            not a regular file (folder, FIFO, device), an output is one of
            the inputs, or two outputs are the same file.
    """
    input_stats = []
    for item in inputs:
        if item is None:
            continue
        try:
            input_stats.append(os.stat(item))
        except (OSError, ValueError, TypeError):
            continue
    seen: dict[str, str] = {}
    for item in paths:
        if item is None:
            continue
        path = Path(item)
        source = str(item)
        folder = path.parent if str(path.parent) else Path(".")
        if not folder.is_dir():
            raise OutputError(
                f"cannot write the file (the folder {str(folder)!r} does not exist)", source=source
            )
        try:
            st = os.stat(path)
        except FileNotFoundError:
            st = None
        except OSError as err:
            raise OutputError(
                f"cannot use the file ({err.strerror or err})", source=source
            ) from err
        if st is not None:
            if not stat.S_ISREG(st.st_mode):
                kind = "a folder" if stat.S_ISDIR(st.st_mode) else "not a regular file"
                raise OutputError(f"cannot write the file: it is {kind}; refused", source=source)
            if any(_same_file(st, other) for other in input_stats):
                raise OutputError(
                    "cannot write the file: it is an input of this command; refused", source=source
                )
        key = os.path.realpath(path)
        if key in seen:
            raise OutputError(
                f"cannot write the file: it is given twice as an output (also {seen[key]})",
                source=source,
            )
        seen[key] = source


def write_outputs(
    outputs: Iterable[tuple[str | Path, str | bytes]],
    inputs: Iterable[Any] = (),
    announce: bool = True,
) -> None:
    """Write every output of a command, all or none (:func:`robokin.outputs.write_files`).

    All are checked first (:func:`check_outputs`: no folder, FIFO or device, no
    output that is an input, none named twice), then written together.

    Args:
        outputs: (path, text or bytes) pairs.
        inputs: The command's input files (an output may not be one of them).
        announce: Say ``wrote PATH`` on stderr for each file (see
            :func:`announce_written`).

    Raises:
        OutputError: A check fails or a file cannot be written; then no
            output is changed.
    """
    outputs = list(outputs)
    check_outputs([path for path, _ in outputs], inputs)
    write_files(outputs)
    if announce:
        announce_written(path for path, _ in outputs)


def announce_written(paths: Iterable[str | Path]) -> None:
    """One ``wrote PATH`` line per written file, on stderr (stdout stays the result or JSON)."""
    for path in paths:
        print(f"wrote {path}", file=sys.stderr)


def png_bytes(draw, where: str = "--plot") -> bytes:
    """The PNG bytes ``draw(path)`` saves, drawn in a private folder (then written by the caller).

    Matplotlib raises many types (ValueError, OverflowError...): they become one
    RobokinError line naming ``where``.
    """
    with tempfile.TemporaryDirectory(prefix="robokin-plot-") as folder:
        path = Path(folder) / "plot.png"
        try:
            draw(path)
        except RobokinError:
            raise
        except Exception as err:  # noqa: BLE001 (matplotlib's error types)
            raise RobokinError(
                f"matplotlib cannot draw the plot: {type(err).__name__}: {str(err)[:160]}",
                where=where,
            ) from err
        return path.read_bytes()


def write_output(
    path: str | Path, data: str | bytes, inputs: Iterable[Any] = (), announce: bool = True
) -> None:
    """Write one output file atomically (see :func:`write_outputs`)."""
    write_outputs([(path, data)], inputs, announce)


def add_robot_arguments(parser, source_help: str = "catalog name, table file or URDF file") -> None:
    """SOURCE and the ``--base`` / ``--tip`` links of every command that loads a robot."""
    parser.add_argument("source", help=source_help)
    parser.add_argument(
        "--base",
        metavar="LINK",
        default=None,
        help="a URDF's base link: the robot is the subtree under it (default: the root link)",
    )
    parser.add_argument(
        "--tip",
        metavar="LINK",
        default=None,
        help="tool link, the default frame; q is the joints from --base to it (default: "
        "tool0, else a link named like an end effector, else the end of the longest "
        "chain without gripper joints)",
    )


def load_robot(args):
    """The robot of ``args.source`` with its ``--base`` / ``--tip`` (:func:`robokin.load`)."""
    import robokin

    return robokin.load(
        args.source, base=getattr(args, "base", None), tip=getattr(args, "tip", None)
    )


def frame_from_args(robot, args) -> str:
    """``--frame`` (default: the robot's default frame), checked against the model.

    Raises:
        FrameNotFound: ``<source>: --frame: no frame ...`` (contract 3's one line).
    """
    from robokin.errors import FrameNotFound

    frame = robot.default_frame if args.frame is None else args.frame
    try:
        robot.frame_id(frame)
    except FrameNotFound as err:
        raise FrameNotFound(err.what, source=err.source, where="--frame") from err
    return frame


def check_q_option(robot, q: np.ndarray | None, option: str = "--q") -> None:
    """A parsed ``--q`` the robot refuses (length, size): ``<source>: --q: <what>``.

    Values outside the limits pass silently here (the command reports them).
    """
    import warnings

    if q is None:
        return
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            robot.check_q(q, strict=False)
        except JointError as err:
            raise JointError(err.what, source=err.source, where=option) from err
