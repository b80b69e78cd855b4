"""Analytic Jacobian of a chain's predicted marker points (one FK pass).

Each parameter's column is the velocity of every marker point under the
elementary motion the parameter drives, all in the measurement frame:

- a translation along a unit axis ``u``: dy = u (placement and frame x, y, z
  along the axes of the frame they correct; a prismatic joint's offset
  along its axis);
- a rotation about a unit axis ``u`` through a point ``c``: dy = u x (y - c)
  (a revolute joint's offset about its axis; roll, pitch, yaw of a
  correction T(xyz) Rz(yaw) Ry(pitch) Rx(roll) about z, Rz(yaw) y and
  Rz(yaw) Ry(pitch) x of the frame before the rotation, through its origin);
- a marker coordinate: dy = the tip link's axis, for that marker only;
- a joint's compliance: its offset's column times the gravity torque tau(q).

Valid at any parameter value (the rpy axes are those of the current
angles); the tests check it against central finite differences.
"""

from __future__ import annotations

import numpy as np

from robokin.calibration.chain import ChainModel, _axis_motion
from robokin.spatial import T_from_xyz_rpy, rot_y, rot_z


def _rpy_axes(R: np.ndarray, rpy: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotation axes of roll, pitch, yaw (columns) after a frame of rotation R."""
    ez = np.array([0.0, 0.0, 1.0])
    ey = rot_z(rpy[2])[:3, :3] @ np.array([0.0, 1.0, 0.0])
    ex = (rot_z(rpy[2]) @ rot_y(rpy[1]))[:3, :3] @ np.array([1.0, 0.0, 0.0])
    return R @ np.stack([ex, ey, ez], axis=1)


def _six(D, y, R, rpy, c, first):
    """Columns first..first+5: translations along R's axes, rotations about the rpy axes at c."""
    D[..., first : first + 3] = R[:, None, :, :]
    axes = _rpy_axes(R, rpy)  # (l, 3, 3)
    lever = y - c[:, None, :]  # (l, K, 3)
    for i in range(3):
        D[..., first + 3 + i] = np.cross(axes[:, None, :, i], lever)


def marker_jacobian(model: ChainModel, theta: np.ndarray, F: np.ndarray, Q: np.ndarray):
    """Predicted marker points and their derivatives.

    Args:
        model: The chain.
        theta: Parameters (P,).
        F: T_meas_base (4, 4) the frame correction applies to.
        Q: Joint values (l, n).

    Returns:
        (Y, D): Y (l, K, 3) the predicted points [m] (as ``model.predict``);
        D (l, K, 3, P) dY/dtheta.
    """
    Q = np.atleast_2d(np.asarray(Q, dtype=float))
    n, K, P = len(Q), len(model.markers), model.size
    d = theta[model.sl_frame]
    W = np.broadcast_to(T_from_xyz_rpy(d[:3], d[3:]) @ F, (n, 4, 4)).copy()
    place = theta[model.sl_place].reshape(-1, 6)
    values = model.joint_values(theta, Q)
    records, k = [], 0
    for j in model.joints:
        if not j.is_moving:
            W = W @ j.origin
            continue
        A = W @ j.origin @ T_from_xyz_rpy(place[k, :3], (0.0, 0.0, 0.0))
        B = A @ T_from_xyz_rpy((0.0, 0.0, 0.0), place[k, 3:])
        records.append((A, B, j))
        W = B @ _axis_motion(j.axis, values[:, k], j.kind == "prismatic")
        k += 1
    m = model.marker_points(theta)
    Rt = W[:, :3, :3]
    Y = np.einsum("lij,kj->lki", Rt, m) + W[:, None, :3, 3]
    D = np.zeros((n, K, 3, P))
    for k, (A, B, j) in enumerate(records):
        _six(D, Y, A[:, :3, :3], place[k, 3:], A[:, :3, 3], model.sl_place.start + 6 * k)
        u = B[:, :3, :3] @ j.axis  # (l, 3)
        col = model.sl_offset.start + k
        if j.kind == "prismatic":
            D[..., col] = u[:, None, :]
        else:
            D[..., col] = np.cross(u[:, None, :], Y - B[:, None, :3, 3])
    tau = model.torques(Q) if model.urdf_text is not None else None
    if tau is not None:
        cols = np.arange(model.sl_offset.start, model.sl_offset.stop)
        D[..., model.sl_elastic] = D[..., cols] * tau[:, None, None, :]
    I3 = np.broadcast_to(np.eye(3), (n, 3, 3))
    _six(D, Y, I3, d[3:], np.broadcast_to(d[:3], (n, 3)), model.sl_frame.start)
    for i in range(K):
        start = model.sl_markers.start + 3 * i
        D[:, i, :, start : start + 3] = Rt
    return Y, D
