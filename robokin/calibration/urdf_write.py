"""The calibrated URDF: the input text with only the calibrated joint origins changed.

Each calibrated joint's ``<origin xyz=... rpy=...>`` attributes are rewritten
in place (an ``<origin/>`` is inserted when the joint has none); every other
byte of the file (meshes, inertias, other branches, comments) is kept. A
joint's zero offset is folded into its origin (origin @ motion(offset)), so
the joint reading q sits where the calibrated model puts it.
"""

from __future__ import annotations

import re

import numpy as np

from robokin.calibration.chain import ChainModel, _axis_motion
from robokin.dh.transforms import rpy_from_R
from robokin.errors import DescriptionError

_ORIGIN = re.compile(r"<origin\b[^>]*?/?>", re.S)


def _joint_span(text: str, name: str, source: str) -> tuple[int, int]:
    pattern = re.compile(r"<joint\b[^>]*\bname\s*=\s*([\"'])" + re.escape(name) + r"\1[^>]*>", re.S)
    found = [m for m in pattern.finditer(text) if re.search(r"\btype\s*=", m.group(0))]
    if len(found) != 1:
        raise DescriptionError(
            f"joint {name!r} found {len(found)} times in the text; cannot rewrite it", source=source
        )
    start = found[0].start()
    end = text.find("</joint>", start)
    close = text.find("/>", start)
    head_end = text.find(">", start)
    if end < 0 or (close >= 0 and close + 1 == head_end):
        end = head_end + 1  # <joint .../> (no body)
    return start, end


def _fmt(values) -> str:
    return " ".join(repr(float(v) + 0.0) for v in values)  # + 0.0: no "-0.0"


def _set_attr(tag: str, key: str, value: str) -> str:
    pattern = re.compile(r"(\b" + key + r"\s*=\s*)([\"'])[^\"']*\2")
    if pattern.search(tag):
        return pattern.sub(lambda m: f"{m.group(1)}{m.group(2)}{value}{m.group(2)}", tag, count=1)
    tail = "/>" if tag.endswith("/>") else ">"
    return tag[: -len(tail)].rstrip() + f' {key}="{value}"' + tail


def calibrated_origins(model: ChainModel, theta: np.ndarray) -> dict[str, np.ndarray]:
    """Joint name -> calibrated (4, 4) origin (placement correction and offset folded in).

    Only the joints whose correction or offset is not zero are listed.
    """
    out = {}
    offsets = theta[model.sl_offset]
    place = theta[model.sl_place].reshape(-1, 6)
    k = 0
    for j, origin in zip(model.joints, model.origins(theta), strict=True):
        if j.is_moving and not (offsets[k] or place[k].any()):
            k += 1
        elif j.is_moving:
            motion = _axis_motion(j.axis, np.array([offsets[k]]), j.kind == "prismatic")[0]
            out[j.name] = origin @ motion
            k += 1
    return out


def urdf_with_origins(text: str, origins: dict[str, np.ndarray], source: str = "<urdf>") -> str:
    """``text`` with the ``<origin>`` of each named joint set to the given (4, 4) pose."""
    for name, T in origins.items():
        start, end = _joint_span(text, name, source)
        body = text[start:end]
        xyz, rpy = _fmt(T[:3, 3]), _fmt(rpy_from_R(T[:3, :3]))
        m = _ORIGIN.search(body)
        if m:
            tag = _set_attr(_set_attr(m.group(0), "xyz", xyz), "rpy", rpy)
            body = body[: m.start()] + tag + body[m.end() :]
        else:
            head = body.find(">") + 1
            body = body[:head] + f'\n    <origin xyz="{xyz}" rpy="{rpy}"/>' + body[head:]
        text = text[:start] + body + text[end:]
    return text
