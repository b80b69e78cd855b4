"""Numba kernels for batch FK (imported lazily: numba is the optional ``fast`` extra).

Compiled once and cached on disk (``cache=True``), parallel over configurations.
Each configuration keeps its pose in scalars: nothing is allocated per row.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import prange

REVOLUTE, PRISMATIC, REV_X, REV_Y, REV_Z = 0, 1, 2, 3, 4


@numba.njit(parallel=True, cache=True, nogil=True)
def fk_chain(Q, PR, Pp, kind, axis, column, FR, Fp, out):  # noqa: D103
    N = Q.shape[0]
    K = kind.shape[0]
    for n in prange(N):
        r00, r01, r02 = 1.0, 0.0, 0.0
        r10, r11, r12 = 0.0, 1.0, 0.0
        r20, r21, r22 = 0.0, 0.0, 1.0
        p0, p1, p2 = 0.0, 0.0, 0.0
        for k in range(K):
            # T <- T * placement_k
            x, y, z = Pp[k, 0], Pp[k, 1], Pp[k, 2]
            p0 += r00 * x + r01 * y + r02 * z
            p1 += r10 * x + r11 * y + r12 * z
            p2 += r20 * x + r21 * y + r22 * z
            a00, a01, a02 = PR[k, 0, 0], PR[k, 0, 1], PR[k, 0, 2]
            a10, a11, a12 = PR[k, 1, 0], PR[k, 1, 1], PR[k, 1, 2]
            a20, a21, a22 = PR[k, 2, 0], PR[k, 2, 1], PR[k, 2, 2]
            b00 = r00 * a00 + r01 * a10 + r02 * a20
            b01 = r00 * a01 + r01 * a11 + r02 * a21
            b02 = r00 * a02 + r01 * a12 + r02 * a22
            b10 = r10 * a00 + r11 * a10 + r12 * a20
            b11 = r10 * a01 + r11 * a11 + r12 * a21
            b12 = r10 * a02 + r11 * a12 + r12 * a22
            b20 = r20 * a00 + r21 * a10 + r22 * a20
            b21 = r20 * a01 + r21 * a11 + r22 * a21
            b22 = r20 * a02 + r21 * a12 + r22 * a22
            r00, r01, r02 = b00, b01, b02
            r10, r11, r12 = b10, b11, b12
            r20, r21, r22 = b20, b21, b22
            q = Q[n, column[k]]
            kk = kind[k]
            if kk == PRISMATIC:
                ux, uy, uz = axis[k, 0] * q, axis[k, 1] * q, axis[k, 2] * q
                p0 += r00 * ux + r01 * uy + r02 * uz
                p1 += r10 * ux + r11 * uy + r12 * uz
                p2 += r20 * ux + r21 * uy + r22 * uz
                continue
            c = math.cos(q)
            s = math.sin(q)
            if kk == REV_Z:  # columns 0, 1 rotate
                r00, r01 = c * r00 + s * r01, c * r01 - s * r00
                r10, r11 = c * r10 + s * r11, c * r11 - s * r10
                r20, r21 = c * r20 + s * r21, c * r21 - s * r20
            elif kk == REV_Y:  # columns 2, 0 rotate
                r00, r02 = c * r00 - s * r02, c * r02 + s * r00
                r10, r12 = c * r10 - s * r12, c * r12 + s * r10
                r20, r22 = c * r20 - s * r22, c * r22 + s * r20
            elif kk == REV_X:  # columns 1, 2 rotate
                r01, r02 = c * r01 + s * r02, c * r02 - s * r01
                r11, r12 = c * r11 + s * r12, c * r12 - s * r11
                r21, r22 = c * r21 + s * r22, c * r22 - s * r21
            else:  # Rodrigues about a unit axis
                ux, uy, uz = axis[k, 0], axis[k, 1], axis[k, 2]
                t = 1.0 - c
                m00, m01, m02 = t * ux * ux + c, t * ux * uy - s * uz, t * ux * uz + s * uy
                m10, m11, m12 = t * ux * uy + s * uz, t * uy * uy + c, t * uy * uz - s * ux
                m20, m21, m22 = t * ux * uz - s * uy, t * uy * uz + s * ux, t * uz * uz + c
                b00 = r00 * m00 + r01 * m10 + r02 * m20
                b01 = r00 * m01 + r01 * m11 + r02 * m21
                b02 = r00 * m02 + r01 * m12 + r02 * m22
                b10 = r10 * m00 + r11 * m10 + r12 * m20
                b11 = r10 * m01 + r11 * m11 + r12 * m21
                b12 = r10 * m02 + r11 * m12 + r12 * m22
                b20 = r20 * m00 + r21 * m10 + r22 * m20
                b21 = r20 * m01 + r21 * m11 + r22 * m21
                b22 = r20 * m02 + r21 * m12 + r22 * m22
                r00, r01, r02 = b00, b01, b02
                r10, r11, r12 = b10, b11, b12
                r20, r21, r22 = b20, b21, b22
        # frame placement in its parent joint
        x, y, z = Fp[0], Fp[1], Fp[2]
        out[n, 0, 3] = p0 + r00 * x + r01 * y + r02 * z
        out[n, 1, 3] = p1 + r10 * x + r11 * y + r12 * z
        out[n, 2, 3] = p2 + r20 * x + r21 * y + r22 * z
        for j in range(3):
            out[n, 0, j] = r00 * FR[0, j] + r01 * FR[1, j] + r02 * FR[2, j]
            out[n, 1, j] = r10 * FR[0, j] + r11 * FR[1, j] + r12 * FR[2, j]
            out[n, 2, j] = r20 * FR[0, j] + r21 * FR[1, j] + r22 * FR[2, j]
        out[n, 3, 0] = 0.0
        out[n, 3, 1] = 0.0
        out[n, 3, 2] = 0.0
        out[n, 3, 3] = 1.0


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
