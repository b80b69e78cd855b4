"""The general 6R elimination and the Newton polishing, compiled (numba), target by target.

Imported lazily (numba is the optional ``fast`` extra) by
:mod:`robokin.ik.analytic.general6r` and :mod:`robokin.ik.analytic.polish`
once :func:`robokin.jit.use_numba` said the cache is warm. The arithmetic is
that of the numpy solvers, step for step; the pencil's generalised
eigenvalue problem goes to the same LAPACK routine (``dggev``, QZ, through
scipy's Cython LAPACK), called by symbol name. (A reduction to a standard
eigenproblem by the pencil's leading matrix is not used: for a calibrated
PUMA that matrix, and Sigma(x) at any shift, has a condition number of
~1e6, and the reduction merged close real roots into complex pairs.)
A target on which dggev reports an error gets status 1 (the caller solves
it with numpy). The tolerances are arguments, so numba's disk cache never
keeps a stale value.
"""

from __future__ import annotations

import math

import llvmlite.binding
import numba
import numpy as np
from numba import types
from numba.extending import get_cython_function_address

from robokin import kernel_cache  # noqa: F401 (the caches' stamps; before any @njit)
from robokin.kinematics._numba_chain import small_rotation_error

# LAPACK's dggev (QZ) from scipy's Cython LAPACK, the routine the numpy path calls, by
# symbol name: numba's cache keeps the name, the address is registered at every import
llvmlite.binding.add_symbol(
    "robokin_dggev", get_cython_function_address("scipy.linalg.cython_lapack", "dggev")
)
_dggev = types.ExternalFunction("robokin_dggev", types.void(*([types.voidptr] * 17)))
LWORK = 4096  # dggev's workspace (its minimum for n = 24 is 192)

# F of general_candidates: tolerances and the pencil's reduction
G_REAL, G_STEPS, G_DAMP, G_DONE, G_ZERO = 0, 1, 2, 3, 4
G_SIZE = 5


@numba.njit(cache=True, inline="always")
def _rotate(w, v, c, s):
    """Rotate v (3,) about the unit axis w by the angle (cos c, sin s) (chain.rotate)."""
    x, y, z = v[0], v[1], v[2]
    k = (w[0] * x + w[1] * y + w[2] * z) * (1.0 - c)
    out = np.empty(3)
    out[0] = x * c + (w[1] * z - w[2] * y) * s + w[0] * k
    out[1] = y * c + (w[2] * x - w[0] * z) * s + w[1] * k
    out[2] = z * c + (w[0] * y - w[1] * x) * s + w[2] * k
    return out


@numba.njit(cache=True)
def _fk_axes(W, Pp, M, prismatic, q, T, P, Wq, R, E):
    """T (4, 4) of tool0 at q, and the joint axes' points P (n, 3), directions Wq (n, 3).

    polish.fk_and_axes for one row: G_i = e_1 ... e_i as (R, t), Rodrigues per
    joint (E, R (3, 3) scratch). Written out in scalars (no BLAS call per 3 x 3).
    """
    n = len(q)
    R[:] = 0.0
    R[0, 0] = R[1, 1] = R[2, 2] = 1.0
    t0 = t1 = t2 = 0.0
    for i in range(n):
        w0, w1, w2 = W[i, 0], W[i, 1], W[i, 2]
        p0, p1, p2 = Pp[i, 0], Pp[i, 1], Pp[i, 2]
        for r in range(3):
            P[i, r] = R[r, 0] * p0 + R[r, 1] * p1 + R[r, 2] * p2 + (t0, t1, t2)[r]
            Wq[i, r] = R[r, 0] * w0 + R[r, 1] * w1 + R[r, 2] * w2
        if prismatic[i]:
            t0 += q[i] * Wq[i, 0]
            t1 += q[i] * Wq[i, 1]
            t2 += q[i] * Wq[i, 2]
            continue
        c, s = math.cos(q[i]), math.sin(q[i])
        k = 1.0 - c
        # E = I + s [w]x + (1 - c) [w]x^2, [w]x^2 = w w^T - I (w a unit vector)
        E[0, 0] = 1.0 + k * (w0 * w0 - 1.0)
        E[1, 1] = 1.0 + k * (w1 * w1 - 1.0)
        E[2, 2] = 1.0 + k * (w2 * w2 - 1.0)
        E[0, 1] = -s * w2 + k * w0 * w1
        E[1, 0] = s * w2 + k * w0 * w1
        E[0, 2] = s * w1 + k * w0 * w2
        E[2, 0] = -s * w1 + k * w0 * w2
        E[1, 2] = -s * w0 + k * w1 * w2
        E[2, 1] = s * w0 + k * w1 * w2
        # t += R p - R E p = R (p - E p); R = R E
        d0 = p0 - (E[0, 0] * p0 + E[0, 1] * p1 + E[0, 2] * p2)
        d1 = p1 - (E[1, 0] * p0 + E[1, 1] * p1 + E[1, 2] * p2)
        d2 = p2 - (E[2, 0] * p0 + E[2, 1] * p1 + E[2, 2] * p2)
        t0 += R[0, 0] * d0 + R[0, 1] * d1 + R[0, 2] * d2
        t1 += R[1, 0] * d0 + R[1, 1] * d1 + R[1, 2] * d2
        t2 += R[2, 0] * d0 + R[2, 1] * d1 + R[2, 2] * d2
        for r in range(3):
            a0, a1, a2 = R[r, 0], R[r, 1], R[r, 2]
            R[r, 0] = a0 * E[0, 0] + a1 * E[1, 0] + a2 * E[2, 0]
            R[r, 1] = a0 * E[0, 1] + a1 * E[1, 1] + a2 * E[2, 1]
            R[r, 2] = a0 * E[0, 2] + a1 * E[1, 2] + a2 * E[2, 2]
    for r in range(3):
        for k in range(3):
            T[r, k] = R[r, 0] * M[0, k] + R[r, 1] * M[1, k] + R[r, 2] * M[2, k]
    T[0, 3] = R[0, 0] * M[0, 3] + R[0, 1] * M[1, 3] + R[0, 2] * M[2, 3] + t0
    T[1, 3] = R[1, 0] * M[0, 3] + R[1, 1] * M[1, 3] + R[1, 2] * M[2, 3] + t1
    T[2, 3] = R[2, 0] * M[0, 3] + R[2, 1] * M[1, 3] + R[2, 2] * M[2, 3] + t2
    T[3, 0] = T[3, 1] = T[3, 2] = 0.0
    T[3, 3] = 1.0


@numba.njit(cache=True)
def _solve_in_place(A, b):
    """Solve A x = b in place (b := x; A overwritten), Gaussian elimination with pivoting."""
    n = len(b)
    for k in range(n):
        piv, big = k, abs(A[k, k])
        for r in range(k + 1, n):
            if abs(A[r, k]) > big:
                piv, big = r, abs(A[r, k])
        if piv != k:
            for c in range(n):
                A[k, c], A[piv, c] = A[piv, c], A[k, c]
            b[k], b[piv] = b[piv], b[k]
        for r in range(k + 1, n):
            f = A[r, k] / A[k, k]
            for c in range(k, n):
                A[r, c] -= f * A[k, c]
            b[r] -= f * b[k]
    for k in range(n - 1, -1, -1):
        v = b[k]
        for c in range(k + 1, n):
            v -= A[k, c] * b[c]
        b[k] = v / A[k, k]


@numba.njit(cache=True)
def _polish_row(W, Pp, M, prismatic, pose, q, Tt, steps, damping, done_tol):
    """Take Gauss-Newton steps of q (n,) towards Tt in place (polish.polish for one row)."""
    n = len(q)
    m = 6 if pose else 3
    T = np.empty((4, 4))
    P, Wq = np.empty((n, 3)), np.empty((n, 3))
    R, E = np.empty((3, 3)), np.empty((3, 3))
    e = np.empty(6)
    J = np.zeros((6, n))
    A = np.empty((n, n))
    g = np.empty(n)
    for _ in range(steps):
        _fk_axes(W, Pp, M, prismatic, q, T, P, Wq, R, E)
        for k in range(3):
            e[k] = Tt[k, 3] - T[k, 3]
        big = max(abs(e[0]), abs(e[1]), abs(e[2]))
        if pose:  # E = R_t R^T, near I
            small_rotation_error(Tt, T, E, e)
            big = max(big, abs(e[3]), abs(e[4]), abs(e[5]))
        if big <= done_tol:
            break
        x0, x1, x2 = T[0, 3], T[1, 3], T[2, 3]
        for i in range(n):
            w0, w1, w2 = Wq[i, 0], Wq[i, 1], Wq[i, 2]
            if prismatic[i]:
                J[0, i], J[1, i], J[2, i] = w0, w1, w2
                J[3, i] = J[4, i] = J[5, i] = 0.0
                continue
            r0, r1, r2 = x0 - P[i, 0], x1 - P[i, 1], x2 - P[i, 2]
            J[0, i] = w1 * r2 - w2 * r1
            J[1, i] = w2 * r0 - w0 * r2
            J[2, i] = w0 * r1 - w1 * r0
            J[3, i], J[4, i], J[5, i] = w0, w1, w2
        for a in range(n):
            v = 0.0
            for k in range(m):
                v += J[k, a] * e[k]
            g[a] = v
            for b in range(a, n):
                v = 0.0
                for k in range(m):
                    v += J[k, a] * J[k, b]
                A[a, b] = v
                A[b, a] = v
            A[a, a] += damping
        _solve_in_place(A, g)
        for a in range(n):
            q[a] += g[a]


@numba.njit(cache=True, nogil=True)
def polish_rows(W, Pp, M, prismatic, pose, Q, Ts, steps, damping, done_tol):
    """polish.polish: Q (K, n) polished towards Ts (K, 4, 4) in place, row by row."""
    for k in range(len(Q)):
        _polish_row(W, Pp, M, prismatic, pose, Q[k], Ts[k], steps, damping, done_tol)


@numba.njit(cache=True)
def _pose_error(W, Pp, M, prismatic, q, Tt):
    """AnalyticSolver.task_error on ``pose`` of FK(q) against Tt [m] / [rad]."""
    n = len(q)
    T = np.empty((4, 4))
    P, Wq = np.empty((n, 3)), np.empty((n, 3))
    _fk_axes(W, Pp, M, prismatic, q, T, P, Wq, np.empty((3, 3)), np.empty((3, 3)))
    dp = 0.0
    for k in range(3):
        dp += (T[k, 3] - Tt[k, 3]) ** 2
    sq = 0.0
    for r in range(3):
        for k in range(3):
            sq += (T[r, k] - Tt[r, k]) ** 2
    return max(math.sqrt(dp), math.sqrt(sq / 2.0))


@numba.njit(cache=True)
def _fourteen(p, u, out):
    pp = p @ p
    pu = p @ u
    out[0:3] = p
    out[3:6] = u
    out[6] = pp
    out[7] = pu
    out[8] = p[1] * u[2] - p[2] * u[1]
    out[9] = p[2] * u[0] - p[0] * u[2]
    out[10] = p[0] * u[1] - p[1] * u[0]
    out[11:14] = pp * u - 2.0 * pu * p


@numba.njit(cache=True, nogil=True)
def general_candidates(
    Ts, F, W, Pp, M, Minv, P14, fit12, t1, t2, poly, phi, e6, Q, real, err, status
):
    """GeneralSixR._candidates before ``compact``, target by target (see the module).

    Args:
        Ts: (N, 4, 4) targets.
        F: (G_SIZE,) tolerances.
        W: (6, 3) axis directions.
        Pp: (6, 3) a point on each axis [m].
        M: (4, 4) tool0 at q = 0.
        Minv: M^-1.
        P14: (14, 27) the left side's fit.
        fit12: (9, 16) the right side's fit over the samples t1, t2.
        t1: (16,) samples of q1 [rad].
        t2: (16,) samples of q2 [rad].
        poly: (27, 27) {1, cos, sin}^3 to the powers of x = tan(t / 2).
        phi: (3,) shifts of q3, q4, q5 [rad].
        e6: (3,) a unit vector normal to axis 6.
        Q: (N, 24, 6) out: the polished candidates.
        real: (N, 24) out: whether the eigenvalue was tried as real.
        err: (N, 24) out: FK error [m, rad] (inf where not tried).
        status: (N,) out: 0 done, 1 dggev failed (Q, real, err undefined there:
            solve it with numpy).
    """
    prismatic = np.zeros(6, dtype=np.bool_)
    real_tol, steps, damping, done = F[G_REAL], int(F[G_STEPS]), F[G_DAMP], F[G_DONE]
    R14 = np.empty((16, 14))
    f = np.empty(14)
    AT, BT, VT = np.empty((24, 24)), np.empty((24, 24)), np.empty((24, 24))
    V = np.empty((24, 24), dtype=np.complex128)
    ar, ai, beta = np.empty(24), np.empty(24), np.empty(24)
    jobvl, jobvr = np.array([ord("N")], dtype=np.int8), np.array([ord("V")], dtype=np.int8)
    size, info = np.array([24], dtype=np.int32), np.zeros(1, dtype=np.int32)
    lwork = np.array([LWORK], dtype=np.int32)
    work = np.empty(LWORK)
    for n in range(len(Ts)):
        TM = Ts[n] @ Minv
        TR = np.ascontiguousarray(TM[:3, :3])
        x0 = TR @ Pp[5] + TM[:3, 3]
        u0 = TR @ W[5]
        for k in range(16):
            c1, s1, c2, s2 = math.cos(t1[k]), math.sin(t1[k]), math.cos(t2[k]), math.sin(t2[k])
            p = _rotate(W[0], x0 - Pp[0], c1, -s1) + Pp[0]
            p = _rotate(W[1], p - Pp[1], c2, -s2) + Pp[1]
            u = _rotate(W[1], _rotate(W[0], u0, c1, -s1), c2, -s2)
            _fourteen(p - Pp[2], u, f)
            R14[k] = f
        Qf = (fit12 @ R14).T  # (14, 9)
        q0 = Qf[:, 0].copy()
        U, S, Vt = np.linalg.svd(np.ascontiguousarray(Qf[:, 1:]))
        L = np.ascontiguousarray(U[:, 8:].T)  # (6, 14)
        U8T = np.ascontiguousarray(U[:, :8].T)  # (8, 14)
        VtT = np.ascontiguousarray(Vt.T)
        LP = L @ P14
        LP[:, 0] -= L @ q0
        K = LP @ poly  # (6, 27) over x3^a x4^b x5^c
        Sig = np.zeros((3, 12, 12))
        for a in range(3):
            for e in range(6):
                for b in range(3):
                    for c in range(3):
                        v = K[e, 9 * a + 3 * b + c]
                        Sig[a, e, 3 * b + c] = v
                        Sig[a, 6 + e, 3 * (b + 1) + c] = v
        Sig /= np.abs(Sig).max()
        # the companion pencil A z = x B z, z = (v, x v), A and B in Fortran order (AT = A^T)
        AT[:] = 0.0
        BT[:] = 0.0
        for i in range(12):
            AT[12 + i, i] = 1.0
            BT[i, i] = 1.0
            for j in range(12):
                AT[j, 12 + i] = -Sig[0, i, j]
                AT[12 + j, 12 + i] = -Sig[1, i, j]
                BT[12 + j, 12 + i] = Sig[2, i, j]
        _dggev(
            jobvl.ctypes, jobvr.ctypes, size.ctypes, AT.ctypes, size.ctypes, BT.ctypes,
            size.ctypes, ar.ctypes, ai.ctypes, beta.ctypes, VT.ctypes, size.ctypes, VT.ctypes,
            size.ctypes, work.ctypes, lwork.ctypes, info.ctypes,
        )  # fmt: skip
        if info[0] != 0:
            status[n] = 1
            continue
        status[n] = 0
        # eigenvector j is row j of VT; a complex pair (ai > 0 first): rows j, j + 1 are re, im
        for j in range(24):
            if ai[j] > 0.0:
                V[:, j] = VT[j] + 1j * VT[j + 1]
            elif ai[j] < 0.0 and j > 0 and ai[j - 1] > 0.0:
                V[:, j] = VT[j - 1] - 1j * VT[j]
            else:
                V[:, j] = VT[j]
        Sinv = np.zeros(8)
        for j in range(8):
            if S[j] > 1e-12 * S[0]:
                Sinv[j] = 1.0 / S[j]
        for j in range(24):
            Q[n, j] = 0.0
            real[n, j] = False
            err[n, j] = np.inf
            if beta[j] == 0.0:
                continue  # x3 = infinity
            x3 = complex(ar[j] / beta[j], ai[j] / beta[j])
            if not (np.isfinite(x3.real) and np.isfinite(x3.imag)):
                continue
            if abs(x3.imag) >= real_tol * (1.0 + abs(x3)):
                continue
            real[n, j] = True
            # the null vector of Sigma(x3): the half of z of larger norm, monomials x4^i x5^j
            off = 0 if np.linalg.norm(V[:12, j]) >= np.linalg.norm(V[12:, j]) else 12
            m = np.empty((4, 3), dtype=np.complex128)
            for i in range(4):
                for jj in range(3):
                    m[i, jj] = V[off + 3 * i + jj, j]
            num, den = 0.0, 0.0
            for i in range(3):
                for jj in range(3):
                    num += (np.conj(m[i, jj]) * m[i + 1, jj]).real
                    den += abs(m[i, jj]) ** 2
            x4 = num / max(den, 1e-300)
            num, den = 0.0, 0.0
            for i in range(4):
                for jj in range(2):
                    num += (np.conj(m[i, jj]) * m[i, jj + 1]).real
                    den += abs(m[i, jj]) ** 2
            x5 = num / max(den, 1e-300)
            t3, t4, t5 = 2.0 * math.atan(x3.real), 2.0 * math.atan(x4), 2.0 * math.atan(x5)
            b3 = (1.0, math.cos(t3), math.sin(t3))
            b4 = (1.0, math.cos(t4), math.sin(t4))
            b5 = (1.0, math.cos(t5), math.sin(t5))
            b345 = np.empty(27)
            for i in range(3):
                for jj in range(3):
                    for ll in range(3):
                        b345[9 * i + 3 * jj + ll] = b3[i] * b4[jj] * b5[ll]
            rhs = P14 @ b345 - q0 * b345[0]
            y = (U8T @ rhs) * Sinv
            X = VtT @ y
            q = Q[n, j]
            q[0] = math.atan2(X[5], X[2])
            q[1] = math.atan2(X[1], X[0])
            q[2], q[3], q[4] = t3 + phi[0], t4 + phi[1], t5 + phi[2]
            v = TR @ e6
            for i in range(5):
                v = _rotate(W[i], v, math.cos(q[i]), -math.sin(q[i]))
            q[5] = _angle_to(W[5], e6, v, F[G_ZERO])
            _polish_row(W, Pp, M, prismatic, True, q, Ts[n], steps, damping, done)
            err[n, j] = _pose_error(W, Pp, M, prismatic, q, Ts[n])


@numba.njit(cache=True)
def _angle_to(w, u, v, zero_tol):
    """subproblems.angle_to for one pair (0 where u or v has no part normal to w)."""
    au, av = u @ w, v @ w
    a = u - au * w
    b = v - av * w
    cross = w[0] * (a[1] * b[2] - a[2] * b[1]) + w[1] * (a[2] * b[0] - a[0] * b[2])
    cross += w[2] * (a[0] * b[1] - a[1] * b[0])
    tol2 = zero_tol * zero_tol
    if a @ a < tol2 or b @ b < tol2:
        return 0.0
    return math.atan2(cross, a @ b)


# F of finish_pose: the base class's tolerances and its polishing of near misses
B_LIMIT, B_VERIFY, B_DUP, B_POLISH_FROM, B_POLISH_STEPS, B_DAMP, B_DONE = 0, 1, 2, 3, 4, 5, 6
B_SIZE = 7


@numba.njit(cache=True, nogil=True)
def finish_pose(Q, ok, Ts, W, Pp, M, prismatic, revolute, middle, lower, upper, F):
    """AnalyticSolver.solve_chunk after ``_candidates`` on the ``pose`` task, in place.

    Per target: candidates with a non-finite entry go; those off by VERIFY ...
    polish_from get polish_steps Newton steps; revolute angles take the copy
    nearest the middle of the limits; candidates outside the limits (LIMIT
    slack, then clipped) go; the FK check (VERIFY); a later copy (DUP) of a kept
    candidate goes; dropped entries are 0.

    Args:
        Q: (N, S, n) candidates [rad, m], in/out.
        ok: (N, S) their flags, in/out.
        Ts: (N, 4, 4) targets.
        W: (n, 3) axis directions.
        Pp: (n, 3) a point on each axis [m].
        M: (4, 4) tool0 at q = 0.
        prismatic: (n,) joint kinds.
        revolute: (n,) not prismatic.
        middle: (n,) the middle of the limits.
        lower: (n,) lower limits.
        upper: (n,) upper limits.
        F: (B_SIZE,) tolerances.
    """
    N, S, n = Q.shape
    two_pi = 2.0 * math.pi
    steps = int(F[B_POLISH_STEPS])
    for t in range(N):
        for b in range(S):
            q = Q[t, b]
            good = ok[t, b]
            for i in range(n):
                if not np.isfinite(q[i]):
                    good = False
            if not good:
                q[:] = 0.0
                ok[t, b] = False
                continue
            e = _pose_error(W, Pp, M, prismatic, q, Ts[t])
            if e > F[B_VERIFY] and e < F[B_POLISH_FROM]:
                _polish_row(W, Pp, M, prismatic, True, q, Ts[t], steps, F[B_DAMP], F[B_DONE])
            for i in range(n):
                if revolute[i]:
                    q[i] = middle[i] + np.mod(q[i] - middle[i] + math.pi, two_pi) - math.pi
                if q[i] < lower[i] - F[B_LIMIT] or q[i] > upper[i] + F[B_LIMIT]:
                    good = False
            if good:
                for i in range(n):
                    q[i] = min(max(q[i], lower[i]), upper[i])
                good = _pose_error(W, Pp, M, prismatic, q, Ts[t]) <= F[B_VERIFY]
            if not good:
                q[:] = 0.0
            ok[t, b] = good
        for i in range(S - 1):  # a later copy of a kept candidate goes
            if not ok[t, i]:
                continue
            for j in range(i + 1, S):
                if not ok[t, j]:
                    continue
                same = True
                for k in range(n):
                    if abs(Q[t, j, k] - Q[t, i, k]) >= F[B_DUP]:
                        same = False
                        break
                if same:
                    ok[t, j] = False
                    Q[t, j] = 0.0


# S of decoupled_skew: the constants of a spherical-wrist arm whose axes 1, 2 are skew
# (arms.Decoupled with ThreeJointPosition kind "skew", degree 4, and wrist.Wrist)
S_CT, S_O1, S_O2, S_U, S_EA, S_EB, S_P0, S_X6 = 0, 3, 6, 9, 12, 15, 18, 21
S_G, S_UINV, S_CC, S_K = 24, 28, 32, 42  # (2, 2), (2, 2), (2, 5), (5,)
S_C45, S_W45, S_REF, S_ZERO, S_TRIG_TOL = 47, 48, 51, 57, 58
S_SIZE = 59


@numba.njit(cache=True)
def _angle_free(w, u, v, zero_tol):
    """subproblems.angle_to: (angle, free) for one pair."""
    a = u - (u @ w) * w
    b = v - (v @ w) * w
    tol2 = zero_tol * zero_tol
    if a @ a < tol2 or b @ b < tol2:
        return 0.0, True
    cross = w[0] * (a[1] * b[2] - a[2] * b[1]) + w[1] * (a[2] * b[0] - a[0] * b[2])
    cross += w[2] * (a[0] * b[1] - a[1] * b[0])
    return math.atan2(cross, a @ b), False


@numba.njit(cache=True, nogil=True)
def decoupled_skew(Ts, S, W, Pp, M, lower, upper, Q, ok):
    """arms.Decoupled._candidates of a spherical-wrist arm with skew axes 1, 2 (degree 4).

    Args:
        Ts: (N, 4, 4) targets.
        S: (S_SIZE,) the solver's constants (offsets S_*).
        W: (6, 3) axis directions.
        Pp: (6, 3) a point on each axis [m].
        M: (4, 4) tool0 at q = 0.
        lower: (6,) lower limits (joint 6's, for an aligned wrist).
        upper: (6,) upper limits.
        Q: (N, 8, 6) out: candidates, branch 2 * (position branch) + wrist branch.
        ok: (N, 8) out: their flags.
    """
    zero = S[S_ZERO]
    ct, o1, o2, u = S[S_CT : S_CT + 3], S[S_O1 : S_O1 + 3], S[S_O2 : S_O2 + 3], S[S_U : S_U + 3]
    ea, eb, P0, x6 = S[S_EA : S_EA + 3], S[S_EB : S_EB + 3], S[S_P0 : S_P0 + 3], S[S_X6 : S_X6 + 3]
    G = S[S_G : S_G + 4].reshape(2, 2)
    Uinv = S[S_UINV : S_UINV + 4].reshape(2, 2)
    Cc = S[S_CC : S_CC + 10].reshape(2, 5)
    K = S[S_K : S_K + 5]
    c45, w45, ref = S[S_C45], S[S_W45 : S_W45 + 3], S[S_REF : S_REF + 6]
    w1, w2, w4, w5, w6 = W[0], W[1], W[3], W[4], W[5]
    comp = np.zeros((4, 4), dtype=np.complex128)
    MRT = np.ascontiguousarray(M[:3, :3].T)
    for n in range(len(Ts)):
        TR = np.ascontiguousarray(Ts[n, :3, :3])
        C = TR @ ct + Ts[n, :3, 3]
        x = C - o1
        r0 = 0.5 * (x @ x - u @ u)
        r1 = x @ w1 - w1 @ u
        g0 = r0 * G[0, 0] + r1 * G[1, 0]
        g1 = r0 * G[0, 1] + r1 * G[1, 1]
        coef = K.copy()
        coef[0] += g0 * r0 + g1 * r1
        for k in range(5):
            coef[k] -= 2.0 * (g0 * Cc[0, k] + g1 * Cc[1, k])
        # subproblems.trig_poly_roots
        a0, a1, b1, a2, b2 = coef[0], coef[1], coef[2], coef[3], coef[4]
        c4 = 0.5 * complex(a2, -b2)
        if c4 == 0.0 or not np.isfinite(coef).all():  # not a quartic: no candidates
            Q[n] = 0.0
            ok[n] = False
            continue
        comp[0, 0] = -0.5 * complex(a1, -b1) / c4
        comp[0, 1] = -complex(a0, 0.0) / c4
        comp[0, 2] = -0.5 * complex(a1, b1) / c4
        comp[0, 3] = -0.5 * complex(a2, b2) / c4
        comp[1, 0] = comp[2, 1] = comp[3, 2] = 1.0
        z = np.linalg.eigvals(comp)
        RT = TR @ MRT
        y0, u0 = RT @ w6, RT @ x6
        for m in range(4):
            okp = abs(abs(z[m]) - 1.0) < S[S_TRIG_TOL]
            q3 = math.atan2(z[m].imag, z[m].real)
            for _ in range(4):
                c, s, c2x, s2x = math.cos(q3), math.sin(q3), math.cos(2 * q3), math.sin(2 * q3)
                f = a0 + a1 * c + b1 * s + a2 * c2x + b2 * s2x
                df = -a1 * s + b1 * c - 2 * a2 * s2x + 2 * b2 * c2x
                step = f / df if abs(df) > 1e-300 else 0.0
                q3 -= min(max(step, -0.1), 0.1)
            v3 = _rotate(W[2], P0 - Pp[2], math.cos(q3), math.sin(q3)) + Pp[2]
            w = v3 - o2
            Wa, Wb = w @ ea, w @ eb
            w2w = w @ w2
            D0 = r0 - (0.5 * (w @ w) + (u @ w2) * w2w)
            D1 = r1 - (w1 @ w2) * w2w
            z0 = D0 * Uinv[0, 0] + D1 * Uinv[0, 1]
            z1 = D0 * Uinv[1, 0] + D1 * Uinv[1, 1]
            if Wa * Wa + Wb * Wb < zero * zero:
                q2 = ref[1]
            else:
                q2 = math.atan2(z1, z0) - math.atan2(Wb, Wa)
            v2 = _rotate(w2, v3 - Pp[1], math.cos(q2), math.sin(q2)) + Pp[1]
            q1, free1 = _angle_free(w1, v2 - o1, x, zero)
            if free1:
                q1 = ref[0]
            # the wrist's vectors moved back by joints 1-3 (arms.unmove)
            y, uu = y0.copy(), u0.copy()
            for k, qk in ((0, q1), (1, q2), (2, q3)):
                y = _rotate(W[k], y, math.cos(qk), -math.sin(qk))
                uu = _rotate(W[k], uu, math.cos(qk), -math.sin(qk))
            # wrist.Wrist.solve_vectors
            a = (y @ w4 - c45 * (w6 @ w5)) / (1 - c45 * c45)
            b = (w6 @ w5 - c45 * (y @ w4)) / (1 - c45 * c45)
            yp = y - (y @ w4) * w4
            g2 = (yp @ yp) / (1 - c45 * c45) - b * b
            okw = (1.0 - a * a - b * b - 2 * a * b * c45) / (w45 @ w45) >= -1e-12
            g = math.sqrt(max(g2, 0.0))
            for h in range(2):
                zw = a * w4 + b * w5 + (g if h == 0 else -g) * w45
                q5, _ = _angle_free(w5, w6, zw, zero)
                q4, free4 = _angle_free(w4, zw, y, zero)
                if free4:
                    q4 = ref[3]
                y6 = _rotate(w5, _rotate(w4, uu, math.cos(q4), -math.sin(q4)),
                             math.cos(q5), -math.sin(q5))  # fmt: skip
                q6, _ = _angle_free(w6, x6, y6, zero)
                if free4:  # on the continuum q4 + sigma q6 = const: q6 into its limits
                    lo, hi = lower[5], upper[5]
                    mid = 0.5 * (lo + hi)
                    q6w = mid + np.mod(q6 - mid + math.pi, 2.0 * math.pi) - math.pi
                    q6c = min(max(q6w, lo), hi)
                    sigma = np.sign(zw @ w4)
                    q4 = q4 - sigma * (q6c - q6w)
                    q6 = q6c
                row = Q[n, 2 * m + h]
                row[0], row[1], row[2], row[3], row[4], row[5] = q1, q2, q3, q4, q5, q6
                ok[n, 2 * m + h] = okp and okw


@numba.njit(cache=True, nogil=True)
def pose_errors(W, Pp, M, prismatic, Q, Ts, out):
    """AnalyticSolver.task_error(chain.fk(Q), Ts) on ``pose``: out (K,) for Q (K, n)."""
    for k in range(len(Q)):
        out[k] = _pose_error(W, Pp, M, prismatic, Q[k], Ts[k])


@numba.njit(cache=True, nogil=True)
def axes_rows(W, Pp, M, prismatic, Q, Ps, Ws):
    """polish.moved_axes: the axis points Ps and directions Ws (K, n, 3) at Q (K, n)."""
    T, R, E = np.empty((4, 4)), np.empty((3, 3)), np.empty((3, 3))
    for k in range(len(Q)):
        _fk_axes(W, Pp, M, prismatic, Q[k], T, Ps[k], Ws[k], R, E)


@numba.njit(cache=True, nogil=True)
def spatial_labels(W, Pp, M, prismatic, Q, point, ur, out):
    """labels._spatial of solutions Q (K, 6): out (K, 3) = right, up, noflip (see labels).

    ``point`` is the wrist centre (``ur``: the point P0 where axes 5, 6 meet),
    moved by joints 3 ... 1 (``ur``: 4 ... 1) as ``chain.move`` does.
    """
    n = Q.shape[1]
    T, R, E = np.empty((4, 4)), np.empty((3, 3)), np.empty((3, 3))
    P, Wq = np.empty((n, 3)), np.empty((n, 3))
    w1 = W[0]
    for k in range(len(Q)):
        q = Q[k]
        _fk_axes(W, Pp, M, prismatic, q, T, P, Wq, R, E)
        x = point.copy()
        for j in range(3 if ur else 2, -1, -1):
            if prismatic[j]:
                x = x + q[j] * W[j]
            else:
                x = _rotate(W[j], x - Pp[j], math.cos(q[j]), math.sin(q[j])) + Pp[j]
        c = P[3].copy() if ur else x
        w2 = Wq[1]
        n12 = np.cross(w1, w2)
        out[k, 0] = n12 @ (x - P[0]) >= 0
        s = P[1] - w2 * ((P[1] - c) @ w2)
        e = P[2] - w2 * ((P[2] - c) @ w2)
        d, es = c - s, e - s
        off = es - d * ((es @ d) / max(d @ d, 1e-300))
        side = off @ w1
        if abs(side) <= 1e-12 * max(1.0, math.sqrt(off @ off)):
            side = -(w2 @ np.cross(es, d))
        out[k, 1] = side >= 0
        out[k, 2] = np.cross(Wq[3], Wq[4]) @ Wq[5] >= 0
