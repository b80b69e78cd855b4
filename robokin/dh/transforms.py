"""Homogeneous transforms of DH rows, in plain numpy.

These are the library's own DH products (used to place URDF origins and by the
calibration model). The tests check them, and every generated URDF, against a
separate DH product written in the tests.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from robokin.dh.table import DHRow, DHTable
from robokin.errors import JointError
from robokin.spatial import (  # noqa: F401 (re-exported: the old home of these helpers)
    T_from_xyz_rpy,
    rot_x,
    rot_y,
    rot_z,
    rpy_from_R,
    trans,
)


def dh_matrix(
    alpha: float, a: float, d: float, theta: float, convention: str, beta: float = 0.0
) -> np.ndarray:
    """(4, 4) transform of one DH row with given (total) parameters.

    Args:
        alpha: Twist [rad].
        a: Length [m].
        d: Offset [m].
        theta: Angle [rad].
        convention: ``dh``: Rz(theta) Tz(d) Tx(a) Rx(alpha) Ry(beta); ``mdh``:
            Rx(alpha) Ry(beta) Tx(a) Rz(theta) Tz(d).
        beta: Hayati's twist about y [rad] (0: the plain convention).

    """
    if beta:
        if convention == "dh":
            return dh_matrix(alpha, a, d, theta, convention) @ rot_y(beta)
        return rot_x(alpha) @ rot_y(beta) @ trans(x=a) @ rot_z(theta) @ trans(z=d)
    ca, sa = np.cos(alpha), np.sin(alpha)
    ct, st = np.cos(theta), np.sin(theta)
    if convention == "dh":
        return np.array(
            [
                [ct, -st * ca, st * sa, a * ct],
                [st, ct * ca, -ct * sa, a * st],
                [0.0, sa, ca, d],
                [0.0, 0.0, 0.0, 1.0],
            ]
        )
    return np.array(
        [
            [ct, -st, 0.0, a],
            [st * ca, ct * ca, -sa, -sa * d],
            [st * sa, ct * sa, ca, ca * d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def row_matrix(row: DHRow, q: float, convention: str) -> np.ndarray:
    """(4, 4) transform of a row at joint value ``q`` ([rad] or [m])."""
    theta = row.theta + (q if row.joint == "revolute" else 0.0)
    d = row.d + (q if row.joint == "prismatic" else 0.0)
    return dh_matrix(row.alpha, row.a, d, theta, convention, row.beta)


def split_row(row: DHRow, convention: str) -> tuple[np.ndarray, np.ndarray]:
    """Split a row into the constant parts before and after its joint motion.

    ``A_i(q) = pre @ M(q) @ post`` where M is Rz(q) or Tz(q) about the joint
    frame's z axis (:func:`split_params` of the row's numbers).
    """
    return split_params(row.a, row.alpha, row.d, row.theta, convention, row.beta)


def split_params(
    a: float, alpha: float, d: float, theta: float, convention: str, beta: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """(pre, post) (4, 4) of a row with these numbers [m, rad]: ``A(q) = pre @ M(q) @ post``.

    Standard DH: pre = Rz(theta) Tz(d), post = Tx(a) Rx(alpha) Ry(beta).
    Modified DH: pre = Rx(alpha) Ry(beta) Tx(a) Rz(theta) Tz(d), post = I.
    """
    if convention == "dh":
        post = trans(x=a) @ rot_x(alpha)
        return rot_z(theta) @ trans(z=d), post @ rot_y(beta) if beta else post
    pre = rot_x(alpha) @ rot_y(beta) if beta else rot_x(alpha)
    return pre @ trans(x=a) @ rot_z(theta) @ trans(z=d), np.eye(4)


def frames_from_table(table: DHTable, q_moving: Sequence[float]) -> dict[str, np.ndarray]:
    """Poses in ``base_link`` of ``link_0``..``link_N`` and ``tool0``.

    Args:
        table: The DH table.
        q_moving: One value per moving row (active and passive), in row order.

    Returns:
        Mapping frame name -> (4, 4) pose in ``base_link``.

    """
    q_moving = list(q_moving)
    if len(q_moving) != len(table.moving_rows):
        raise JointError(
            f"expected {len(table.moving_rows)} joint values, got {len(q_moving)}",
            source=table.source or table.name,
        )
    values = dict(zip(table.moving_rows, q_moving, strict=True))
    poses = [table.base.matrix()]
    for i, row in enumerate(table.rows, 1):
        poses.append(poses[row.parent] @ row_matrix(row, values.get(i, 0.0), table.convention))
    out = {f"link_{k}": T for k, T in enumerate(poses)}
    out["tool0"] = poses[-1] @ table.tool.matrix()
    return out
