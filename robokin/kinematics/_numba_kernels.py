"""Numba kernels for batch FK (imported lazily: numba is the optional ``fast`` extra).

They evaluate the arrays of a :class:`robokin.kinematics.tree.Chain`.

Compiled once and cached on disk (``cache=True``), parallel over blocks of
configurations (``prange``). A block keeps its poses in a (14, BLOCK) scratch
array (structure of arrays, so the updates vectorise); nothing else is allocated.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import prange

from robokin.kinematics.tree import PRISMATIC, REV_X, REV_Y, REV_Z


@numba.njit(parallel=True, cache=True, nogil=True)
def count_bad(Q, lower, upper):
    """(rows with a NaN/inf, finite rows outside [lower, upper]) of Q (N, n)."""
    N, n = Q.shape
    code = np.zeros(N, dtype=np.int8)  # 1 byte per row: 0 ok, 1 out of limits, 2 NaN/inf
    for i in prange(N):
        c = 0
        for j in range(n):
            v = Q[i, j]
            if not math.isfinite(v):
                c = 2
                break
            if v < lower[j] or v > upper[j]:
                c = 1
        code[i] = c
    nonfinite = 0
    outside = 0
    for i in range(N):
        if code[i] == 2:
            nonfinite += 1
        elif code[i] == 1:
            outside += 1
    return nonfinite, outside


# ---------------------------------------------------------------------------
# Blocked kernel: structure-of-arrays over BLOCK configurations, so that LLVM
# vectorises the pose updates and a polynomial sincos (fdlibm's kernels with a
# Cody-Waite reduction; within 1 ulp of libm for |q| < 1e5 rad, libm beyond).

BLOCK = 128
_PIO2_1 = 1.57079632673412561417e00  # first 33 bits of pi/2
_PIO2_2 = 6.07710050630396597660e-11  # next 33 bits
_PIO2_2T = 2.02226624879595063154e-21  # pi/2 - _PIO2_1 - _PIO2_2
_TWO_OVER_PI = 6.36619772367581382433e-01
_S1, _S2, _S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
_S4, _S5, _S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
_C1, _C2, _C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
_C4, _C5, _C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11
_BIG = 1.0e5


@numba.njit(inline="always", fastmath={"contract"})
def _sincos(x):
    n = math.floor(x * _TWO_OVER_PI + 0.5)
    y = ((x - n * _PIO2_1) - n * _PIO2_2) - n * _PIO2_2T
    z = y * y
    sy = y + z * y * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))))
    r = z * z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6)))))
    hz = 0.5 * z
    w = 1.0 - hz
    cy = w + (((1.0 - w) - hz) + r)
    i = np.int64(n) & 3
    s = cy if (i & 1) else sy
    c = sy if (i & 1) else cy
    s = -s if (i & 2) else s
    c = -c if ((i + 1) & 2) else c
    return s, c


@numba.njit(inline="always", fastmath={"contract"})
def _apply_joint(W, m, PR, Pp, kind, axis, column, k, Q, start):
    """Joint k of a chain for the m poses of a block: pose <- pose * placement * motion(q).

    The one joint-application helper of the compiled side (the numpy side's is
    :func:`robokin.kinematics.tree.apply_joint`). W (14, BLOCK) holds the
    block's rotations, origins and a sin/cos scratch, structure of arrays.
    """
    r00, r01, r02, r10, r11, r12 = W[0], W[1], W[2], W[3], W[4], W[5]
    r20, r21, r22, p0, p1, p2 = W[6], W[7], W[8], W[9], W[10], W[11]
    C, S = W[12], W[13]
    x, y, z = Pp[k, 0], Pp[k, 1], Pp[k, 2]
    a00, a01, a02 = PR[k, 0, 0], PR[k, 0, 1], PR[k, 0, 2]
    a10, a11, a12 = PR[k, 1, 0], PR[k, 1, 1], PR[k, 1, 2]
    a20, a21, a22 = PR[k, 2, 0], PR[k, 2, 1], PR[k, 2, 2]
    if k == 0:  # R = I, p = 0: the product is the placement itself (bit-identical)
        for b in range(m):
            p0[b], p1[b], p2[b] = x, y, z
            r00[b], r01[b], r02[b] = a00, a01, a02
            r10[b], r11[b], r12[b] = a10, a11, a12
            r20[b], r21[b], r22[b] = a20, a21, a22
    for b in range(m if k > 0 else 0):
        u0, u1, u2 = r00[b], r01[b], r02[b]
        p0[b] += u0 * x + u1 * y + u2 * z
        r00[b] = u0 * a00 + u1 * a10 + u2 * a20
        r01[b] = u0 * a01 + u1 * a11 + u2 * a21
        r02[b] = u0 * a02 + u1 * a12 + u2 * a22
        u0, u1, u2 = r10[b], r11[b], r12[b]
        p1[b] += u0 * x + u1 * y + u2 * z
        r10[b] = u0 * a00 + u1 * a10 + u2 * a20
        r11[b] = u0 * a01 + u1 * a11 + u2 * a21
        r12[b] = u0 * a02 + u1 * a12 + u2 * a22
        u0, u1, u2 = r20[b], r21[b], r22[b]
        p2[b] += u0 * x + u1 * y + u2 * z
        r20[b] = u0 * a00 + u1 * a10 + u2 * a20
        r21[b] = u0 * a01 + u1 * a11 + u2 * a21
        r22[b] = u0 * a02 + u1 * a12 + u2 * a22
    col = column[k]
    kk = kind[k]
    if kk == PRISMATIC:
        ux, uy, uz = axis[k, 0], axis[k, 1], axis[k, 2]
        for b in range(m):
            q = Q[start + b, col]
            p0[b] += (r00[b] * ux + r01[b] * uy + r02[b] * uz) * q
            p1[b] += (r10[b] * ux + r11[b] * uy + r12[b] * uz) * q
            p2[b] += (r20[b] * ux + r21[b] * uy + r22[b] * uz) * q
        return
    for b in range(m):
        S[b], C[b] = _sincos(Q[start + b, col])
    for b in range(m):  # libm for huge angles (rare; keeps the loop above branch-free)
        q = Q[start + b, col]
        if abs(q) > _BIG:
            S[b], C[b] = math.sin(q), math.cos(q)
    if kk == REV_Z:
        for b in range(m):
            c, s = C[b], S[b]
            u0, u1 = r00[b], r01[b]
            r00[b], r01[b] = c * u0 + s * u1, c * u1 - s * u0
            u0, u1 = r10[b], r11[b]
            r10[b], r11[b] = c * u0 + s * u1, c * u1 - s * u0
            u0, u1 = r20[b], r21[b]
            r20[b], r21[b] = c * u0 + s * u1, c * u1 - s * u0
    elif kk == REV_Y:
        for b in range(m):
            c, s = C[b], S[b]
            u0, u2 = r00[b], r02[b]
            r00[b], r02[b] = c * u0 - s * u2, c * u2 + s * u0
            u0, u2 = r10[b], r12[b]
            r10[b], r12[b] = c * u0 - s * u2, c * u2 + s * u0
            u0, u2 = r20[b], r22[b]
            r20[b], r22[b] = c * u0 - s * u2, c * u2 + s * u0
    elif kk == REV_X:
        for b in range(m):
            c, s = C[b], S[b]
            u1, u2 = r01[b], r02[b]
            r01[b], r02[b] = c * u1 + s * u2, c * u2 - s * u1
            u1, u2 = r11[b], r12[b]
            r11[b], r12[b] = c * u1 + s * u2, c * u2 - s * u1
            u1, u2 = r21[b], r22[b]
            r21[b], r22[b] = c * u1 + s * u2, c * u2 - s * u1
    else:
        ux, uy, uz = axis[k, 0], axis[k, 1], axis[k, 2]
        for b in range(m):
            c, s = C[b], S[b]
            t = 1.0 - c
            m00, m01, m02 = t * ux * ux + c, t * ux * uy - s * uz, t * ux * uz + s * uy
            m10, m11, m12 = t * ux * uy + s * uz, t * uy * uy + c, t * uy * uz - s * ux
            m20, m21, m22 = t * ux * uz - s * uy, t * uy * uz + s * ux, t * uz * uz + c
            u0, u1, u2 = r00[b], r01[b], r02[b]
            r00[b] = u0 * m00 + u1 * m10 + u2 * m20
            r01[b] = u0 * m01 + u1 * m11 + u2 * m21
            r02[b] = u0 * m02 + u1 * m12 + u2 * m22
            u0, u1, u2 = r10[b], r11[b], r12[b]
            r10[b] = u0 * m00 + u1 * m10 + u2 * m20
            r11[b] = u0 * m01 + u1 * m11 + u2 * m21
            r12[b] = u0 * m02 + u1 * m12 + u2 * m22
            u0, u1, u2 = r20[b], r21[b], r22[b]
            r20[b] = u0 * m00 + u1 * m10 + u2 * m20
            r21[b] = u0 * m01 + u1 * m11 + u2 * m21
            r22[b] = u0 * m02 + u1 * m12 + u2 * m22


@numba.njit(parallel=True, cache=True, nogil=True, fastmath={"contract"})
def fk_chain(Q, PR, Pp, kind, axis, column, FR, Fp, lower, upper, out):
    """Fill out (N, 4, 4); return (rows with NaN/inf, finite rows outside [lower, upper])."""
    N, n = Q.shape
    K = kind.shape[0]
    nblocks = (N + BLOCK - 1) // BLOCK
    counts = np.zeros((nblocks, 2), dtype=np.int64)
    for blk in prange(nblocks):
        start = blk * BLOCK
        m = min(BLOCK, N - start)
        nonfinite = 0
        outside = 0
        for b in range(m):  # the input check, while the rows are in cache
            code = 0
            for j in range(n):
                v = Q[start + b, j]
                if not math.isfinite(v):
                    code = 2
                elif code == 0 and (v < lower[j] or v > upper[j]):
                    code = 1
            if code == 2:
                nonfinite += 1
            elif code == 1:
                outside += 1
        counts[blk, 0] = nonfinite
        counts[blk, 1] = outside
        W = np.empty((14, BLOCK))
        r00, r01, r02, r10, r11, r12 = W[0], W[1], W[2], W[3], W[4], W[5]
        r20, r21, r22, p0, p1, p2 = W[6], W[7], W[8], W[9], W[10], W[11]
        for b in range(m):
            r00[b], r01[b], r02[b] = 1.0, 0.0, 0.0
            r10[b], r11[b], r12[b] = 0.0, 1.0, 0.0
            r20[b], r21[b], r22[b] = 0.0, 0.0, 1.0
            p0[b], p1[b], p2[b] = 0.0, 0.0, 0.0
        for k in range(K):
            _apply_joint(W, m, PR, Pp, kind, axis, column, k, Q, start)
        x, y, z = Fp[0], Fp[1], Fp[2]
        f00, f01, f02 = FR[0, 0], FR[0, 1], FR[0, 2]
        f10, f11, f12 = FR[1, 0], FR[1, 1], FR[1, 2]
        f20, f21, f22 = FR[2, 0], FR[2, 1], FR[2, 2]
        for b in range(m):
            o = out[start + b]
            u0, u1, u2 = r00[b], r01[b], r02[b]
            o[0, 0] = u0 * f00 + u1 * f10 + u2 * f20
            o[0, 1] = u0 * f01 + u1 * f11 + u2 * f21
            o[0, 2] = u0 * f02 + u1 * f12 + u2 * f22
            o[0, 3] = p0[b] + u0 * x + u1 * y + u2 * z
            u0, u1, u2 = r10[b], r11[b], r12[b]
            o[1, 0] = u0 * f00 + u1 * f10 + u2 * f20
            o[1, 1] = u0 * f01 + u1 * f11 + u2 * f21
            o[1, 2] = u0 * f02 + u1 * f12 + u2 * f22
            o[1, 3] = p1[b] + u0 * x + u1 * y + u2 * z
            u0, u1, u2 = r20[b], r21[b], r22[b]
            o[2, 0] = u0 * f00 + u1 * f10 + u2 * f20
            o[2, 1] = u0 * f01 + u1 * f11 + u2 * f21
            o[2, 2] = u0 * f02 + u1 * f12 + u2 * f22
            o[2, 3] = p2[b] + u0 * x + u1 * y + u2 * z
            o[3, 0] = 0.0
            o[3, 1] = 0.0
            o[3, 2] = 0.0
            o[3, 3] = 1.0
    return counts[:, 0].sum(), counts[:, 1].sum()
