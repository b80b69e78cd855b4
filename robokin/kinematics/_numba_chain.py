"""Compiled FK + frame Jacobian of one configuration, and the task error (numba).

Imported lazily (numba is the optional ``fast`` extra); the numerical IK
kernel (:mod:`robokin.ik._lm_numba`) calls them once per iteration. They
evaluate the arrays of a :class:`robokin.kinematics.tree.Chain` (kind codes
of :mod:`robokin.kinematics.tree`; a joint about a coordinate axis mixes two
columns of R instead of a full Rodrigues product). The numpy twins are
:func:`robokin.kinematics.tree.fk_jacobian_chain` and
:func:`robokin.kinematics.task.task_error_from_poses`; the batch FK kernels
(many configurations, no Jacobian) are :mod:`robokin.kinematics._numba_kernels`.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from robokin import kernel_cache  # noqa: F401 (the caches' stamps; before any @njit)
from robokin.kinematics.tree import PRISMATIC, REV_X, REV_Y, REV_Z

assert REV_X < REV_Y < REV_Z and PRISMATIC < REV_X  # the kind tests below rely on it


@numba.njit(cache=True)
def fk_jacobian(q, PR, Pp, kind, axis, column, FR, Fp, Z, Org, T, J, R, p, tmp):
    """Pose T (4, 4) and LOCAL_WORLD_ALIGNED Jacobian J (6, n) of the chain at q.

    Z, Org (K, 3), R, tmp (3, 3) and p (3,) are scratch space.
    """
    K = kind.shape[0]
    R[:, :] = 0.0
    R[0, 0] = R[1, 1] = R[2, 2] = 1.0
    p[:] = 0.0
    for k in range(K):
        for i in range(3):
            p[i] += R[i, 0] * Pp[k, 0] + R[i, 1] * Pp[k, 1] + R[i, 2] * Pp[k, 2]
        for i in range(3):
            for j in range(3):
                tmp[i, j] = R[i, 0] * PR[k, 0, j] + R[i, 1] * PR[k, 1, j] + R[i, 2] * PR[k, 2, j]
        R[:, :] = tmp
        ux, uy, uz = axis[k, 0], axis[k, 1], axis[k, 2]
        for i in range(3):
            Z[k, i] = R[i, 0] * ux + R[i, 1] * uy + R[i, 2] * uz
            Org[k, i] = p[i]
        v = q[column[k]]
        kd = kind[k]
        if kd == PRISMATIC:
            for i in range(3):
                p[i] += Z[k, i] * v
            continue
        c, s = math.cos(v), math.sin(v)
        if kd >= REV_X:  # about a coordinate axis: R Rot(q) mixes two columns of R
            a = 1 if kd == REV_X else (2 if kd == REV_Y else 0)
            b = 2 if kd == REV_X else (0 if kd == REV_Y else 1)
            for i in range(3):
                ra, rb = R[i, a], R[i, b]
                R[i, a] = c * ra + s * rb
                R[i, b] = c * rb - s * ra
            continue
        t = 1.0 - c
        m00, m01, m02 = t * ux * ux + c, t * ux * uy - s * uz, t * ux * uz + s * uy
        m10, m11, m12 = t * ux * uy + s * uz, t * uy * uy + c, t * uy * uz - s * ux
        m20, m21, m22 = t * ux * uz - s * uy, t * uy * uz + s * ux, t * uz * uz + c
        for i in range(3):
            a0, a1, a2 = R[i, 0], R[i, 1], R[i, 2]
            R[i, 0] = a0 * m00 + a1 * m10 + a2 * m20
            R[i, 1] = a0 * m01 + a1 * m11 + a2 * m21
            R[i, 2] = a0 * m02 + a1 * m12 + a2 * m22
    for i in range(3):
        T[i, 3] = p[i] + R[i, 0] * Fp[0] + R[i, 1] * Fp[1] + R[i, 2] * Fp[2]
        for j in range(3):
            T[i, j] = R[i, 0] * FR[0, j] + R[i, 1] * FR[1, j] + R[i, 2] * FR[2, j]
    T[3, 0] = T[3, 1] = T[3, 2] = 0.0
    T[3, 3] = 1.0
    J[:, :] = 0.0
    for k in range(K):
        col = column[k]
        zx, zy, zz = Z[k, 0], Z[k, 1], Z[k, 2]
        if kind[k] == PRISMATIC:
            J[0, col] += zx
            J[1, col] += zy
            J[2, col] += zz
        else:
            rx, ry, rz = T[0, 3] - Org[k, 0], T[1, 3] - Org[k, 1], T[2, 3] - Org[k, 2]
            J[0, col] += zy * rz - zz * ry
            J[1, col] += zz * rx - zx * rz
            J[2, col] += zx * ry - zy * rx
            J[3, col] += zx
            J[4, col] += zy
            J[5, col] += zz


@numba.njit(cache=True, inline="always")
def small_rotation_error(Tt, T, E, e):
    """e[3:6] = half the skew part of E = R_t R^T: the rotation from T to Tt, small angles [rad].

    The Gauss-Newton polishing steps' orientation error (T, Tt (4, 4)); E (3, 3)
    receives R_t R^T. Inlined: it sits in their inner loops.
    """
    for a in range(3):
        for b in range(3):
            E[a, b] = Tt[a, 0] * T[b, 0] + Tt[a, 1] * T[b, 1] + Tt[a, 2] * T[b, 2]
    e[3] = 0.5 * (E[2, 1] - E[1, 2])
    e[4] = 0.5 * (E[0, 2] - E[2, 0])
    e[5] = 0.5 * (E[1, 0] - E[0, 1])


@numba.njit(cache=True)
def task_error_from_poses(T, Tt, mask, e, E):
    """Fill e (6,) = mask * [p - p*; log3(R R*^T)] [m, rad]; return (|e|^2, |e_pos|, |e_rot|).

    The compiled twin of :func:`robokin.kinematics.task.task_error_from_poses`
    (same sign; T the frame's pose, Tt the target, (4, 4) each).

    E (3, 3) is scratch space.
    """
    for i in range(3):
        e[i] = T[i, 3] - Tt[i, 3]
        for j in range(3):
            E[i, j] = T[i, 0] * Tt[j, 0] + T[i, 1] * Tt[j, 1] + T[i, 2] * Tt[j, 2]
    wx, wy, wz = E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1]
    s = 0.5 * math.sqrt(wx * wx + wy * wy + wz * wz)
    c = 0.5 * (E[0, 0] + E[1, 1] + E[2, 2] - 1.0)
    theta = math.atan2(s, c)
    if c < -0.99:  # near pi: the axis from the symmetric part
        k = 0
        for i in range(1, 3):
            if E[i, i] > E[k, k]:
                k = i
        a0 = 0.5 * (E[0, k] + E[k, 0]) - (c if k == 0 else 0.0)
        a1 = 0.5 * (E[1, k] + E[k, 1]) - (c if k == 1 else 0.0)
        a2 = 0.5 * (E[2, k] + E[k, 2]) - (c if k == 2 else 0.0)
        nrm = math.sqrt(a0 * a0 + a1 * a1 + a2 * a2)
        if a0 * wx + a1 * wy + a2 * wz < 0.0:
            nrm = -nrm
        e[3], e[4], e[5] = theta * a0 / nrm, theta * a1 / nrm, theta * a2 / nrm
    else:
        f = 0.5 * (1.0 + theta * theta / 6.0) if theta < 1e-4 else 0.5 * theta / s
        e[3], e[4], e[5] = f * wx, f * wy, f * wz
    pe = 0.0
    oe = 0.0
    for i in range(6):
        e[i] *= mask[i]
    for i in range(3):
        pe += e[i] * e[i]
        oe += e[i + 3] * e[i + 3]
    total = pe + oe
    if not math.isfinite(total):
        total = np.inf
    return total, math.sqrt(pe), math.sqrt(oe)


__all__ = ["fk_jacobian", "small_rotation_error", "task_error_from_poses"]
