"""Numba kernels for batch FK (imported lazily: numba is the optional ``fast`` extra).

They evaluate the arrays of a :class:`robokin.kinematics.tree.Chain`.

Compiled once and cached on disk (``cache=True``), parallel over tiles of
configurations (``prange``). A tile is worked through in blocks of BLOCK
configurations. A block's poses live in one flat scratch array, structure of
arrays: row ``r`` of the pose is ``W[r * BLOCK + b]``. The row offsets are
compile-time constants, so LLVM sees that the rows never overlap and vectorises
each joint's update; the block's joint values are transposed once into rows
too, so that the sines and cosines are computed by contiguous, vectorised loops.
A block whose values are all finite, inside the limits and below ``_BIG`` (the
usual case) is checked by one vectorised pass; only a block that fails it is
counted row by row (and gets libm's sine for huge angles).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import prange

from robokin import kernel_cache  # noqa: F401 (the caches' stamps; before any @njit)
from robokin.kinematics.tree import PRISMATIC, REV_X, REV_Y, REV_Z

# ---------------------------------------------------------------------------
# Blocked kernel: structure-of-arrays over BLOCK configurations, so that LLVM
# vectorises the pose updates and a polynomial sincos (fdlibm's kernels with a
# Cody-Waite reduction; within 1 ulp of libm for |q| < 1e5 rad, libm beyond).

BLOCK = 128
TILE = 16  # blocks per prange iteration (one scratch allocation each)
# rows of the scratch array: R (9), p (3), sin, cos
(_R00, _R01, _R02, _R10, _R11, _R12, _R20, _R21, _R22, _P0, _P1, _P2, _S, _C) = (
    i * BLOCK for i in range(14)
)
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
def _put(W, b, first, m00, m01, m02, m10, m11, m12, m20, m21, m22, x, y, z):
    """Pose b of the block <- pose b * [M | t] (or [M | t] itself for the first joint)."""
    if first:
        W[_R00 + b], W[_R01 + b], W[_R02 + b] = m00, m01, m02
        W[_R10 + b], W[_R11 + b], W[_R12 + b] = m10, m11, m12
        W[_R20 + b], W[_R21 + b], W[_R22 + b] = m20, m21, m22
        W[_P0 + b], W[_P1 + b], W[_P2 + b] = x, y, z
        return
    u0, u1, u2 = W[_R00 + b], W[_R01 + b], W[_R02 + b]
    W[_P0 + b] += u0 * x + u1 * y + u2 * z
    W[_R00 + b] = u0 * m00 + u1 * m10 + u2 * m20
    W[_R01 + b] = u0 * m01 + u1 * m11 + u2 * m21
    W[_R02 + b] = u0 * m02 + u1 * m12 + u2 * m22
    u0, u1, u2 = W[_R10 + b], W[_R11 + b], W[_R12 + b]
    W[_P1 + b] += u0 * x + u1 * y + u2 * z
    W[_R10 + b] = u0 * m00 + u1 * m10 + u2 * m20
    W[_R11 + b] = u0 * m01 + u1 * m11 + u2 * m21
    W[_R12 + b] = u0 * m02 + u1 * m12 + u2 * m22
    u0, u1, u2 = W[_R20 + b], W[_R21 + b], W[_R22 + b]
    W[_P2 + b] += u0 * x + u1 * y + u2 * z
    W[_R20 + b] = u0 * m00 + u1 * m10 + u2 * m20
    W[_R21 + b] = u0 * m01 + u1 * m11 + u2 * m21
    W[_R22 + b] = u0 * m02 + u1 * m12 + u2 * m22


@numba.njit(inline="always", fastmath={"contract"})
def _apply_joint(W, QT, m, k, first, PR, Pp, kind, axis, column, exact):
    """Joint k of a chain for the m poses of a block: pose <- pose * placement * motion(q).

    The one joint-application helper of the compiled side (the numpy side's is
    :func:`robokin.kinematics.tree.apply_joint`). ``M = A @ motion(q)`` is formed
    per pose from the placement A and sin/cos, then composed by :func:`_put`.
    ``first``: the pose is the identity (so the product is [M | t] itself);
    ``exact``: some |q| of the block exceeds ``_BIG`` (libm's sine for those).
    """
    x, y, z = Pp[k, 0], Pp[k, 1], Pp[k, 2]
    a00, a01, a02 = PR[k, 0, 0], PR[k, 0, 1], PR[k, 0, 2]
    a10, a11, a12 = PR[k, 1, 0], PR[k, 1, 1], PR[k, 1, 2]
    a20, a21, a22 = PR[k, 2, 0], PR[k, 2, 1], PR[k, 2, 2]
    row = column[k] * BLOCK
    kk = kind[k]
    if kk == PRISMATIC:  # t + A u q
        ux, uy, uz = axis[k, 0], axis[k, 1], axis[k, 2]
        v0 = a00 * ux + a01 * uy + a02 * uz
        v1 = a10 * ux + a11 * uy + a12 * uz
        v2 = a20 * ux + a21 * uy + a22 * uz
        for b in range(m):
            q = QT[row + b]
            _put(W, b, first, a00, a01, a02, a10, a11, a12, a20, a21, a22,
                 x + v0 * q, y + v1 * q, z + v2 * q)  # fmt: skip
        return
    for b in range(m):
        W[_S + b], W[_C + b] = _sincos(QT[row + b])
    if exact:  # libm for huge angles (rare; keeps the loop above branch-free)
        for b in range(m):
            q = QT[row + b]
            if abs(q) > _BIG:
                W[_S + b], W[_C + b] = math.sin(q), math.cos(q)
    if kk == REV_Z:  # columns 0, 1 of A mixed: (c A0 + s A1, c A1 - s A0, A2)
        for b in range(m):
            s, c = W[_S + b], W[_C + b]
            _put(W, b, first, c * a00 + s * a01, c * a01 - s * a00, a02,
                 c * a10 + s * a11, c * a11 - s * a10, a12,
                 c * a20 + s * a21, c * a21 - s * a20, a22, x, y, z)  # fmt: skip
    elif kk == REV_Y:  # (c A0 - s A2, A1, c A2 + s A0)
        for b in range(m):
            s, c = W[_S + b], W[_C + b]
            _put(W, b, first, c * a00 - s * a02, a01, c * a02 + s * a00,
                 c * a10 - s * a12, a11, c * a12 + s * a10,
                 c * a20 - s * a22, a21, c * a22 + s * a20, x, y, z)  # fmt: skip
    elif kk == REV_X:  # (A0, c A1 + s A2, c A2 - s A1)
        for b in range(m):
            s, c = W[_S + b], W[_C + b]
            _put(W, b, first, a00, c * a01 + s * a02, c * a02 - s * a01,
                 a10, c * a11 + s * a12, c * a12 - s * a11,
                 a20, c * a21 + s * a22, c * a22 - s * a21, x, y, z)  # fmt: skip
    else:  # any unit axis: A @ Rodrigues(axis, q)
        ux, uy, uz = axis[k, 0], axis[k, 1], axis[k, 2]
        for b in range(m):
            s, c = W[_S + b], W[_C + b]
            t = 1.0 - c
            n00, n01, n02 = t * ux * ux + c, t * ux * uy - s * uz, t * ux * uz + s * uy
            n10, n11, n12 = t * ux * uy + s * uz, t * uy * uy + c, t * uy * uz - s * ux
            n20, n21, n22 = t * ux * uz - s * uy, t * uy * uz + s * ux, t * uz * uz + c
            _put(W, b, first,
                 a00 * n00 + a01 * n10 + a02 * n20, a00 * n01 + a01 * n11 + a02 * n21,
                 a00 * n02 + a01 * n12 + a02 * n22,
                 a10 * n00 + a11 * n10 + a12 * n20, a10 * n01 + a11 * n11 + a12 * n21,
                 a10 * n02 + a11 * n12 + a12 * n22,
                 a20 * n00 + a21 * n10 + a22 * n20, a20 * n01 + a21 * n11 + a22 * n21,
                 a20 * n02 + a21 * n12 + a22 * n22, x, y, z)  # fmt: skip


@numba.njit(inline="always", fastmath={"contract"})
def _block_ok(Qf, i0, count, LO, HI):
    """Whether the values Qf[i0:i0 + count] are all finite, within _BIG and their limits.

    LO/HI hold the limits tiled along a block's flattened rows; NaN fails every
    comparison. One branch-free (vectorised) pass.
    """
    bad = False
    for i in range(count):
        v = Qf[i0 + i]
        bad |= not ((v >= LO[i]) & (v <= HI[i]) & (abs(v) <= _BIG))
    return not bad


@numba.njit(inline="always")
def _count_rows(Q, start, m, lower, upper):
    """(rows with a NaN/inf, finite rows outside [lower, upper]) of a block, row by row."""
    nonfinite = 0
    outside = 0
    for b in range(m):
        code = 0
        for j in range(Q.shape[1]):
            v = Q[start + b, j]
            if not math.isfinite(v):
                code = 2
            elif code == 0 and (v < lower[j] or v > upper[j]):
                code = 1
        if code == 2:
            nonfinite += 1
        elif code == 1:
            outside += 1
    return nonfinite, outside


@numba.njit(parallel=True, cache=True, nogil=True)
def count_bad(Q, lower, upper):
    """(rows with a NaN/inf, finite rows outside [lower, upper]) of Q (N, n)."""
    N = Q.shape[0]
    nblocks = (N + BLOCK - 1) // BLOCK
    counts = np.zeros((nblocks, 2), dtype=np.int64)
    for blk in prange(nblocks):
        start = blk * BLOCK
        bad, off = _count_rows(Q, start, min(BLOCK, N - start), lower, upper)
        counts[blk, 0] = bad
        counts[blk, 1] = off
    return counts[:, 0].sum(), counts[:, 1].sum()


@numba.njit(inline="always", fastmath={"contract"})
def _store(W, m, FR, Fp, of, start):
    """out[start + b] = pose b @ frame placement, as a full 4x4 (of: out flattened)."""
    x, y, z = Fp[0], Fp[1], Fp[2]
    f00, f01, f02 = FR[0, 0], FR[0, 1], FR[0, 2]
    f10, f11, f12 = FR[1, 0], FR[1, 1], FR[1, 2]
    f20, f21, f22 = FR[2, 0], FR[2, 1], FR[2, 2]
    for b in range(m):
        i = (start + b) * 16
        u0, u1, u2 = W[_R00 + b], W[_R01 + b], W[_R02 + b]
        of[i + 0] = u0 * f00 + u1 * f10 + u2 * f20
        of[i + 1] = u0 * f01 + u1 * f11 + u2 * f21
        of[i + 2] = u0 * f02 + u1 * f12 + u2 * f22
        of[i + 3] = W[_P0 + b] + u0 * x + u1 * y + u2 * z
        u0, u1, u2 = W[_R10 + b], W[_R11 + b], W[_R12 + b]
        of[i + 4] = u0 * f00 + u1 * f10 + u2 * f20
        of[i + 5] = u0 * f01 + u1 * f11 + u2 * f21
        of[i + 6] = u0 * f02 + u1 * f12 + u2 * f22
        of[i + 7] = W[_P1 + b] + u0 * x + u1 * y + u2 * z
        u0, u1, u2 = W[_R20 + b], W[_R21 + b], W[_R22 + b]
        of[i + 8] = u0 * f00 + u1 * f10 + u2 * f20
        of[i + 9] = u0 * f01 + u1 * f11 + u2 * f21
        of[i + 10] = u0 * f02 + u1 * f12 + u2 * f22
        of[i + 11] = W[_P2 + b] + u0 * x + u1 * y + u2 * z
        of[i + 12] = 0.0
        of[i + 13] = 0.0
        of[i + 14] = 0.0
        of[i + 15] = 1.0


@numba.njit(inline="always", fastmath={"contract"})
def _fk_tile(tile, Q, PR, Pp, kind, axis, column, FR, Fp, lower, upper, out, LO, HI):
    """The blocks of one tile; returns (rows with NaN/inf, finite rows outside the limits)."""
    N, n = Q.shape
    K = kind.shape[0]
    nblocks = (N + BLOCK - 1) // BLOCK
    Qf = Q.reshape(N * n)
    of = out.reshape(N * 16)
    W = np.empty(14 * BLOCK)
    QT = np.empty(max(n, 1) * BLOCK)
    nonfinite = 0
    outside = 0
    for blk in range(tile * TILE, min((tile + 1) * TILE, nblocks)):
        start = blk * BLOCK
        m = min(BLOCK, N - start)
        exact = not _block_ok(Qf, start * n, m * n, LO, HI)
        if exact:
            bad, off = _count_rows(Q, start, m, lower, upper)
            nonfinite += bad
            outside += off
        for b in range(m):  # the block's joint values as rows (contiguous loops below)
            for j in range(n):
                QT[j * BLOCK + b] = Qf[(start + b) * n + j]
        for b in range(m if K == 0 else 0):  # a frame fixed to the base
            _put(W, b, True, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0)
        if K > 0:
            _apply_joint(W, QT, m, 0, True, PR, Pp, kind, axis, column, exact)
        for k in range(1, K):
            _apply_joint(W, QT, m, k, False, PR, Pp, kind, axis, column, exact)
        _store(W, m, FR, Fp, of, start)
    return nonfinite, outside


@numba.njit(inline="always")
def _tiled_limits(lower, upper, n):
    """The limits repeated along a block's flattened rows (what :func:`_block_ok` reads)."""
    LO = np.empty(BLOCK * n)
    HI = np.empty(BLOCK * n)
    for i in range(BLOCK * n):
        LO[i] = lower[i % n]
        HI[i] = upper[i % n]
    return LO, HI


@numba.njit(parallel=True, cache=True, nogil=True, fastmath={"contract"})
def fk_chain(Q, PR, Pp, kind, axis, column, FR, Fp, lower, upper, out):
    """Fill out (N, 4, 4); return (rows with NaN/inf, finite rows outside [lower, upper]).

    Q (N, n) and out must be C-contiguous. Parallel over tiles of TILE blocks.
    """
    N, n = Q.shape
    ntiles = ((N + BLOCK - 1) // BLOCK + TILE - 1) // TILE
    counts = np.zeros((ntiles, 2), dtype=np.int64)
    LO, HI = _tiled_limits(lower, upper, n)
    for tile in prange(ntiles):
        bad, off = _fk_tile(tile, Q, PR, Pp, kind, axis, column, FR, Fp, lower, upper, out, LO, HI)
        counts[tile, 0] = bad
        counts[tile, 1] = off
    return counts[:, 0].sum(), counts[:, 1].sum()


@numba.njit(cache=True, nogil=True, fastmath={"contract"})
def fk_chain_serial(Q, PR, Pp, kind, axis, column, FR, Fp, lower, upper, out):
    """:func:`fk_chain` on the calling thread (for callers that run their own threads)."""
    N, n = Q.shape
    ntiles = ((N + BLOCK - 1) // BLOCK + TILE - 1) // TILE
    LO, HI = _tiled_limits(lower, upper, n)
    nonfinite = 0
    outside = 0
    for tile in range(ntiles):
        bad, off = _fk_tile(tile, Q, PR, Pp, kind, axis, column, FR, Fp, lower, upper, out, LO, HI)
        nonfinite += bad
        outside += off
    return nonfinite, outside
