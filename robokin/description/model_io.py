"""URDF text to a Pinocchio model, safely: the one place robokin calls Pinocchio's parser.

:func:`model_from_urdf` checks the text before Pinocchio sees it (size, entity
declarations, joint and link counts, every joint's axis and origin), builds the
model with Pinocchio's C++ stderr captured at the file-descriptor level
(summarised into the error's one line), and validates the built model (finite,
bounded placements, non-zero axes). Every failure is a
:class:`~robokin.errors.DescriptionError` naming the joint at fault.
"""

from __future__ import annotations

import contextlib
import math
import os
import re
import sys
import tempfile
import warnings
import xml.etree.ElementTree as ET

import numpy as np

from robokin import names
from robokin.errors import DescriptionError, RobokinWarning
from robokin.limits import (
    MAX_JOINT_LIMIT,
    MAX_JOINTS,
    MAX_LENGTH,
    MAX_LINKS,
    MAX_LOOPS,
    MAX_MOVING_JOINTS,
    MAX_URDF_BYTES,
    MAX_XML_ATTRIBUTES,
    MAX_XML_DEPTH,
    MAX_XML_ELEMENTS,
)

MOVING = ("revolute", "continuous", "prismatic")
AXIS_EPS = 1e-12  # smallest accepted norm of a joint axis
STDERR_KEEP = 65536  # bytes of captured stderr read back for the summary


@contextlib.contextmanager
def captured_stderr():
    """Redirect file descriptor 2 (C++ std::cerr too) into a buffer; yields a list.

    After the block the list holds the captured text (decoded, at most
    STDERR_KEEP bytes). Not thread-safe: the process's fd 2 is redirected.
    """
    out: list[str] = []
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile() as tmp:
        os.dup2(tmp.fileno(), 2)
        try:
            yield out
        finally:
            with contextlib.suppress(Exception):
                sys.stderr.flush()
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            out.append(tmp.read(STDERR_KEEP).decode("utf-8", "replace"))


NOISE_PREFIXES = ("at line", "from file:", "in function:", "hint:")


def summary_from_stderr(text: str, fallback: str) -> str:
    """One line from a C++ library's multi-line report (stderr or exception text).

    Prefers a ``message:`` line (coal/assimp), else the first line that is not
    a source location (``at line``, ``From file:``, ``in function:``), with an
    ``Error:`` prefix dropped; ``fallback`` is summarised the same way when
    ``text`` has nothing.
    """
    for source in (text, fallback):
        lines = [ln.strip() for ln in source.splitlines() if ln.strip()]
        for line in lines:
            if line.lower().startswith("message:"):
                return line[8:].strip()[:200]
        for line in lines:
            if line.lower().startswith(NOISE_PREFIXES):
                continue
            if line.lower().startswith("error:"):
                line = line[6:].strip()
            return line[:200]
    return "unknown error"


# a start tag with more than MAX_XML_ATTRIBUTES attributes (in a comment too: conservative)
_CROWDED_TAG = re.compile(
    r"""<[A-Za-z_:][^\s/<>]*+(?:\s++[^\s=/<>]++\s*+=\s*(?:"[^"]*"|'[^']*'))"""
    + f"{{{MAX_XML_ATTRIBUTES + 1}}}"
)


def check_xml_shape(text: str, source: str | None = None) -> None:
    """Bound the XML's attributes per element and its elements, before any XML parser runs.

    Expat and Pinocchio's TinyXML slow down badly on crowded elements (700 000
    attributes on one element: 8 s in expat, TinyXML quadratic), so both counts
    are taken on the text: attributes with one regular-expression search,
    elements by counting ``<`` that open a tag (an upper bound: a ``<`` in a
    comment or CDATA counts too).

    Raises:
        DescriptionError: More than ``MAX_XML_ATTRIBUTES`` attributes on one
            element or more than ``MAX_XML_ELEMENTS`` elements.
    """
    elements = text.count("<") - text.count("</") - text.count("<!") - text.count("<?")
    if elements > MAX_XML_ELEMENTS:
        raise DescriptionError(
            f"about {elements} XML elements, more than the limit of {MAX_XML_ELEMENTS}",
            source=source,
        )
    crowded = _CROWDED_TAG.search(text)
    if crowded:
        line = text.count("\n", 0, crowded.start()) + 1
        raise DescriptionError(
            f"an element with more than {MAX_XML_ATTRIBUTES} attributes",
            source=source,
            where=f"line {line}",
        )


def check_xml_depth(root: ET.Element, source: str | None = None) -> None:
    """Raise DescriptionError if the element tree is deeper than ``MAX_XML_DEPTH``."""
    stack = [(root, 1)]
    while stack:
        element, depth = stack.pop()
        if depth > MAX_XML_DEPTH:
            raise DescriptionError(
                f"XML nested deeper than {MAX_XML_DEPTH} levels (at <{str(element.tag)[:40]}>)",
                source=source,
            )
        stack.extend((child, depth + 1) for child in element)


def _vector(text: str | None, default: tuple, where: str, source: str | None) -> np.ndarray:
    if text is None:
        return np.array(default, dtype=float)
    try:
        values = np.array([float(v) for v in text.split()], dtype=float)
    except ValueError as err:
        raise DescriptionError(f"not numbers: {text[:60]!r}", source=source, where=where) from err
    if values.shape != (3,) or not np.all(np.isfinite(values)):
        raise DescriptionError(
            f"expected 3 finite numbers, got {text[:60]!r}", source=source, where=where
        )
    return values


def _check_limits(limit: ET.Element | None, source: str | None, where: str) -> None:
    """A moving joint's ``<limit lower upper>``: finite and at most MAX_JOINT_LIMIT in size."""
    for key in ("lower", "upper"):
        text = None if limit is None else limit.get(key)
        try:
            value = float(text) if text is not None else 0.0
        except ValueError:
            continue  # not a number: Pinocchio's parser reports it
        if not abs(value) <= MAX_JOINT_LIMIT:
            raise DescriptionError(
                f"limit {key}={text[:40]!r} must be finite and at most {MAX_JOINT_LIMIT:g} "
                "in size (m or rad)",
                source=source,
                where=where,
            )


def check_urdf_text(text: str, source: str | None = None) -> None:
    """The checks on the text, before any parser allocates for it.

    Raises:
        DescriptionError: Too large, entity declarations, more than MAX_LOOPS
            loop records, crowded or deep XML
            (:func:`check_xml_shape`, :func:`check_xml_depth`), not XML, a robot,
            link or joint name with a control character, too many joints or
            links, a zero or non-finite axis, a non-finite or absurd origin
            (|xyz| > MAX_LENGTH m), a joint limit beyond MAX_JOINT_LIMIT.
    """
    if len(text) > MAX_URDF_BYTES or len(text.encode("utf-8")) > MAX_URDF_BYTES:
        raise DescriptionError(
            f"URDF larger than the limit of {MAX_URDF_BYTES} bytes", source=source
        )
    if "<!ENTITY" in text:
        raise DescriptionError("XML entity declarations are not allowed in a URDF", source=source)
    if text.count(f"<{names.LOOP_TAG}") > MAX_LOOPS:  # an upper bound: comments count too
        raise DescriptionError(f"more than {MAX_LOOPS} <{names.LOOP_TAG}> records", source=source)
    check_xml_shape(text, source)
    try:
        root = ET.fromstring(text)
    except ET.ParseError as err:
        raise DescriptionError(f"not XML: {err}", source=source) from err
    check_xml_depth(root, source)
    links, joints = root.findall("link"), root.findall("joint")
    for el in [root, *links, *joints]:
        name = el.get("name") or ""
        if not name.isprintable():  # a newline would add lines to the commands' output
            raise DescriptionError(
                f"<{el.tag}> name {name[:60]!r} holds a control character", source=source
            )
    if len(links) > MAX_LINKS:
        raise DescriptionError(
            f"{len(links)} links, more than the limit of {MAX_LINKS}", source=source
        )
    if len(joints) > MAX_JOINTS:
        raise DescriptionError(
            f"{len(joints)} joints, more than the limit of {MAX_JOINTS}", source=source
        )
    moving = 0
    for el in joints:
        where = f"joint {(el.get('name') or '?')[:64]!r}"
        origin = el.find("origin")
        for key in ("xyz", "rpy"):
            value = _vector(
                None if origin is None else origin.get(key),
                (0, 0, 0),
                f"{where} origin {key}",
                source,
            )
            if key == "xyz" and np.abs(value).max() > MAX_LENGTH:
                raise DescriptionError(
                    f"origin xyz {origin.get(key)[:60]!r} is absurd (|x| > {MAX_LENGTH:g} m)",
                    source=source,
                    where=where,
                )
        if el.get("type") in MOVING:
            moving += 1
            axis_el = el.find("axis")
            axis = _vector(
                None if axis_el is None else axis_el.get("xyz"), (1, 0, 0), f"{where} axis", source
            )
            norm = math.sqrt(math.fsum(float(a) * float(a) for a in axis))  # inf, no warning
            if norm < AXIS_EPS:
                raise DescriptionError("zero joint axis", source=source, where=where)
            if not math.isfinite(norm):
                raise DescriptionError(
                    "joint axis too large (its norm overflows)", source=source, where=where
                )
            _check_limits(el.find("limit"), source, where)
    if moving > MAX_MOVING_JOINTS:
        raise DescriptionError(
            f"{moving} moving joints, more than the limit of {MAX_MOVING_JOINTS} "
            "(Pinocchio's data grows with the cube of the joint count)",
            source=source,
        )


def check_model(model, source: str | None = None) -> None:
    """Validate a built model: finite, bounded placements and unit axes.

    Raises:
        DescriptionError: Naming the joint or frame at fault.
    """
    placements = [
        (f"joint {model.names[i]!r}", model.jointPlacements[i]) for i in range(1, model.njoints)
    ]
    placements += [(f"frame {f.name!r}", f.placement) for f in model.frames]
    for where, placement in placements:
        p, R = np.asarray(placement.translation), np.asarray(placement.rotation)
        if not (np.all(np.isfinite(p)) and np.all(np.isfinite(R))):
            raise DescriptionError("non-finite placement", source=source, where=where)
        bound = MAX_LENGTH if where.startswith("joint") else MAX_LENGTH * MAX_JOINTS
        if np.abs(p).max() > bound:
            raise DescriptionError(
                f"placement {p.tolist()} is absurd (|x| > {bound:g} m)", source=source, where=where
            )
    for i in range(1, model.njoints):
        joint = model.joints[i].extract()
        axis = getattr(joint, "axis", None)
        if axis is not None:
            norm = float(np.linalg.norm(axis))
            if not math.isfinite(norm) or abs(norm - 1.0) > 1e-9:
                raise DescriptionError(
                    f"joint axis {np.asarray(axis).tolist()} is not a unit vector",
                    source=source,
                    where=f"joint {model.names[i]!r}",
                )


def _build(pin, text: str, mimic: bool):
    """(model or None, Pinocchio's exception or None, captured C++ stderr) of one parse."""
    with captured_stderr() as captured:
        try:
            return pin.buildModelFromXML(text, mimic=mimic), None, captured
        except Exception as err:  # Pinocchio raises RuntimeError/ValueError on a bad URDF
            return None, err, captured


def model_from_urdf(text: str, source: str | None = None):
    """A ``pinocchio.Model`` from URDF text, checked before and after Pinocchio.

    Args:
        text: The URDF text.
        source: Where it came from, for error messages.

    Raises:
        DescriptionError: The text or the model fails a check (see
            :func:`check_urdf_text`, :func:`check_model`), or Pinocchio
            rejects it (its stderr summarised into the message).
    """
    import pinocchio as pin

    check_urdf_text(text, source)
    model, failure, captured = _build(pin, text, mimic=True)  # a <mimic> follows its joint
    if failure is not None and "mimic" in str(failure).lower():
        # Pinocchio honours a mimic only inside one kinematic tree (e.g. not a hand's
        # mimic of a joint on another branch): such joints then move on their own
        model, failure, captured = _build(pin, text, mimic=False)
        if failure is None:
            warnings.warn(
                f"{source}: Pinocchio cannot honour its <mimic> tags here (a mimic of a "
                "joint on another branch), so those joints move independently",
                RobokinWarning,
                stacklevel=2,
            )
    if failure is not None:
        what = summary_from_stderr(captured[0], str(failure))
        raise DescriptionError(
            f"Pinocchio cannot read the URDF: {what}", source=source
        ) from failure
    check_model(model, source)
    return model
