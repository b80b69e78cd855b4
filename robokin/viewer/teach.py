"""The teach panel's kinematic tree: what the page needs to move the arm by itself.

:func:`teach_spec` reads an arm's kinematic tree (the joint placements, kinds
and axes of :class:`robokin.kinematics.tree.Tree`, the arrays every FK engine
evaluates) and its frame and visual placements into a small JSON-able dict; the
page's JavaScript (:mod:`robokin.viewer.teach_js`) computes forward kinematics
from it in float64 and moves the meshcat nodes of the arm, so the standalone
page needs no server. For a closed chain the spec also holds the passive
joints, the loops and the closed reference configuration; the page closes the
loops itself by Gauss-Newton.

Joint values in the spec are one scalar per Pinocchio joint (an angle [rad]
for revolute and continuous joints, a displacement [m] for prismatic ones);
``q`` of the page is the robot's q (active joints, row order, SI).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pinocchio as pin

from robokin.errors import RobokinError, TeachNotSupported  # noqa: F401 (re-exported)
from robokin.kinematics.tree import PRISMATIC, UNSUPPORTED


def _row_major(M: np.ndarray) -> list[float]:
    return [float(v) for v in np.asarray(M, dtype=float).reshape(-1)]


def _joint_kind(robot, j: int) -> tuple[str, list[float]]:
    """('R' or 'P', unit axis in the joint frame) of Pinocchio joint j, from the robot's tree."""
    model, tree = robot.model, robot.qmap.tree
    if model.nqs[j] == 0 and "Mimic" in model.joints[j].shortname():
        return "R", [0.0, 0.0, 1.0]  # a mimic (a finger) is drawn at its zero, never driven
    if tree.kind[j] == UNSUPPORTED:
        raise TeachNotSupported(
            f"joint {model.names[j]!r} ({model.joints[j].shortname()}) is not a one-DoF "
            "revolute or prismatic joint",
            source=robot.source,
        )
    return ("P" if tree.kind[j] == PRISMATIC else "R"), [float(v) for v in tree.axis[j]]


def _scalar_q(model, full_q: np.ndarray) -> list[float]:
    """One value per joint (continuous joints: the angle of their cos/sin pair)."""
    out = []
    for j in range(1, model.njoints):
        i = model.idx_qs[j]
        if model.nqs[j] == 0:  # a mimic joint: no coordinate of its own
            out.append(0.0)
        elif model.nqs[j] == 2:
            out.append(float(np.arctan2(full_q[i + 1], full_q[i])))
        else:
            out.append(float(full_q[i]))
    return out


def teach_spec(arm, q=None) -> dict:
    """The kinematic tree the teach panel embeds, for an :class:`~robokin.viewer.arm.ArmView`.

    Args:
        arm: The arm (its robot, model, drawn nodes and node path).
        q: The configuration the page starts at (default: the arm's displayed q).

    Returns:
        A JSON-able dict: ``joints`` (per Pinocchio joint: ``parent`` index or
        -1, ``M`` placement in the parent joint's frame, 16 numbers row-major,
        ``kind`` R/P, ``axis``, ``active``/``passive`` column or None),
        ``active`` (per entry of q: name, kind, lower, upper [rad or m]),
        ``frames`` (name, joint, ``M``), ``nodes`` (meshcat path relative to
        the arm, joint, ``M``, column ``scale``), ``tool`` (index in frames),
        ``loops`` (pairs of frame indices), ``reference`` (closed joint values,
        one per joint), ``q0``, ``path`` and ``source``.

    Raises:
        TeachNotSupported: A joint is not a one-DoF revolute/prismatic joint.
    """
    robot, model = arm.robot, arm.model
    source = robot.source
    tree = robot.qmap.tree  # the joint placements and axes every FK engine evaluates
    names = list(robot.joint_names)
    passive = list(robot.passive_joints)
    joints = []
    for j in range(1, model.njoints):
        kind, axis = _joint_kind(robot, j)
        name = model.names[j]
        joints.append(
            {
                "name": name,
                "parent": int(model.parents[j]) - 1,
                "M": _row_major(pin.SE3(tree.R[j], tree.p[j]).homogeneous),
                "kind": kind,
                "axis": axis,
                "active": names.index(name) if name in names else None,
                "passive": passive.index(name) if name in passive else None,
            }
        )
    undriven = [jt["name"] for jt in joints if jt["active"] is None and jt["passive"] is None]
    if undriven and passive:  # an open chain's other joints stay at 0, as in the robot
        raise TeachNotSupported(f"joints not driven by q: {', '.join(undriven)}", source=source)
    # the robot's own limits (+-inf for a continuous joint: its slider spans +-180 deg)
    lower = np.asarray(robot.lower, dtype=float)
    upper = np.asarray(robot.upper, dtype=float)
    by_name = {jt["name"]: jt for jt in joints}
    active = [
        {
            "name": n,
            "kind": "prismatic" if by_name[n]["kind"] == "P" else "revolute",
            "lower": float(lo),
            "upper": float(hi),
        }
        for n, lo, hi in zip(names, lower, upper, strict=True)
    ]
    frame_names = list(arm.frames)
    tool = robot.default_frame
    closure = robot.closure if passive else None
    loops_named = [(lp.frame_a, lp.frame_b) for lp in closure.loops] if closure else []
    for extra in [tool, *(f for pair in loops_named for f in pair)]:
        if extra is not None and extra not in frame_names:
            frame_names.append(extra)
    frames = []
    for name in frame_names:
        f = model.frames[robot.frame_id(name)]
        frames.append(
            {
                "name": name,
                "joint": int(f.parentJoint) - 1,
                "M": _row_major(f.placement.homogeneous),
            }
        )
    nodes = []
    for obj, scale in zip(arm.visual_model.geometryObjects, arm.scales, strict=True):
        nodes.append(
            {
                "path": f"visuals/{obj.name}",
                "joint": int(obj.parentJoint) - 1,
                "M": _row_major(obj.placement.homogeneous),
                "scale": [float(s) for s in scale],
            }
        )
    for k, name in enumerate(arm.frames):
        nodes.append({"path": f"frames/{name}", "frame": k, "scale": [1.0, 1.0, 1.0, 1.0]})
    if passive:
        reference = _scalar_q(model, robot.closure.reference())
    else:
        reference = [0.0] * len(joints)
    q0 = arm.q if q is None else np.asarray(q, dtype=float).reshape(-1)
    return {
        "name": str(robot.name),
        "source": str(source) if source is not None else str(robot.name),
        "path": arm.scene.vis[arm.path].path.lower(),
        "joints": joints,
        "active": active,
        "frames": frames,
        "nodes": nodes,
        "tool": frame_names.index(tool) if tool in frame_names else None,
        "loops": [[frame_names.index(a), frame_names.index(b)] for a, b in loops_named],
        "reference": reference,
        "q0": [float(v) for v in q0],
    }


TEACH_CSS = """
#robokin-teach { position: absolute; left: 10px; top: 10px; width: 330px;
  max-height: calc(100% - 70px); overflow-y: auto;
  font: 12px/1.35 system-ui, -apple-system, "Segoe UI", sans-serif; color: #1d2330;
  background: rgba(255,255,255,0.86); padding: 8px 10px; border-radius: 6px;
  box-shadow: 0 1px 4px rgba(0,0,0,0.2); }
#robokin-teach .rk-title { font-weight: 600; font-size: 14px; margin-bottom: 4px; }
#robokin-teach .rk-joint { display: flex; align-items: center; gap: 4px; margin: 2px 0; }
#robokin-teach .rk-joint label { width: 58px; overflow: hidden; text-overflow: ellipsis; }
#robokin-teach .rk-joint input[type=range] { flex: 1; min-width: 80px; }
#robokin-teach .rk-joint input[type=number] { width: 62px; }
#robokin-teach .rk-unit { width: 24px; color: #555; }
#robokin-teach #rk-status { min-height: 1.3em; color: #a0301c; margin: 2px 0; }
#robokin-teach .rk-jog-row input[type=number] { width: 48px; }
#robokin-teach .rk-keys { color: #555; font-size: 11px; }
#robokin-teach .rk-jog-grid { display: grid; grid-template-columns: repeat(6, 1fr); gap: 3px;
  margin: 4px 0; }
#robokin-teach .rk-jog-grid button { font: inherit; padding: 2px 0; }
#robokin-teach #tool-pose { font: 11px/1.3 ui-monospace, "DejaVu Sans Mono", monospace;
  margin: 4px 0 0; white-space: pre; }
"""


def script_json(text: str) -> str:
    r"""JSON text made safe inside a ``<script>`` element.

    ``</`` could close the element and ``<!--`` switches the HTML parser into
    its escaped script state (where a later ``</script>`` no longer closes it);
    both only occur inside JSON strings, where ``\/`` and ``\u0021`` mean the same.
    """
    return text.replace("</", "<\\/").replace("<!--", "<\\u0021--")


def teach_js(spec: dict, live_ws: str | None = None) -> str:
    """The page's teach-panel JavaScript for a :func:`teach_spec` (``viewer`` must exist).

    Args:
        spec: The kinematic tree.
        live_ws: Websocket path of the live server's jog endpoint (None: a
            standalone page, no jog).
    """
    code = (Path(__file__).parent / "static" / "teach.js").read_text(encoding="utf-8")
    # embedded in a <script>: JSON (floats as repr, exact in float64; +-Infinity limits
    # stay JavaScript literals)
    data = script_json(json.dumps(spec, separators=(",", ":")))
    options = script_json(json.dumps({"live": live_ws} if live_ws else {}))
    css = script_json(json.dumps(TEACH_CSS))
    return (
        f"{code}\n(function () {{ var s = document.createElement('style'); "
        f"s.textContent = {css}; document.head.appendChild(s); }})();\n"
        f"robokinTeach(viewer, {data}, {options});\n"
    )
