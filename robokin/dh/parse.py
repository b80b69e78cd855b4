"""Reading and writing DH table files (contract section 1).

:func:`table_from_file` and :func:`table_from_dict` validate everything and
raise :class:`~robokin.errors.TableError` naming the file, the row and the key;
:func:`dict_from_table` and :func:`yaml_from_table` write a table back in the
same schema, in SI units.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from robokin.dh.expr import MAX_MAGNITUDE, ExpressionError, number_from_text
from robokin.dh.table import CONVENTIONS, JOINT_TYPES, DHRow, DHTable, Loop, Pose
from robokin.errors import TableError
from robokin.limits import MAX_LOOPS, MAX_TABLE_BYTES, MAX_YAML_NODES
from robokin.textfile import read_text

NAME_PATTERN = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,63}")
LABEL_PATTERN = re.compile(r"[A-Za-z0-9_'\"\-+.]{1,32}")
MAX_FILE_BYTES = MAX_TABLE_BYTES  # robokin.limits
MAX_ROWS = 256
MAX_NESTING = 64
TOP_KEYS = ("name", "convention", "units", "links", "base", "tool", "loops", "description")
ROW_KEYS = (
    "alpha",
    "a",
    "d",
    "theta",
    "joint",
    "sigma",
    "limits",
    "name",
    "parent",
    "passive",
    "beta",
)
POSE_KEYS = ("xyz", "rpy")
LENGTH_UNITS = {"m": 1.0, "mm": 1e-3}
ANGLE_UNITS = {"rad": 1.0, "deg": math.pi / 180.0}


_PLAIN_TAGS = {
    f"tag:yaml.org,2002:{kind}" for kind in ("null", "bool", "int", "float", "str", "seq", "map")
}  # the only YAML types a table file may contain


_FAST_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # libyaml's C parser if built
_NODE_EVENTS = (yaml.ScalarEvent, yaml.SequenceStartEvent, yaml.MappingStartEvent)
_END_EVENTS = (yaml.SequenceEndEvent, yaml.MappingEndEvent)


class _StrictLoader(_FAST_LOADER):
    """YAML safe loader that rejects duplicate keys, aliases and non-plain types.

    Only null, booleans, integers, floats, text, lists and mappings are
    constructed; any other tag (``!!timestamp``, ``!!set``, ``!!binary``...)
    and any value a constructor cannot convert (``!!int x``, a 5000-digit
    integer) is a ConstructorError with its position.
    """

    def compose_node(self, parent, index):  # noqa: D102
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            raise yaml.constructor.ConstructorError(
                None, None, "aliases (*name) are not allowed in a table file", event.start_mark
            )
        return super().compose_node(parent, index)

    def construct_object(self, node, deep=False):  # noqa: D102
        if node.tag not in _PLAIN_TAGS:
            raise yaml.constructor.ConstructorError(
                None,
                None,
                f"the tag {node.tag[:60]!r} is not allowed in a table file",
                node.start_mark,
            )
        try:
            return super().construct_object(node, deep)
        except yaml.YAMLError:
            raise
        except Exception as err:  # PyYAML's constructors raise IndexError, ValueError...
            kind = node.tag.rsplit(":", 1)[-1]
            raise yaml.constructor.ConstructorError(
                None, None, f"not a valid {kind}: {str(err)[:80]}", node.start_mark
            ) from err

    def construct_mapping(self, node, deep=False):  # noqa: D102
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            if not isinstance(key, str | int | float | bool) and key is not None:
                raise yaml.constructor.ConstructorError(
                    None, None, "a key must be text or a number", key_node.start_mark
                )
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key {key!r}"[:100], key_node.start_mark
                )
            seen.add(key)
        return super().construct_mapping(node, deep)


def table_from_file(path: str | Path) -> DHTable:
    """Read and validate a table file.

    Args:
        path: A YAML file as in contract section 1.

    Returns:
        The table in SI units.

    Raises:
        TableError: The file is missing, unreadable, not YAML, or not a valid table.

    """
    text = read_text(path, TableError, MAX_FILE_BYTES)
    return table_from_yaml(text, source=str(path))


def table_from_yaml(text: str, source: str = "<string>") -> DHTable:
    """Parse and validate a table from YAML text (see :func:`table_from_file`)."""
    _check_nesting(text, source)
    try:
        _check_budget(text, source)
        data = yaml.load(text, Loader=_StrictLoader)  # noqa: S506 - strict safe loader
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else None
        raise TableError(
            f"invalid YAML: {err.problem or err.context}", source=source, where=where
        ) from err
    except yaml.YAMLError as err:
        raise TableError(f"invalid YAML: {err}", source=source) from err
    except RecursionError as err:
        raise TableError("invalid YAML: nested too deeply", source=source) from err
    return table_from_dict(data, source=source)


def _check_budget(text: str, source: str) -> None:
    """Walk the YAML events with a node and depth budget before anything is composed.

    The events come from libyaml's C parser where PyYAML has it (a 1 MB text
    in a fraction of a second), else from the pure-Python one, which stops at
    the budget, so any text within the size limit costs at most
    ``MAX_YAML_NODES`` events. Aliases are refused here too (both loaders).

    Raises:
        TableError: More than ``MAX_YAML_NODES`` values, nested deeper than
            ``MAX_NESTING``, or an alias; with the line and column.
        yaml.YAMLError: The text is not YAML (reported by the caller).
    """
    nodes = depth = 0
    for event in yaml.parse(text, Loader=_FAST_LOADER):
        problem = None
        if isinstance(event, yaml.AliasEvent):
            problem = "aliases (*name) are not allowed in a table file"
        elif isinstance(event, _NODE_EVENTS):
            nodes += 1
            if not isinstance(event, yaml.ScalarEvent):
                depth += 1
            if nodes > MAX_YAML_NODES:
                problem = f"more than {MAX_YAML_NODES} values (a table needs a few thousand)"
            elif depth > MAX_NESTING:
                problem = f"nested deeper than {MAX_NESTING} levels"
        elif isinstance(event, _END_EVENTS):
            depth -= 1
        if problem:
            mark = event.start_mark
            where = f"line {mark.line + 1}, column {mark.column + 1}"
            raise TableError(f"invalid YAML: {problem}", source=source, where=where)


def _check_nesting(text: str, source: str) -> None:
    """Reject absurdly nested YAML cheaply (the YAML parser recurses on it)."""
    depth = deepest = 0
    for char in text:
        if char in "[{":
            depth += 1
            deepest = max(deepest, depth)
        elif char in "]}":
            depth -= 1
    indent = max((len(ln) - len(ln.lstrip(" ")) for ln in text.splitlines()), default=0)
    if deepest > MAX_NESTING or indent > 4 * MAX_NESTING:
        raise TableError(f"invalid YAML: nested deeper than {MAX_NESTING} levels", source=source)


def _fail(source: str, where: str | None, what: str) -> TableError:
    return TableError(what, source=source, where=where)


def _keys(data: Any, allowed: tuple[str, ...], source: str, where: str | None) -> Mapping:
    if not isinstance(data, Mapping):
        raise _fail(source, where, f"expected a mapping, got {type(data).__name__}")
    for key in data:
        if key not in allowed:
            raise _fail(source, where, f"unknown key {key!r}; valid keys: {', '.join(allowed)}")
    return data


def _number(value: Any, source: str, where: str, scale: float = 1.0) -> float:
    if isinstance(value, bool) or value is None:
        raise _fail(source, where, f"expected a number or an expression, got {value!r}")
    if isinstance(value, int | float):
        try:
            number = float(value)
        except OverflowError as err:
            raise _fail(source, where, "number out of range") from err
        if not math.isfinite(number):
            raise _fail(source, where, f"value must be finite, got {value!r}")
        if abs(number) > MAX_MAGNITUDE:
            raise _fail(source, where, f"value out of range (|x| <= {MAX_MAGNITUDE:g})")
    elif isinstance(value, str):
        try:
            number = number_from_text(value)
        except ExpressionError as err:
            raise _fail(source, where, str(err)) from err
    else:
        raise _fail(
            source, where, f"expected a number or an expression, got {type(value).__name__}"
        )
    return number * scale


def _vector3(value: Any, source: str, path: str, scale: float) -> tuple[float, float, float]:
    if not isinstance(value, list | tuple) or len(value) != 3:
        raise _fail(source, f"key '{path}'", f"expected a list of 3 values, got {value!r}"[:200])
    return tuple(_number(v, source, f"key '{path}[{k}]'", scale) for k, v in enumerate(value))


def _pose(data: Any, source: str, key: str, length: float, angle: float) -> Pose:
    data = _keys(data, POSE_KEYS, source, f"key '{key}'")
    return Pose(
        xyz=_vector3(data.get("xyz", [0, 0, 0]), source, f"{key}.xyz", length),
        rpy=_vector3(data.get("rpy", [0, 0, 0]), source, f"{key}.rpy", angle),
    )


def _units(data: Any, source: str) -> tuple[float, float]:
    if data is None:
        return 1.0, 1.0
    data = _keys(data, ("length", "angle"), source, "key 'units'")
    length = data.get("length", "m")
    angle = data.get("angle", "rad")
    if length not in LENGTH_UNITS:
        raise _fail(
            source,
            "key 'units.length'",
            f"unknown length unit {length!r}; valid: {', '.join(LENGTH_UNITS)}",
        )
    if angle not in ANGLE_UNITS:
        raise _fail(
            source,
            "key 'units.angle'",
            f"unknown angle unit {angle!r}; valid: {', '.join(ANGLE_UNITS)}",
        )
    return LENGTH_UNITS[length], ANGLE_UNITS[angle]


def _label(value: Any, source: str, where: str) -> str:
    if isinstance(value, bool) or not isinstance(value, str | int):
        raise _fail(source, where, f"expected a label (text), got {value!r}"[:200])
    text = str(value)
    if not LABEL_PATTERN.fullmatch(text):
        raise _fail(
            source,
            where,
            f"label {text[:40]!r} must be 1-32 characters of letters, digits, _ ' \" - + .",
        )
    return text


def table_from_dict(data: Any, source: str = "<table>") -> DHTable:
    """Validate a table given as plain data (the parsed YAML).

    Args:
        data: Mapping in the schema of contract section 1.
        source: Name used in error messages (file path or catalog name).

    Returns:
        The table, converted to SI units.

    Raises:
        TableError: With the source, the row and the key at fault.

    """
    data = _keys(data, TOP_KEYS, source, None)
    for key in ("name", "convention", "links"):
        if key not in data:
            raise _fail(source, None, f"missing required key '{key}'")
    name = data["name"]
    if not isinstance(name, str) or not NAME_PATTERN.fullmatch(name):
        raise _fail(
            source,
            "key 'name'",
            f"name {str(name)[:40]!r} must match [A-Za-z][A-Za-z0-9_]* (at most 64)",
        )
    convention = data["convention"]
    if convention not in CONVENTIONS:
        raise _fail(
            source,
            "key 'convention'",
            f"unknown convention {str(convention)[:40]!r}; valid: dh, mdh",
        )
    length, angle = _units(data.get("units"), source)
    links = data["links"]
    if not isinstance(links, list) or not links:
        raise _fail(source, "key 'links'", "expected a non-empty list of rows")
    if len(links) > MAX_ROWS:
        raise _fail(source, "key 'links'", f"more than {MAX_ROWS} rows")

    labels: dict[str, int] = {}
    for i, link in enumerate(links, 1):
        if isinstance(link, Mapping) and "name" in link:
            label = _label(link["name"], source, f"row {i}, key 'name'")
            if label in labels or label == "base":
                raise _fail(source, f"row {i}, key 'name'", f"duplicate row name {label!r}")
            labels[label] = i

    def frame_index(value: Any, where: str, before: int | None) -> int:
        label = _label(value, source, where)
        if label == "base":
            return 0
        index = labels.get(label)
        if index is None and label.isdigit() and 1 <= int(label) <= len(links):
            index = int(label)
        if index is None:
            valid = ", ".join(["base", *labels]) or "base or a row number"
            raise _fail(source, where, f"unknown frame {label!r}; valid: {valid}")
        if before is not None and index >= before:
            raise _fail(source, where, f"parent {label!r} must be a row above this one")
        return index

    rows = []
    for i, link in enumerate(links, 1):
        where = f"row {i}"
        link = _keys(link, ROW_KEYS, source, where)
        for key in ("alpha", "a", "d", "theta"):
            if key not in link:
                raise _fail(source, where, f"missing required key '{key}'")
        joint = _joint_type(link, source, where)
        values = {
            "alpha": _number(link["alpha"], source, f"{where}, key 'alpha'", angle),
            "a": _number(link["a"], source, f"{where}, key 'a'", length),
            "d": _number(link["d"], source, f"{where}, key 'd'", length),
            "theta": _number(link["theta"], source, f"{where}, key 'theta'", angle),
        }
        if "beta" in link:  # Hayati rows
            values["beta"] = _number(link["beta"], source, f"{where}, key 'beta'", angle)
        lower, upper = _limits(link, joint, source, where, length, angle)
        parent = i - 1
        if "parent" in link:
            parent = frame_index(link["parent"], f"{where}, key 'parent'", i)
        passive = link.get("passive", False)
        if not isinstance(passive, bool):
            raise _fail(
                source, f"{where}, key 'passive'", f"expected true or false, got {passive!r}"
            )
        if passive and joint == "fixed":
            raise _fail(source, f"{where}, key 'passive'", "a fixed row cannot be passive")
        rows.append(
            DHRow(
                joint=joint,
                lower=lower,
                upper=upper,
                parent=parent,
                passive=passive,
                label=str(link["name"]) if "name" in link else None,
                **values,
            )
        )

    loops = []
    raw_loops = data.get("loops", [])
    if not isinstance(raw_loops, list):
        raise _fail(source, "key 'loops'", "expected a list of {frames: [A, B]}")
    if len(raw_loops) > MAX_LOOPS:
        raise _fail(source, "key 'loops'", f"more than {MAX_LOOPS} loops")
    for k, loop in enumerate(raw_loops):
        where = f"loop {k + 1}"
        loop = _keys(loop, ("frames",), source, where)
        frames = loop.get("frames")
        if not isinstance(frames, list) or len(frames) != 2:
            raise _fail(source, f"{where}, key 'frames'", "expected two frame names")
        a, b = (frame_index(f, f"{where}, key 'frames'", None) for f in frames)
        if a == b:
            raise _fail(source, f"{where}, key 'frames'", "a loop needs two different frames")
        loops.append(Loop(frames=(a, b)))
    if any(r.passive for r in rows) and not loops:
        raise _fail(source, "key 'loops'", "passive joints need at least one loop closure")

    description = data.get("description")
    if description is not None and not isinstance(description, str):
        raise _fail(source, "key 'description'", "expected text")
    table = DHTable(
        name=name,
        convention=convention,
        rows=tuple(rows),
        base=_pose(data.get("base", {}), source, "base", length, angle),
        tool=_pose(data.get("tool", {}), source, "tool", length, angle),
        loops=tuple(loops),
        description=description,
        source=source,
    )
    if data.get("units") is None:  # read as rad and m: warn if the values look otherwise
        from robokin.dh.plausibility import check_units

        check_units(table, source)
    return table


def _joint_type(link: Mapping, source: str, where: str) -> str:
    if "joint" in link and "sigma" in link:
        raise _fail(source, where, "give either 'joint' or 'sigma', not both")
    if "sigma" in link:
        sigma = link["sigma"]
        if isinstance(sigma, bool) or sigma not in (0, 1):
            raise _fail(
                source,
                f"{where}, key 'sigma'",
                f"sigma must be 0 (revolute) or 1 (prismatic), got {sigma!r}"[:200],
            )
        return "prismatic" if sigma == 1 else "revolute"
    joint = link.get("joint", "revolute")
    if joint not in JOINT_TYPES:
        raise _fail(
            source,
            f"{where}, key 'joint'",
            f"unknown joint type {str(joint)[:40]!r}; valid: {', '.join(JOINT_TYPES)}",
        )
    return joint


def _limits(link: Mapping, joint: str, source: str, where: str, length: float, angle: float):
    where = f"{where}, key 'limits'"
    if joint == "fixed":
        if "limits" in link:
            raise _fail(source, where, "a fixed row has no limits")
        return None, None
    if "limits" not in link:
        if joint == "prismatic":
            raise _fail(source, where, "a prismatic row must give limits [lower, upper]")
        return -math.pi, math.pi
    limits = link["limits"]
    if not isinstance(limits, list | tuple) or len(limits) != 2:
        raise _fail(source, where, f"expected [lower, upper], got {limits!r}"[:200])
    scale = angle if joint == "revolute" else length
    lower = _number(limits[0], source, where, scale)
    upper = _number(limits[1], source, where, scale)
    if not lower < upper:
        raise _fail(source, where, f"lower limit {lower:g} must be below upper limit {upper:g}")
    return lower, upper


def dict_from_table(table: DHTable) -> dict[str, Any]:
    """The table as plain data in the file schema, SI units (``units`` m, rad).

    Loading the result with :func:`table_from_dict` gives an equal table.
    """
    labels = {i: r.label for i, r in enumerate(table.rows, 1) if r.label}

    def ref(index: int) -> str:
        return "base" if index == 0 else labels.get(index, str(index))

    links = []
    for i, row in enumerate(table.rows, 1):
        entry: dict[str, Any] = {
            "alpha": row.alpha,
            "a": row.a,
            "d": row.d,
            "theta": row.theta,
            "joint": row.joint,
        }
        if row.beta:  # a Hayati row keeps its beta
            entry["beta"] = row.beta
        if row.is_moving:
            entry["limits"] = [row.lower, row.upper]
        if row.label:
            entry["name"] = row.label
        if row.parent != i - 1:
            entry["parent"] = ref(row.parent)
        if row.passive:
            entry["passive"] = True
        links.append(entry)
    out: dict[str, Any] = {
        "name": table.name,
        "convention": table.convention,
        "units": {"length": "m", "angle": "rad"},
        "links": links,
        "base": {"xyz": list(table.base.xyz), "rpy": list(table.base.rpy)},
        "tool": {"xyz": list(table.tool.xyz), "rpy": list(table.tool.rpy)},
    }
    if table.loops:
        out["loops"] = [{"frames": [ref(a), ref(b)]} for a, b in (lp.frames for lp in table.loops)]
    if table.description:
        out["description"] = table.description
    return out


def yaml_from_table(table: DHTable, header: str | None = None) -> str:
    """The table as YAML text (SI), loadable by :func:`table_from_yaml`."""
    text = yaml.safe_dump(
        dict_from_table(table), sort_keys=False, default_flow_style=None, width=100
    )
    if header:
        text = "".join(f"# {line}\n" for line in header.splitlines()) + text
    return text
