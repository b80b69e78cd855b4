"""Rotations and small spatial helpers, in plain numpy (a leaf module: imports nothing of robokin).

Conventions (contract section 3):

- ``rpy`` is URDF's (roll, pitch, yaw) with R = Rz(yaw) Ry(pitch) Rx(roll),
  pitch in [-pi/2, pi/2].
- ``zyz`` is (phi, theta, psi) with R = Rz(phi) Ry(theta) Rz(psi), theta in [0, pi].
- Twists and Jacobian columns are [v; omega] (Pinocchio's order).

Angles in [rad], lengths in [m]. ``Rx``/``Ry``/``Rz`` are (3, 3) rotations,
``rot_x``/``rot_y``/``rot_z``/``trans`` (4, 4) homogeneous transforms.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

#: Joint motions :func:`joint_motion_from_twist` tells apart.
REVOLUTE_MOTION, PRISMATIC_MOTION = "revolute", "prismatic"


def Rx(angle: float) -> np.ndarray:
    """(3, 3) rotation about x by ``angle`` [rad]."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def Ry(angle: float) -> np.ndarray:
    """(3, 3) rotation about y by ``angle`` [rad]."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def Rz(angle: float) -> np.ndarray:
    """(3, 3) rotation about z by ``angle`` [rad]."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_x(angle: float) -> np.ndarray:
    """(4, 4) rotation about x by ``angle`` [rad] (numpy's cos/sin, as the URDF writer uses)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def rot_y(angle: float) -> np.ndarray:
    """(4, 4) rotation about y by ``angle`` [rad]."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1.0]])


def rot_z(angle: float) -> np.ndarray:
    """(4, 4) rotation about z by ``angle`` [rad]."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def trans(x: float = 0.0, y: float = 0.0, z: float = 0.0) -> np.ndarray:
    """(4, 4) translation by (x, y, z) [m]."""
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


def R_from_rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """(3, 3) rotation Rz(yaw) Ry(pitch) Rx(roll)."""
    return Rz(yaw) @ Ry(pitch) @ Rx(roll)


def R_from_zyz(phi: float, theta: float, psi: float) -> np.ndarray:
    """(3, 3) rotation Rz(phi) Ry(theta) Rz(psi)."""
    return Rz(phi) @ Ry(theta) @ Rz(psi)


def T_from_xyz_rpy(xyz: Sequence[float], rpy: Sequence[float]) -> np.ndarray:
    """URDF origin to a (4, 4) matrix: Trans(xyz) Rz(yaw) Ry(pitch) Rx(roll)."""
    T = rot_z(rpy[2]) @ rot_y(rpy[1]) @ rot_x(rpy[0])
    T[:3, 3] = xyz
    return T


def rpy_from_R(R: np.ndarray, lock_tol: float = 0.0) -> tuple[float, float, float]:
    """URDF roll, pitch, yaw [rad] of a rotation matrix, R = Rz(y) Ry(p) Rx(r).

    pitch in [-pi/2, pi/2]. At pitch = +-pi/2 only roll -+ yaw is defined and
    yaw = 0 is returned (also when cos(pitch) <= ``lock_tol``). Roll is solved
    last, from Rx(roll) = Ry(-p) Rz(-y) R, so Rz(y) Ry(p) Rx(r) reproduces R to
    rounding also near pitch = +-pi/2, where yaw and roll taken separately from
    R's entries lose their precision.
    """
    R = np.asarray(R, dtype=float)[:3, :3]
    cp = float(np.hypot(R[0, 0], R[1, 0]))
    pitch = float(np.arctan2(-R[2, 0], cp))
    yaw = float(np.arctan2(R[1, 0], R[0, 0])) if cp > lock_tol else 0.0
    M = (rot_y(-pitch) @ rot_z(-yaw))[:3, :3] @ R
    roll = float(np.arctan2(M[2, 1], M[1, 1]))
    return roll, pitch, yaw


def zyz_from_R(R: np.ndarray) -> np.ndarray:
    """ZYZ Euler angles (phi, theta, psi) [rad] with R = Rz(phi) Ry(theta) Rz(psi).

    theta in [0, pi]. At theta = 0 or pi (sin theta < 1e-12) only phi + psi
    (theta = 0) or psi - phi (theta = pi) is defined; phi = 0 is returned then.
    """
    R = np.asarray(R, dtype=float)
    r13, r23, r33 = R[0, 2], R[1, 2], R[2, 2]
    st = math.hypot(r13, r23)
    theta = math.atan2(st, r33)
    if st > 1e-12:
        phi = math.atan2(r23, r13)
        psi = math.atan2(R[2, 1], -R[2, 0])
    elif r33 > 0:  # theta = 0: R = Rz(phi + psi)
        phi, psi = 0.0, math.atan2(R[1, 0], R[0, 0])
    else:  # theta = pi: R = Rz(phi) Ry(pi) Rz(psi) = Ry(pi) Rz(psi - phi)
        phi, psi = 0.0, math.atan2(R[0, 1], R[1, 1])
    return np.array([phi, theta, psi])


def skew(u: np.ndarray) -> np.ndarray:
    """Cross-product matrices [u]x, (..., 3, 3) for vectors u (..., 3)."""
    u = np.asarray(u, dtype=float)
    K = np.zeros((*u.shape[:-1], 3, 3))
    K[..., 0, 1], K[..., 0, 2] = -u[..., 2], u[..., 1]
    K[..., 1, 0], K[..., 1, 2] = u[..., 2], -u[..., 0]
    K[..., 2, 0], K[..., 2, 1] = -u[..., 1], u[..., 0]
    return K


def R_from_axis_angle(axis: np.ndarray, c: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Rodrigues: rotations (..., 3, 3) about a unit ``axis`` (3,) by angles of cos c, sin s.

    ``c`` and ``s`` (...,) are cos and sin of the angles (so callers that
    already have them do not compute them twice).
    """
    K = skew(axis)
    c, s = np.asarray(c)[..., None, None], np.asarray(s)[..., None, None]
    return np.eye(3) + s * K + (1.0 - c) * (K @ K)


def exp3(w: np.ndarray) -> np.ndarray:
    """Rotations (..., 3, 3) of rotation vectors w (..., 3) [rad] (the SO(3) exponential)."""
    w = np.asarray(w, dtype=float)
    angle = np.linalg.norm(w, axis=-1)
    safe = np.where(angle > 0.0, angle, 1.0)
    K = skew(w / safe[..., None])
    c, s = np.cos(angle)[..., None, None], np.sin(angle)[..., None, None]
    return np.eye(3) + s * K + (1.0 - c) * (K @ K)


def log3(R: np.ndarray) -> np.ndarray:
    """Rotation vectors (..., 3) [rad], angle in [0, pi], of rotations R (..., 3, 3).

    The angle is atan2(sin, cos) of the antisymmetric part and the trace, so it
    keeps full precision near 0; near pi, where the antisymmetric part
    vanishes, the axis comes from the symmetric part, (R + R^T)/2 - cos I =
    (1 - cos) u u^T.
    """
    R = np.asarray(R, dtype=float)
    v = np.stack(
        [R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]], -1
    )
    sin = 0.5 * np.linalg.norm(v, axis=-1)
    cos = 0.5 * (np.trace(R, axis1=-2, axis2=-1) - 1.0)
    angle = np.arctan2(sin, cos)
    small = angle < 1e-4
    safe = np.where(small | (sin <= 0.0), 1.0, sin)
    factor = np.where(small, 0.5 * (1.0 + angle**2 / 6.0), 0.5 * angle / safe)
    w = v * factor[..., None]
    near_pi = cos < -0.99
    if np.any(near_pi):
        Rn, c, vn, an = R[near_pi], cos[near_pi], v[near_pi], angle[near_pi]
        B = 0.5 * (Rn + np.swapaxes(Rn, -1, -2)) - c[:, None, None] * np.eye(3)
        k = np.argmax(np.diagonal(B, axis1=-2, axis2=-1), axis=-1)
        rows = np.arange(len(B))
        u = B[rows, :, k]
        u = u / np.linalg.norm(u, axis=-1, keepdims=True)
        sign = np.where(np.sum(u * vn, axis=-1) < 0.0, -1.0, 1.0)
        w[near_pi] = u * (sign * an)[:, None]
    return w


def joint_motion_from_twist(twist: np.ndarray, tol: float = 1e-12) -> tuple[str, np.ndarray] | None:
    """The motion of a one-DoF joint from its twist (a Jacobian column), [v; omega] (6,).

    Returns:
        (``"revolute"``, unit axis) for a pure rotation (v = 0, as a joint's
        motion subspace in its own frame), (``"prismatic"``, unit axis) for a
        pure translation, None for anything else (a helical motion, a rotation
        about an axis off the origin).

    """
    twist = np.asarray(twist, dtype=float).reshape(6)
    v, w = twist[:3], twist[3:]
    nv, nw = float(np.linalg.norm(v)), float(np.linalg.norm(w))
    if nw > 0.5 and nv < tol:
        return REVOLUTE_MOTION, w / nw
    if nw < tol and nv > 0.5:
        return PRISMATIC_MOTION, v / nv
    return None


def R_from_quaternion(quat: np.ndarray) -> np.ndarray:
    """Rotation matrices (l, 3, 3) of unit quaternions (l, 4) ordered x, y, z, w."""
    x, y, z, w = (quat[:, k] for k in range(4))
    R = np.empty((len(quat), 3, 3))
    R[:, 0, 0] = 1 - 2 * (y * y + z * z)
    R[:, 0, 1] = 2 * (x * y - z * w)
    R[:, 0, 2] = 2 * (x * z + y * w)
    R[:, 1, 0] = 2 * (x * y + z * w)
    R[:, 1, 1] = 1 - 2 * (x * x + z * z)
    R[:, 1, 2] = 2 * (y * z - x * w)
    R[:, 2, 0] = 2 * (x * z - y * w)
    R[:, 2, 1] = 2 * (y * z + x * w)
    R[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return R


def quaternion_from_R(R: np.ndarray) -> np.ndarray:
    """Unit quaternions (l, 4), x, y, z, w with w >= 0, of rotations (l, 3, 3) (Pinocchio's)."""
    import pinocchio as pin

    out = np.empty((len(R), 4))
    for k, Rk in enumerate(R):
        out[k] = pin.Quaternion(np.asarray(Rk)).normalized().coeffs()
    out[out[:, 3] < 0] *= -1.0
    return out


__all__ = [
    "R_from_axis_angle",
    "R_from_quaternion",
    "R_from_rpy",
    "R_from_zyz",
    "Rx",
    "Ry",
    "Rz",
    "T_from_xyz_rpy",
    "exp3",
    "joint_motion_from_twist",
    "log3",
    "quaternion_from_R",
    "rot_x",
    "rot_y",
    "rot_z",
    "rpy_from_R",
    "skew",
    "trans",
    "zyz_from_R",
]
