"""DH frames placed on the joint axes of a serial chain, and the table they give.

Input: the chain's moving joints as lines in the base link at q = 0 (a point
and a unit direction each, the direction being the URDF axis, so that a
positive q turns or slides the same way), the tip pose at q = 0, and the joint
types. Output: a :class:`~robokin.dh.table.DHTable` whose FK equals the
chain's for every q, with q unchanged (same order, same sign).

Each DH frame's z is put along a joint axis with the axis's own sign, its x
along the common normal to the next axis; where that normal is not unique
(parallel or anti-parallel axes, coincident axes) the choice that makes d zero
is taken. Where consecutive axes are nearly parallel and their exact common
normal would lie farther from the previous frame than the arm's reach (issue
13: axes 1e-10..1e-6 rad from parallel give d of 1e5..1e9 m), the row is a
Hayati row: the frame origin is where the next axis crosses the plane across
the previous axis (d = 0), and the small tilt is alpha and beta. Everything the
table cannot express (frame 0 in the base link, the tip in frame N) goes into
``base`` and ``tool``. See docs/dh_from_urdf.md.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robokin.dh.table import DHRow, DHTable, Pose
from robokin.dh.transforms import rot_x, rot_y, rpy_from_R

PARALLEL_TOL = 1e-10  # |u_i x u_j| below this: the axes are treated as parallel [rad]
ZERO_TOL = 1e-12  # lengths below this are written as 0 [m]


@dataclass(frozen=True)
class Axis:
    """A joint axis at q = 0, in the base link.

    Attributes:
        point: A point of the axis line [m].
        direction: Unit direction (the sense in which q is positive).
        joint: ``revolute`` or ``prismatic``.
        lower: Lower limit of q.
        upper: Upper limit of q.
        label: The URDF joint name (kept as the row's name when it is a valid label).
    """

    point: np.ndarray
    direction: np.ndarray
    joint: str
    lower: float
    upper: float
    label: str | None = None


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _perpendicular(z: np.ndarray, hint: np.ndarray | None = None) -> np.ndarray:
    """A unit vector perpendicular to z: the part of ``hint`` across z if usable."""
    for h in ([] if hint is None else [hint]) + [np.eye(3)[0], np.eye(3)[1], np.eye(3)[2]]:
        v = h - np.dot(h, z) * z
        if np.linalg.norm(v) > 1e-6:
            return _unit(v)
    raise AssertionError("unreachable: one of x, y, z is across any unit z")


def _project(point: np.ndarray, line_point: np.ndarray, line_dir: np.ndarray) -> np.ndarray:
    return line_point + np.dot(point - line_point, line_dir) * line_dir


def _frame(origin: np.ndarray, z: np.ndarray, x: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    x = _unit(x - np.dot(x, z) * z)  # exactly orthonormal
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, np.cross(z, x), z, origin
    return T


def _common_normal(p1, u1, p2, u2, anchor, prefer):
    """The common normal of lines (p1, u1) and (p2, u2).

    Returns (foot on line 1, foot on line 2, unit x along the normal). For
    parallel lines the normal through ``anchor`` (a point of line 1) is taken,
    so that d = 0; for coincident lines x is None (any x across u1 will do).
    The sense of x is the one closer to ``prefer`` (the previous frame's x), so
    that the theta offset is within [-pi/2, pi/2] (a may then be negative, as in
    the vendors' tables); on a tie, the one that makes a >= 0.
    """
    c = np.cross(u1, u2)
    s = np.linalg.norm(c)
    if s < PARALLEL_TOL:
        foot2 = _project(anchor, p2, u2)
        gap = foot2 - anchor
        gap -= np.dot(gap, u1) * u1
        if np.linalg.norm(gap) < ZERO_TOL:
            return anchor, foot2, None
        return anchor, foot2, _sense(_unit(gap), gap, prefer)
    n = c / s
    # foot on line 1 from cross products (accurate even for nearly parallel lines, where
    # 1 - (u1.u2)^2 would cancel), then the foot on line 2 as its projection, so that the
    # connecting vector is exactly across line 2
    t1 = float(np.dot(np.cross(p2 - p1, u2), c)) / (s * s)
    foot1 = p1 + t1 * u1
    foot2 = _project(foot1, p2, u2)
    return foot1, foot2, _sense(n, foot2 - foot1, prefer)


def _sense(x, gap, prefer):
    c = float(np.dot(x, prefer))
    if abs(c) > 1e-9:
        return x if c > 0 else -x
    return x if np.dot(gap, x) >= 0 else -x


def _reach(axes: list[Axis], T_tip: np.ndarray) -> float:
    """The arm's size [m]: the path base -> axis points -> tip (at least 1 mm)."""
    pts = [np.zeros(3)] + [a.point for a in axes] + [T_tip[:3, 3]]
    return max(sum(float(np.linalg.norm(b - a)) for a, b in zip(pts, pts[1:], strict=False)), 1e-3)


def _far_normal(p1, u1, p2, u2, anchor, reach) -> bool:
    """Nearly parallel lines whose common normal lies farther than ``reach`` from anchor."""
    c = np.cross(u1, u2)
    s = float(np.linalg.norm(c))
    if s < PARALLEL_TOL:
        return False
    t1 = float(np.dot(np.cross(p2 - p1, u2), c)) / (s * s)
    foot1 = p1 + t1 * u1
    return float(np.linalg.norm(foot1 - anchor)) > reach


def _basis(x: np.ndarray, z: np.ndarray) -> np.ndarray:
    R = np.empty((3, 3))
    R[:, 0], R[:, 1], R[:, 2] = x, np.cross(z, x), z
    return R


def _hayati_frame_dh(prev: np.ndarray, p: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Frame k of a standard-DH Hayati row: Rz(theta) Tx(a) Rx(alpha) Ry(beta) from prev."""
    o, z0 = prev[:3, 3], prev[:3, 2]
    o_k = p + (float(np.dot(o - p, z0)) / float(np.dot(u, z0))) * u  # axis k+1 x plane
    gap = o_k - o
    gap -= np.dot(gap, z0) * z0
    x = prev[:3, 0] if np.linalg.norm(gap) < ZERO_TOL else _sense(_unit(gap), gap, prev[:3, 0])
    B = _basis(x, z0)
    ux, uy, uz = B.T @ u  # = (sin b, -sin a cos b, cos a cos b)
    alpha, beta = np.arctan2(-uy, uz), np.arctan2(ux, np.hypot(uy, uz))
    T = np.eye(4)
    T[:3, :3] = B @ (rot_x(alpha) @ rot_y(beta))[:3, :3]
    T[:3, 3] = o_k
    return T


def _hayati_frame_mdh(o: np.ndarray, u1: np.ndarray, p2, u2, hint) -> tuple[np.ndarray, np.ndarray]:
    """Frame on axis (o, u1) of a modified-DH Hayati row to axis (p2, u2), and the next anchor.

    The row from this frame is Rx(alpha) Ry(beta) Tx(a) Rz(theta) Tz(d): Tx(a)
    runs across u2 to the foot P of o on axis 2, which is the next anchor.
    """
    P = _project(o, p2, u2)
    gap = P - o
    x2 = _perpendicular(u2, hint) if np.linalg.norm(gap) < ZERO_TOL else _unit(gap)
    F = _basis(x2, u2)
    ux, uy, uz = F.T @ u1  # = (-sin b cos a, sin a, cos b cos a)
    sg = 1.0 if uz >= 0 else -1.0
    alpha = np.arctan2(uy, sg * np.hypot(ux, uz))
    beta = np.arctan2(-ux * sg, uz * sg)
    R = F @ (rot_y(-beta) @ rot_x(-alpha))[:3, :3]
    return _frame(o, u1, R[:, 0]), P


def _params_dh_hayati(F0: np.ndarray, F1: np.ndarray) -> tuple[float, ...]:
    """alpha, a, d, theta, beta with F0^-1 F1 = Rz(theta) Tz(d) Tx(a) Rx(alpha) Ry(beta)."""
    R = F0[:3, :3].T @ F1[:3, :3]
    p = F0[:3, :3].T @ (F1[:3, 3] - F0[:3, 3])
    sg = 1.0 if R[2, 2] >= 0 else -1.0  # sign of cos(alpha), |beta| < pi/2
    alpha = np.arctan2(R[2, 1], sg * np.hypot(R[2, 0], R[2, 2]))
    beta = np.arctan2(-R[2, 0] * sg, R[2, 2] * sg)
    theta = np.arctan2(-R[0, 1] * sg, R[1, 1] * sg)
    a = p[0] * np.cos(theta) + p[1] * np.sin(theta)
    return float(alpha), float(a), float(p[2]), float(theta), float(beta)


def _params_mdh_hayati(F0: np.ndarray, F1: np.ndarray) -> tuple[float, ...]:
    """alpha, a, d, theta, beta with F0^-1 F1 = Rx(alpha) Ry(beta) Tx(a) Rz(theta) Tz(d)."""
    R = F0[:3, :3].T @ F1[:3, :3]
    p = F0[:3, :3].T @ (F1[:3, 3] - F0[:3, 3])
    beta = np.arctan2(R[0, 2], np.hypot(R[1, 2], R[2, 2]))
    alpha = np.arctan2(-R[1, 2], R[2, 2])
    N0 = (rot_x(alpha) @ rot_y(beta))[:3, :3]
    M = N0.T @ R
    theta = np.arctan2(M[1, 0], M[0, 0])
    q = N0.T @ p
    return float(alpha), float(q[0]), float(q[2]), float(theta), float(beta)


def _params_dh(F0: np.ndarray, F1: np.ndarray) -> tuple[float, float, float, float]:
    """alpha, a, d, theta with F0^-1 F1 = Rz(theta) Tz(d) Tx(a) Rx(alpha)."""
    x0, y0, z0, o0 = F0[:3, 0], F0[:3, 1], F0[:3, 2], F0[:3, 3]
    x1, z1, o1 = F1[:3, 0], F1[:3, 2], F1[:3, 3]
    theta = np.arctan2(np.dot(x1, y0), np.dot(x1, x0))
    alpha = np.arctan2(np.dot(np.cross(z0, z1), x1), np.dot(z0, z1))
    return float(alpha), float(np.dot(o1 - o0, x1)), float(np.dot(o1 - o0, z0)), float(theta)


def _params_mdh(F0: np.ndarray, F1: np.ndarray) -> tuple[float, float, float, float]:
    """alpha, a, d, theta with F0^-1 F1 = Rx(alpha) Tx(a) Rz(theta) Tz(d)."""
    x0, z0, o0 = F0[:3, 0], F0[:3, 2], F0[:3, 3]
    x1, z1, o1 = F1[:3, 0], F1[:3, 2], F1[:3, 3]
    alpha = np.arctan2(np.dot(np.cross(z0, z1), x0), np.dot(z0, z1))
    theta = np.arctan2(np.dot(np.cross(x0, x1), z1), np.dot(x0, x1))
    return float(alpha), float(np.dot(o1 - o0, x0)), float(np.dot(o1 - o0, z1)), float(theta)


def _clean(value: float) -> float:
    return 0.0 if abs(value) < ZERO_TOL else value


def frames_dh(axes: list[Axis], T_tip: np.ndarray, hayati: set | None = None) -> list[np.ndarray]:
    """Standard DH frames 0..N at q = 0 in the base link (z_{i-1} on axis i).

    Rows made Hayati rows (see the module docstring) are added to ``hayati``.
    """
    n = len(axes)
    p = [a.point for a in axes]
    u = [a.direction for a in axes]
    reach = _reach(axes, T_tip)
    hayati = set() if hayati is None else hayati
    # frame 0: on axis 1, at the foot of the base origin, x as close to the base x as possible
    o = _project(np.zeros(3), p[0], u[0])
    frames = [_frame(o, u[0], _perpendicular(u[0], np.eye(3)[0]))]
    for k in range(1, n):  # frame k: z on axis k+1, x the common normal from axis k
        prev = frames[-1]
        if _far_normal(p[k - 1], u[k - 1], p[k], u[k], prev[:3, 3], reach):
            frames.append(_hayati_frame_dh(prev, p[k], u[k]))
            hayati.add(k)  # row k holds the transform from axis k to axis k+1
            continue
        _, foot2, x = _common_normal(p[k - 1], u[k - 1], p[k], u[k], prev[:3, 3], prev[:3, 0])
        if x is None:  # coincident axes: keep the previous x (theta offset 0, a = 0)
            x = _perpendicular(u[k], prev[:3, 0])
        frames.append(_frame(foot2, u[k], x))
    # frame N: z along axis N (alpha_N = 0), origin at the foot of the tip origin (a_N = 0),
    # x as close to the tip's x as possible
    last = frames[-1]
    o = _project(T_tip[:3, 3], last[:3, 3], last[:3, 2])
    frames.append(_frame(o, last[:3, 2], _perpendicular(last[:3, 2], T_tip[:3, 0])))
    return frames


def frames_mdh(axes: list[Axis], T_tip: np.ndarray, hayati: set | None = None) -> list[np.ndarray]:
    """Modified DH frames 0..N at q = 0 in the base link (z_i on axis i).

    Rows made Hayati rows (see the module docstring) are added to ``hayati``.
    """
    n = len(axes)
    p = [a.point for a in axes]
    u = [a.direction for a in axes]
    reach = _reach(axes, T_tip)
    hayati = set() if hayati is None else hayati
    o = _project(np.zeros(3), p[0], u[0])
    frames = [_frame(o, u[0], _perpendicular(u[0], np.eye(3)[0]))]  # frame 0 on axis 1
    anchor = o
    for k in range(n - 1):  # frame k+1: z on axis k+1, x the common normal to axis k+2
        if _far_normal(p[k], u[k], p[k + 1], u[k + 1], anchor, reach):
            frame, anchor = _hayati_frame_mdh(anchor, u[k], p[k + 1], u[k + 1], frames[-1][:3, 0])
            frames.append(frame)
            hayati.add(k + 2)  # row k+2 holds the transform from axis k+1 to axis k+2
            continue
        foot1, foot2, x = _common_normal(p[k], u[k], p[k + 1], u[k + 1], anchor, frames[-1][:3, 0])
        if x is None:  # coincident axes: any x across them; the previous x if possible
            x = _perpendicular(u[k], frames[-1][:3, 0])
        frames.append(_frame(foot1, u[k], x))
        anchor = foot2
    # frame N: on axis N at the foot of the previous normal (d_N = 0 unless N = 1),
    # x as close to the tip's x as possible
    frames.append(_frame(anchor, u[n - 1], _perpendicular(u[n - 1], T_tip[:3, 0])))
    return frames


def table_from_axes(
    name: str,
    convention: str,
    axes: list[Axis],
    T_tip: np.ndarray,
    description: str | None = None,
    source: str | None = None,
) -> DHTable:
    """The DH table whose frames sit on the given axes (see the module docstring).

    Args:
        name: Table name.
        convention: ``dh`` or ``mdh``.
        axes: The moving joints, base to tip, at q = 0 in the base link.
        T_tip: (4, 4) pose of the tip link at q = 0 in the base link.
        description: Carried into the table.
        source: For error messages.

    Returns:
        The table: base = frame 0 in the base link, tool = tip in frame N.
    """
    hayati: set[int] = set()
    frames = (frames_dh if convention == "dh" else frames_mdh)(axes, T_tip, hayati)
    params = _params_dh if convention == "dh" else _params_mdh
    params_hayati = _params_dh_hayati if convention == "dh" else _params_mdh_hayati
    rows = []
    for i, axis in enumerate(axes, 1):
        if i in hayati:
            values = params_hayati(frames[i - 1], frames[i])
        else:
            values = (*params(frames[i - 1], frames[i]), 0.0)
        alpha, a, d, theta, beta = (_clean(v) for v in values)
        rows.append(
            DHRow(
                alpha=alpha,
                a=a,
                d=d,
                theta=theta,
                beta=beta if abs(beta) > 1e-15 else 0.0,
                joint=axis.joint,
                lower=axis.lower,
                upper=axis.upper,
                label=axis.label,
                parent=i - 1,
            )
        )
    base = frames[0]
    tool = np.linalg.inv(frames[-1]) @ T_tip
    return DHTable(
        name=name,
        convention=convention,
        rows=tuple(rows),
        base=_pose(base),
        tool=_pose(tool),
        description=description,
        source=source,
    )


def _pose(T: np.ndarray) -> Pose:
    return Pose(
        xyz=tuple(_clean(float(v)) for v in T[:3, 3]),
        rpy=tuple(_clean(float(v)) for v in rpy_from_R(T)),
    )
