"""The closed forms of ``ur_parallel`` and the spherical-wrist 6R arms, compiled (numba).

Imported lazily (numba is the optional ``fast`` extra) by
:mod:`robokin.ik.analytic.compiled`, which packs an arm's geometry once into
two arrays, ``F`` (float64: tolerances, axis lines, limits, the structure's
constants) and ``flags`` (int64: structure, joint kinds), with the offsets below.
:func:`solve_closed_form` then solves N targets one after the other with the
numpy solvers' arithmetic, step for step (:mod:`robokin.ik.analytic.ur`,
:mod:`~robokin.ik.analytic.arms`, :mod:`~robokin.ik.analytic.position`,
:mod:`~robokin.ik.analytic.wrist`, :mod:`~robokin.ik.analytic.base`): the
branch candidates, the polishing of near misses, the copy nearest the middle
of the limits, the limits, the FK check and the duplicates; with ``full`` set
also what :func:`robokin.ik.all_solutions.ik_all` adds: the distinct
configurations (modulo 2 pi), the pose check, the branch labels, the copy
nearest q0 (or in [-pi, pi]) and the order by distance to q0. The
tolerances are arguments (in ``F``), not globals, so numba's disk cache never
keeps a stale value. ``nogil``: threads can share the cores on a big batch.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.lib.stride_tricks import as_strided

from robokin import kernel_cache  # noqa: F401 (the caches' stamps; before any @njit)
from robokin.ik.analytic.subproblems import STRETCH_TOL
from robokin.kernel_arrays import borrowed
from robokin.kinematics._numba_chain import small_rotation_error, task_error_from_poses

TWO_PI = 2.0 * math.pi
HALF_PI = 0.5 * math.pi
# F: tolerances
P_ROOT, P_ZERO, P_LIMIT, P_VERIFY, P_DUP, P_POLISH_FROM, P_POLISH_STEPS = 0, 1, 2, 3, 4, 5, 6
P_DAMP, P_DONE, P_SAME, P_MATCH, P_MAXC, P_ORTHO = 7, 8, 9, 10, 11, 12
# F: the arm (6 joints)
O_W, O_P, O_M, O_MINV = 16, 34, 52, 68  # w (6, 3), p (6, 3), M (4, 4), M^-1 (4, 4)
O_LO, O_HI, O_MID, O_REF = 84, 90, 96, 102  # the solver's limits, middles, representatives
O_RLO, O_RHI, O_ULO, O_UHI = 108, 114, 120, 126  # ik_all's ranges, the robot's raw limits
O_S = 132  # the structure's constants
SIZE = O_S + 48
# flags: structure (0 ur_parallel, 1 decoupled), labelled, position kind (0 intersect,
# 1 parallel), its equation j, prismatic (6), revolute for ik_all (6)
I_KIND, I_LABEL, I_POS, I_J, I_PRIS, I_REV = 0, 1, 2, 3, 4, 10
I_SIZE = 16
KIND_UR, KIND_DECOUPLED = 0, 1
# ur_parallel constants at O_S
U_N0, U_S, U_P0, U_DELTA, U_PN, U_SB, U_E1, U_E2 = 0, 3, 6, 9, 10, 13, 14, 17
U_PP0, U_A2B2, U_ABRE, U_ABIM, U_E, U_Q1A, U_Q1B, U_K5, U_G5 = 20, 23, 24, 25, 26, 29, 32, 35, 37
# decoupled constants at O_S
D_CT, D_O1, D_O2, D_U, D_EA, D_EB, D_CJ, D_UHAT, D_UNORM = 0, 3, 6, 9, 12, 15, 18, 21, 23
D_X6, D_C45, D_W45, D_CENTRE, D_UU, D_W1U, D_UW2, D_W1W2, D_W6W5 = (
    24,
    27,
    28,
    31,
    34,
    35,
    36,
    37,
    38,
)
D_W45SQ = 39
BRANCHES = 8
# info (N, INFO_SIZE) int64 per target: status, count, ok (8), labels (8)
INFO_STATUS, INFO_COUNT, INFO_OK, INFO_LABEL = 0, 1, 2, 2 + BRANCHES
INFO_SIZE = 2 + 2 * BRANCHES


@numba.njit(cache=True, inline="always")
def _v(F, o):
    return F[o], F[o + 1], F[o + 2]


@numba.njit(cache=True, inline="always")
def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@numba.njit(cache=True, inline="always")
def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@numba.njit(cache=True, inline="always")
def _sub(a, b):
    return a[0] - b[0], a[1] - b[1], a[2] - b[2]


@numba.njit(cache=True, inline="always")
def _add(a, b):
    return a[0] + b[0], a[1] + b[1], a[2] + b[2]


@numba.njit(cache=True, inline="always")
def _scale(a, s):
    return a[0] * s, a[1] * s, a[2] * s


@numba.njit(cache=True, inline="always")
def _rotate(w, v, c, s):
    """Vector v rotated about the unit axis w by the angle (cos c, sin s) (chain.rotate)."""
    x, y, z = v
    k = (w[0] * x + w[1] * y + w[2] * z) * (1.0 - c)
    return (
        x * c + (w[1] * z - w[2] * y) * s + w[0] * k,
        y * c + (w[2] * x - w[0] * z) * s + w[1] * k,
        z * c + (w[0] * y - w[1] * x) * s + w[2] * k,
    )


@numba.njit(cache=True, inline="always")
def _move_cs(F, flags, i, q, c, s, x):
    """Point x moved by joint i at q, c = cos q, s = sin q (AxisLines.move)."""
    w = _v(F, O_W + 3 * i)
    if flags[I_PRIS + i]:
        return _add(x, _scale(w, q))
    p = _v(F, O_P + 3 * i)
    return _add(_rotate(w, _sub(x, p), c, s), p)


@numba.njit(cache=True, inline="always")
def _mat(A, v):
    """A[:3, :3] @ v."""
    return (
        A[0, 0] * v[0] + A[0, 1] * v[1] + A[0, 2] * v[2],
        A[1, 0] * v[0] + A[1, 1] * v[1] + A[1, 2] * v[2],
        A[2, 0] * v[0] + A[2, 1] * v[1] + A[2, 2] * v[2],
    )


@numba.njit(cache=True, inline="always")
def _mat_t(A, v):
    """A[:3, :3]^T @ v."""
    return (
        A[0, 0] * v[0] + A[1, 0] * v[1] + A[2, 0] * v[2],
        A[0, 1] * v[0] + A[1, 1] * v[1] + A[2, 1] * v[2],
        A[0, 2] * v[0] + A[1, 2] * v[1] + A[2, 2] * v[2],
    )


@numba.njit(cache=True, inline="always")
def _pymod(a, b):
    """The float modulo of numpy (the sign of b: Python's ``%``, which numba follows)."""
    return a % b


@numba.njit(cache=True, inline="always")
def _angle_cs(w, u, v, zero_tol):
    """Subproblem 1 (subproblems.angle_to) with the angle's cos and sin: (angle, c, s, free).

    (c, s) = (dot, cross) / their norm: those of the angle atan2(cross, dot) up to
    rounding, without a trig call (the check by FK takes them: see _fk); (1, 0)
    for a free angle, which the caller may replace (then with its own cos, sin).
    """
    au = _dot(u, w)
    av = _dot(v, w)
    ux, uy, uz = u[0] - au * w[0], u[1] - au * w[1], u[2] - au * w[2]
    vx, vy, vz = v[0] - av * w[0], v[1] - av * w[1], v[2] - av * w[2]
    cross = w[0] * (uy * vz - uz * vy) + w[1] * (uz * vx - ux * vz) + w[2] * (ux * vy - uy * vx)
    dot = ux * vx + uy * vy + uz * vz
    tol2 = zero_tol * zero_tol
    free = (ux * ux + uy * uy + uz * uz < tol2) or (vx * vx + vy * vy + vz * vz < tol2)
    h2 = cross * cross + dot * dot  # O(1) lengths: no hypot's care of overflow needed
    if free or h2 == 0.0:
        return 0.0, 1.0, 0.0, free
    r = 1.0 / math.sqrt(h2)
    return _atan2(cross, dot), dot * r, cross * r, False


@numba.njit(cache=True, inline="always")
def _atan2(y, x):
    """atan2(y, x) through atan (~1.7x faster than libm's atan2; within 2 ulp of it).

    The octant's quotient is at most 1 in size, so atan's error stays an ulp or
    so of the result (at most 4.5e-16 from math.atan2 over 1e6 random pairs);
    the signed zeros and the x = 0 axis as atan2 (x = y = 0 by math.atan2).
    """
    ax, ay = abs(x), abs(y)
    if ay <= ax:
        if ax == 0.0:
            return math.atan2(y, x)
        a = math.atan(y / x)
        return a if x > 0.0 else a + math.copysign(math.pi, y)
    return math.copysign(HALF_PI, y) - math.atan(x / y)


@numba.njit(cache=True, inline="always")
def _unit(x, y):
    """(x, y) / hypot(x, y): cos, sin of atan2(y, x) to rounding ((1, 0) at the origin)."""
    r2 = x * x + y * y  # O(1) lengths: no hypot's care of overflow needed
    if r2 == 0.0:
        return 1.0, 0.0
    r = 1.0 / math.sqrt(r2)
    return x * r, y * r


@numba.njit(cache=True, inline="always")
def _wrap(v, mid):
    """The 2 pi copy of v in [mid - pi, mid + pi): ``mid + (v - mid + pi) % 2 pi - pi``, exactly.

    The modulo (a libm call) only when v is outside: x % 2 pi is x for x in [0, 2 pi).
    """
    x = v - mid + math.pi
    if not (0.0 <= x < TWO_PI):
        x = _pymod(x, TWO_PI)
    return mid + x - math.pi


@numba.njit(cache=True, inline="always")
def _cos_sin(A, B, C, root_tol, zero_tol):
    """Both x with A cos x + B sin x = C (subproblems.solve_cos_sin), with their cos and sin.

    Returns x0, x1, ok0, ok1, c0, s0, c1, s1: x = base +- half, base = atan2(B, A),
    half = acos(ratio), so cos x, sin x come from (A, B) / h and (ratio,
    sqrt(1 - ratio^2)) by the angle sum, equal to those of x to rounding, with no
    trig call (see _fk).
    """
    h = math.hypot(A, B)
    scale = max(max(h, abs(C)), 1e-300)
    degenerate = h < zero_tol * max(scale, 1.0)
    free = degenerate and abs(C) < zero_tol
    ratio = 0.0 if degenerate else C / h
    reachable = abs(ratio) <= 1.0 + root_tol and not degenerate
    if free:
        return 0.0, 0.0, True, reachable, 1.0, 0.0, 1.0, 0.0
    base = _atan2(B, A)
    cb, sb = _unit(A, B)
    if abs(ratio) > 1.0 - STRETCH_TOL:  # the double root (subproblems.STRETCH_TOL)
        half, ch, sh = (0.0, 1.0, 0.0) if ratio > 0.0 else (math.pi, -1.0, 0.0)
    else:
        half, ch, sh = math.acos(ratio), ratio, math.sqrt((1.0 - ratio) * (1.0 + ratio))
    c0, s0 = cb * ch - sb * sh, sb * ch + cb * sh
    c1, s1 = cb * ch + sb * sh, sb * ch - cb * sh
    return base + half, base - half, reachable, reachable, c0, s0, c1, s1


@numba.njit(cache=True, inline="always")
def _quadratic(c0, c1, c2):
    """Real roots of c0 + c1 t + c2 t^2 (position.quadratic_roots): t0, t1, ok."""
    linear = abs(c2) < 1e-12 * (abs(c1) + abs(c0) + 1e-300)
    if linear:
        if abs(c1) > 1e-300:
            lin = -c0 / c1
            return lin, lin, True
        return 0.0, 0.0, False
    disc = c1 * c1 - 4 * c2 * c0
    ok = disc >= -1e-12 * (c1 * c1 + abs(4 * c2 * c0))
    sq = math.sqrt(max(disc, 0.0))
    qv = -0.5 * (c1 + (sq if c1 >= 0 else -sq))
    if qv == 0.0:
        return 0.0, 0.0, ok
    return qv / c2, c0 / qv, ok


# ---------------------------------------------------------------- candidates


@numba.njit(cache=True, inline="always")
def _pair(F, flags, Qt, Q, ok, slot, q1, q4sum, q5, q6, okab, s, CSb, known, cs):
    """The planar pair 2, 3 of ur_parallel (planar.TwoParallel) -> branches slot, slot + 1.

    cs = (cos q1, sin q1, cos q5, sin q5, cos q6, sin q6, cos q4sum, sin q4sum), kept
    in CSb with those of q2, q3 and q4 (q4's by the sum's angle additions, the
    signs s being +-1): every joint's (see _fk).
    """
    S = O_S
    p1 = _v(F, O_P + 3)
    X = _sub(Qt, p1)
    xe1, xe2 = _dot(X, _v(F, S + U_E1)), _dot(X, _v(F, S + U_E2))
    X2 = xe1 * xe1 + xe2 * xe2
    root, zero = F[P_ROOT], F[P_ZERO]
    rhs = 0.5 * (X2 - F[S + U_A2B2])
    ph0, ph1, ok0, ok1, cp0, sp0, cp1, sp1 = _cos_sin(
        F[S + U_ABRE], -F[S + U_ABIM], rhs, root, zero
    )
    pn = _v(F, S + U_PN)
    sign = F[S + U_SB]
    for c in range(2):
        qb = sign * (ph0 if c == 0 else ph1)
        if abs(sign) == 1.0:  # qb = +-phi: its cos, sin from _cos_sin's
            cb, sb = (cp0, sign * sp0) if c == 0 else (cp1, sign * sp1)
        else:
            cb, sb = math.cos(qb), math.sin(qb)
        moved = _move_cs(F, flags, 2, qb, cb, sb, _v(F, S + U_PP0))
        qa, ca, sa, free = _angle_cs(pn, _sub(moved, p1), X, zero)
        if free:
            qa = F[O_REF + 1]
            ca, sa = math.cos(qa), math.sin(qa)
        q4 = s[2] * (q4sum - s[0] * qa - s[1] * qb)
        # cos, sin of q4sum - s0 qa - s1 qb, then of s2 times it
        g0, g1, g2 = math.copysign(1.0, s[0]), math.copysign(1.0, s[1]), math.copysign(1.0, s[2])
        c4 = cs[6] * ca + cs[7] * g0 * sa
        s4 = cs[7] * ca - cs[6] * g0 * sa
        c4, s4 = c4 * cb + s4 * g1 * sb, s4 * cb - c4 * g1 * sb
        s4 = g2 * s4
        k = slot + c
        Q[k, 0], Q[k, 1], Q[k, 2], Q[k, 3], Q[k, 4], Q[k, 5] = q1, qa, qb, q4, q5, q6
        ok[k] = okab and (ok0 if c == 0 else ok1)
        CSb[k, 0, 0], CSb[k, 0, 1], CSb[k, 1, 0], CSb[k, 1, 1] = cs[0], cs[1], ca, sa
        CSb[k, 2, 0], CSb[k, 2, 1], CSb[k, 3, 0], CSb[k, 3, 1] = cb, sb, c4, s4
        CSb[k, 4, 0], CSb[k, 4, 1], CSb[k, 5, 0], CSb[k, 5, 1] = cs[2], cs[3], cs[4], cs[5]
        known[k] = 0b111111


@numba.njit(cache=True)
def _candidates_ur(T, F, flags, TM, Q, ok, CSb, known):
    """The 8 branches of ur_parallel (ur.ThreeParallel._candidates) for one target.

    Each angle's cos and sin are taken once, and kept for the FK check (CSb, known).
    """
    S = O_S
    root, zero = F[P_ROOT], F[P_ZERO]
    for i in range(3):
        for j in range(4):
            s = 0.0
            for k in range(4):
                s += T[i, k] * F[O_MINV + 4 * k + j]
            TM[i, j] = s
    tp = (TM[0, 3], TM[1, 3], TM[2, 3])
    w0, w4, w5 = _v(F, O_W), _v(F, O_W + 12), _v(F, O_W + 15)
    n0 = _v(F, S + U_N0)
    E = _v(F, S + U_E)
    x = _sub(_add(_mat(TM, _v(F, S + U_P0)), tp), _v(F, O_P))
    w1n = _dot(w0, n0)
    A, B = _dot(x, _v(F, S + U_Q1A)), _dot(x, _v(F, S + U_Q1B))
    q1a, q1b, ok1a, ok1b, c1a, s1a, c1b, s1b = _cos_sin(
        A, B, F[S + U_DELTA] - w1n * _dot(x, w0), root, zero
    )
    w6t = _mat(TM, w5)
    k5a, k5b = F[S + U_K5], F[S + U_K5 + 1]
    h = math.hypot(k5a, k5b)
    base = _atan2(k5b, k5a)
    cbase, sbase = _unit(k5a, k5b)
    kk = _dot(n0, w4) * _dot(w4, w5)
    s = _v(F, S + U_S)
    p3 = _v(F, O_P + 9)
    for a in range(2):
        q1, c1, s1 = (q1a, c1a, s1a) if a == 0 else (q1b, c1b, s1b)
        n1 = _rotate(w0, n0, c1, s1)
        aa = _dot(n1, w6t)
        cr = _cross(n1, w6t)
        disc = F[S + U_G5] + _dot(cr, cr) + 2.0 * aa * kk
        root5 = math.sqrt(max(disc, 0.0))
        half = _atan2(root5, aa - kk)
        ch, sh = _unit(aa - kk, root5)
        ok5 = disc >= -1e-12 * h * h
        u = _mat_t(TM, n1)
        for b in range(2):
            q5 = base + half if b == 0 else base - half
            okab = (ok1a if a == 0 else ok1b) and ok5
            sh5 = sh if b == 0 else -sh  # cos, sin of base +- half by the angle sum
            c5, s5 = cbase * ch - sbase * sh5, sbase * ch + cbase * sh5
            q6, c6, s6, free6 = _angle_cs(w5, u, _rotate(w4, n0, c5, -s5), zero)
            if free6:
                q6 = F[O_REF + 5]
                c6, s6 = math.cos(q6), math.sin(q6)
            e = _rotate(w5, _rotate(w4, E, c5, -s5), c6, -s6)
            e = _rotate(w0, _mat(TM, e), c1, -s1)
            theta, ct, st, _ = _angle_cs(n0, E, e, zero)
            Qb = _move_cs(F, flags, 5, -q6, c6, -s6, _move_cs(F, flags, 4, -q5, c5, -s5, p3))
            Qt = _move_cs(F, flags, 0, -q1, c1, -s1, _add(_mat(TM, Qb), tp))
            cs = (c1, s1, c5, s5, c6, s6, ct, st)
            _pair(F, flags, Qt, Q, ok, 4 * a + 2 * b, q1, theta, q5, q6, okab, s, CSb, known, cs)


@numba.njit(cache=True)
def _position(F, flags, P, Q, ok, CSb, known):
    """(q1, q2, q3) of the 4 branches placing the wrist centre (position.ThreeJointPosition).

    Axes 1, 2 meeting or parallel (the equation in q3 alone); fills Q[2 b, :3] for
    branch b and ok[2 b], and CSb[2 b] with the cos, sin of q1, q2, q3 (known; see _fk).
    """
    S = O_S
    root, zero = F[P_ROOT], F[P_ZERO]
    w1, w2 = _v(F, O_W), _v(F, O_W + 3)
    x = _sub(P, _v(F, S + D_O1))
    r0 = 0.5 * (_dot(x, x) - F[S + D_UU])
    r1 = _dot(x, w1) - F[S + D_W1U]
    j = flags[I_J]
    rj = r0 if j == 0 else r1
    g0, g1, g2 = rj - F[S + D_CJ], -F[S + D_CJ + 1], -F[S + D_CJ + 2]
    if flags[I_PRIS + 2]:
        t0, t1, okq = _quadratic(g0, g1, g2)
        ok30, ok31 = okq, okq
        ct0, st0, ct1, st1 = 1.0, 0.0, 1.0, 0.0  # a prismatic joint 3 moves by q3 alone
    else:
        t0, t1, ok30, ok31, ct0, st0, ct1, st1 = _cos_sin(g1, g2, -g0, root, zero)
    o2, ea, eb = _v(F, S + D_O2), _v(F, S + D_EA), _v(F, S + D_EB)
    uh0, uh1 = F[S + D_UHAT], F[S + D_UHAT + 1]
    P0 = _v(F, S + D_CENTRE)
    for i in range(2):
        q3, c3, s3 = (t0, ct0, st0) if i == 0 else (t1, ct1, st1)
        v3 = _move_cs(F, flags, 2, q3, c3, s3, P0)
        w = _sub(v3, o2)
        Wa, Wb = _dot(w, ea), _dot(w, eb)
        w2w = _dot(w, w2)
        C1 = 0.5 * _dot(w, w) + F[S + D_UW2] * w2w
        C2 = F[S + D_W1W2] * w2w
        d = ((r1 - C2) if j == 0 else (r0 - C1)) / F[S + D_UNORM]
        W2 = Wa * Wa + Wb * Wb
        h2 = W2 - d * d
        okh = h2 >= -1e-9 * (W2 + 1e-300) - 1e-18
        h = math.sqrt(max(h2, 0.0))
        aw = _atan2(Wb, Wa)
        cw, sw = _unit(Wa, Wb)
        for k in range(2):
            hk = h if k == 0 else -h
            z0 = d * uh0 + hk * (-uh1)
            z1 = d * uh1 + hk * uh0
            if W2 < zero * zero:
                q2 = F[O_REF + 1]
                c2, s2 = math.cos(q2), math.sin(q2)
            else:  # the cos, sin of the difference by the angle sum
                q2 = _atan2(z1, z0) - aw
                cz, sz = _unit(z0, z1)
                c2, s2 = cz * cw + sz * sw, sz * cw - cz * sw
            v2 = _move_cs(F, flags, 1, q2, c2, s2, v3)
            q1, c1, s1, free1 = _angle_cs(w1, _sub(v2, _v(F, S + D_O1)), x, zero)
            if free1:
                q1 = F[O_REF]
                c1, s1 = math.cos(q1), math.sin(q1)
            b = 2 * i + k
            Q[2 * b, 0], Q[2 * b, 1], Q[2 * b, 2] = q1, q2, q3
            ok[2 * b] = (ok30 if i == 0 else ok31) and okh
            CSb[2 * b, 0, 0], CSb[2 * b, 0, 1] = c1, s1
            CSb[2 * b, 1, 0], CSb[2 * b, 1, 1], CSb[2 * b, 2, 0], CSb[2 * b, 2, 1] = c2, s2, c3, s3
            known[2 * b] = 0b111


@numba.njit(cache=True, inline="always")
def _wrist(F, y, u, Q, ok, slot, CSb, known):
    """(q4, q5, q6) of the two wrist branches (wrist.Wrist.solve_vectors) -> slot, slot + 1.

    CSb, known: the cos, sin of q5, and of q4, q6 unless the wrist is on its
    continuum (they move after), as _fk takes them.
    """
    S = O_S
    zero = F[P_ZERO]
    w4, w5, w6 = _v(F, O_W + 9), _v(F, O_W + 12), _v(F, O_W + 15)
    c = F[S + D_C45]
    w45 = _v(F, S + D_W45)
    x6 = _v(F, S + D_X6)
    yw4 = _dot(y, w4)
    a = (yw4 - c * F[S + D_W6W5]) / (1 - c * c)
    b = (F[S + D_W6W5] - c * yw4) / (1 - c * c)
    yp = _sub(y, _scale(w4, yw4))
    g2 = _dot(yp, yp) / (1 - c * c) - b * b
    okw = (1.0 - a * a - b * b - 2 * a * b * c) / F[S + D_W45SQ] >= -1e-12
    g = math.sqrt(max(g2, 0.0))
    lo, hi = F[O_LO + 5], F[O_HI + 5]
    for k in range(2):
        gk = g if k == 0 else -g
        z = _add(_add(_scale(w4, a), _scale(w5, b)), _scale(w45, gk))
        q5, c5, s5, _ = _angle_cs(w5, w6, z, zero)
        q4, c4, s4, free4 = _angle_cs(w4, z, y, zero)
        if free4:
            q4 = F[O_REF + 3]
            c4, s4 = math.cos(q4), math.sin(q4)
        y6 = _rotate(w4, u, c4, -s4)
        y6 = _rotate(w5, y6, c5, -s5)
        q6, c6, s6, _ = _angle_cs(w6, x6, y6, zero)
        if free4:  # on the continuum q4 + sigma q6 = const, q6 into its limits
            mid = 0.5 * (lo + hi)
            q6w = _wrap(q6, mid)
            q6c = min(max(q6w, lo), hi)
            zw4 = _dot(z, w4)
            sigma = 1.0 if zw4 > 0 else (-1.0 if zw4 < 0 else 0.0)
            q4 = q4 - sigma * (q6c - q6w)
            q6 = q6c
        Q[slot + k, 3], Q[slot + k, 4], Q[slot + k, 5] = q4, q5, q6
        ok[slot + k] = okw
        CSb[slot + k, 3, 0], CSb[slot + k, 3, 1] = c4, s4
        CSb[slot + k, 4, 0], CSb[slot + k, 4, 1] = c5, s5
        CSb[slot + k, 5, 0], CSb[slot + k, 5, 1] = c6, s6
        known[slot + k] |= 0b10000 if free4 else 0b111000  # on the continuum q4, q6 move


@numba.njit(cache=True)
def _candidates_decoupled(T, F, flags, RT, Q, ok, CSb, known):
    """The 8 branches of a spherical-wrist 6R arm (arms.Decoupled._candidates).

    Each angle's cos and sin are taken once, and kept for the FK check (CSb, known).
    """
    S = O_S
    C = _add(_mat(T, _v(F, S + D_CT)), (T[0, 3], T[1, 3], T[2, 3]))
    _position(F, flags, C, Q, ok, CSb, known)
    M = O_M
    # RT (3, 4) scratch: R_T R_M^T
    for i in range(3):
        for j in range(3):
            RT[i, j] = (
                T[i, 0] * F[M + 4 * j] + T[i, 1] * F[M + 4 * j + 1] + T[i, 2] * F[M + 4 * j + 2]
            )
    y0, u0 = _mat(RT, _v(F, O_W + 15)), _mat(RT, _v(F, S + D_X6))
    for b in range(4):
        y, u = y0, u0
        for k in range(3):
            if not flags[I_PRIS + k]:
                c, s = CSb[2 * b, k, 0], CSb[2 * b, k, 1]
                w = _v(F, O_W + 3 * k)
                y, u = _rotate(w, y, c, -s), _rotate(w, u, c, -s)
        for k in range(3):
            Q[2 * b + 1, k] = Q[2 * b, k]
            CSb[2 * b + 1, k, 0], CSb[2 * b + 1, k, 1] = CSb[2 * b, k, 0], CSb[2 * b, k, 1]
        known[2 * b + 1] = known[2 * b]
        ok3 = ok[2 * b]
        _wrist(F, y, u, Q, ok, 2 * b, CSb, known)
        ok[2 * b] = ok3 and ok[2 * b]
        ok[2 * b + 1] = ok3 and ok[2 * b + 1]


# ---------------------------------------------------------------- checks


@numba.njit(cache=True, inline="always")
def _fk(F, flags, Q, s, T, CS, known):
    """T[s] (4, 4) of tool0 at q = Q[s] on the axis lines: e_1(q1) ... e_6(q6) M.

    (The product of exponentials.) Rows by index, not views, as in the other
    per-branch helpers (a view of an array that is not borrowed costs two atomic
    reference counts: see :mod:`robokin.kernel_arrays`).

    From joint 6 back to joint 1, each joint moves M's origin and its first two
    columns (the third is their cross product: three vectors turned per joint,
    not a 3 x 3 product); CS[s] (6, 2) holds cos q, sin q of the revolute joints
    (for _label): for joint k with bit k of ``known`` set it holds them already,
    from the step that built the candidate (math.cos, math.sin of q[k], or the
    normalised (dot, cross) whose atan2 is q[k], or angle sums of those: equal
    to cos q[k], sin q[k] up to rounding; the sines and cosines are most of an
    FK's time), the others are computed here.
    """
    M = O_M
    x0, x1, x2 = F[M + 3], F[M + 7], F[M + 11]
    a0, a1, a2 = F[M], F[M + 4], F[M + 8]
    b0, b1, b2 = F[M + 1], F[M + 5], F[M + 9]
    for k in range(5, -1, -1):
        w = _v(F, O_W + 3 * k)
        v = Q[s, k]
        if flags[I_PRIS + k]:
            x0, x1, x2 = x0 + w[0] * v, x1 + w[1] * v, x2 + w[2] * v
            continue
        if known >> k & 1:
            c, sn = CS[s, k, 0], CS[s, k, 1]
        else:
            c, sn = math.cos(v), math.sin(v)
            CS[s, k, 0], CS[s, k, 1] = c, sn
        p = _v(F, O_P + 3 * k)
        x0, x1, x2 = _add(_rotate(w, (x0 - p[0], x1 - p[1], x2 - p[2]), c, sn), p)
        a0, a1, a2 = _rotate(w, (a0, a1, a2), c, sn)
        b0, b1, b2 = _rotate(w, (b0, b1, b2), c, sn)
    T[s, 0, 0], T[s, 1, 0], T[s, 2, 0] = a0, a1, a2
    T[s, 0, 1], T[s, 1, 1], T[s, 2, 1] = b0, b1, b2
    T[s, 0, 2], T[s, 1, 2], T[s, 2, 2] = a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0
    T[s, 0, 3], T[s, 1, 3], T[s, 2, 3] = x0, x1, x2
    T[s, 3, 0] = T[s, 3, 1] = T[s, 3, 2] = 0.0
    T[s, 3, 3] = 1.0


@numba.njit(cache=True, inline="always")
def _pose_error(A, s, Tt):
    """max(|dp|, |R - R_t|_F / sqrt 2) of pose A[s] (AnalyticSolver.task_error on ``pose``)."""
    d0, d1, d2 = A[s, 0, 3] - Tt[0, 3], A[s, 1, 3] - Tt[1, 3], A[s, 2, 3] - Tt[2, 3]
    ep = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    sq = 0.0
    for r in range(3):
        for k in range(3):
            sq += (A[s, r, k] - Tt[r, k]) ** 2
    return max(ep, math.sqrt(sq / 2.0))


@numba.njit(cache=True)
def _moved_axes(F, flags, q, P, W, CS):
    """Points P (6, 3), directions W (6, 3) of the axes at q (polish.moved_axes).

    CS (6, 2) receives cos q, sin q.
    """
    for k in range(6):
        CS[k, 0], CS[k, 1] = math.cos(q[k]), math.sin(q[k])
    for i in range(6):
        pi_, wi = _v(F, O_P + 3 * i), _v(F, O_W + 3 * i)
        for k in range(i - 1, -1, -1):
            c, s = CS[k, 0], CS[k, 1]
            pi_ = _move_cs(F, flags, k, q[k], c, s, pi_)
            if not flags[I_PRIS + k]:
                wi = _rotate(_v(F, O_W + 3 * k), wi, c, s)
        P[i, 0], P[i, 1], P[i, 2] = pi_
        W[i, 0], W[i, 1], W[i, 2] = wi


@numba.njit(cache=True)
def _polish(F, flags, Q, s, Tt, poses, CSb, P, W, J, G, rhs):
    """Gauss-Newton steps of q = Q[s] towards Tt on ``pose`` (polish.polish, one row).

    poses[s] and CSb[s] are its scratch (the caller's FK after it rewrites them).
    """
    q, A, CS = Q[s], poses[s], CSb[s]
    for _ in range(int(F[P_POLISH_STEPS])):
        _fk(F, flags, Q, s, poses, CSb, 0)
        e = np.empty(6)
        for i in range(3):
            e[i] = Tt[i, 3] - A[i, 3]
        small_rotation_error(Tt, A, np.empty((3, 3)), e)  # dw from E = R_t R^T
        big = 0.0
        for i in range(6):
            big = max(big, abs(e[i]))
        if not big > F[P_DONE]:
            return
        _moved_axes(F, flags, q, P, W, CS)
        x = (A[0, 3], A[1, 3], A[2, 3])
        for k in range(6):
            wk = (W[k, 0], W[k, 1], W[k, 2])
            if flags[I_PRIS + k]:
                lin, ang = wk, (0.0, 0.0, 0.0)
            else:
                lin, ang = _cross(wk, _sub(x, (P[k, 0], P[k, 1], P[k, 2]))), wk
            J[0, k], J[1, k], J[2, k] = lin
            J[3, k], J[4, k], J[5, k] = ang
        for a in range(6):
            acc = 0.0
            for r in range(6):
                acc += J[r, a] * e[r]
            rhs[a] = acc
            for b in range(6):
                acc = 0.0
                for r in range(6):
                    acc += J[r, a] * J[r, b]
                G[a, b] = acc + (F[P_DAMP] if a == b else 0.0)
        # LU with partial pivoting (numpy.linalg.solve's method)
        for c in range(6):
            piv = c
            for r in range(c + 1, 6):
                if abs(G[r, c]) > abs(G[piv, c]):
                    piv = r
            if piv != c:
                for k in range(6):
                    G[c, k], G[piv, k] = G[piv, k], G[c, k]
                rhs[c], rhs[piv] = rhs[piv], rhs[c]
            for r in range(c + 1, 6):
                f = G[r, c] / G[c, c]
                for k in range(c, 6):
                    G[r, k] -= f * G[c, k]
                rhs[r] -= f * rhs[c]
        for c in range(5, -1, -1):
            acc = rhs[c]
            for k in range(c + 1, 6):
                acc -= G[c, k] * rhs[k]
            rhs[c] = acc / G[c, c]
        for k in range(6):
            q[k] += rhs[k]


@numba.njit(cache=True)
def _check_target(T, F):
    """0 for a rigid transform; else the first failed check of check_targets (1-4)."""
    for i in range(4):
        for j in range(4):
            if not math.isfinite(T[i, j]):
                return 1
    for i in range(3):
        if abs(T[i, 3]) > F[P_MAXC]:
            return 2
    if abs(T[3, 0]) > 1e-12 or abs(T[3, 1]) > 1e-12 or abs(T[3, 2]) > 1e-12:
        return 3
    if abs(T[3, 3] - 1.0) > 1e-12:
        return 3
    for i in range(3):
        for k in range(3):
            s = T[0, i] * T[0, k] + T[1, i] * T[1, k] + T[2, i] * T[2, k]
            if abs(s - (1.0 if i == k else 0.0)) > F[P_ORTHO]:
                return 4
    det = (
        T[0, 0] * (T[1, 1] * T[2, 2] - T[1, 2] * T[2, 1])
        - T[0, 1] * (T[1, 0] * T[2, 2] - T[1, 2] * T[2, 0])
        + T[0, 2] * (T[1, 0] * T[2, 1] - T[1, 1] * T[2, 0])
    )
    return 4 if det < 0 else 0


@numba.njit(cache=True, inline="always")
def _finish(T, F, flags, Q, ok, poses, CSb, known, errs, S):
    """AnalyticSolver.solve_chunk on one target's candidates Q (8, 6), ok (8,).

    poses (8, 4, 4) receives each valid candidate's FK, CSb (8, 6, 2) the cos, sin
    of its q (those of the joints in the bitmask known[s] are there already:
    see _fk), errs (8,) the pose error (_pose_error) of each kept one. The check
    reuses the pose computed before the 2 pi wrap unless polishing or clipping
    moved q (the wrap itself changes the pose by rounding only, ~1e-16 against
    the check's 1e-9): one FK per candidate instead of two.
    """
    lt = F[P_LIMIT]
    for s in range(BRANCHES):
        for k in range(6):
            if not math.isfinite(Q[s, k]):
                ok[s] = False
        if not ok[s]:
            _zero_row(Q, s)
            continue
        _fk(F, flags, Q, s, poses, CSb, known[s])
        err = _pose_error(poses, s, T)
        moved = err > F[P_VERIFY] and err < F[P_POLISH_FROM]
        if moved:
            P, W, J, G, rhs = _polish_views(S)
            _polish(F, flags, Q, s, T, poses, CSb, P, W, J, G, rhs)
        for k in range(6):
            v = Q[s, k]
            if not flags[I_PRIS + k]:
                mid = F[O_MID + k]
                v = _wrap(v, mid)
            lo, hi = F[O_LO + k], F[O_HI + k]
            if v < lo - lt or v > hi + lt:
                ok[s] = False
            elif v < lo or v > hi:
                v = min(max(v, lo), hi)
                moved = True
            Q[s, k] = v
        if not ok[s]:
            _zero_row(Q, s)
        elif moved:
            _fk(F, flags, Q, s, poses, CSb, 0)
            err = _pose_error(poses, s, T)
            ok[s] = err <= F[P_VERIFY]
        else:
            ok[s] = err <= F[P_VERIFY]
        errs[s] = err
    for i in range(BRANCHES):
        for j in range(i + 1, BRANCHES):
            if ok[i] and ok[j]:
                same = True
                for k in range(6):
                    if not abs(Q[i, k] - Q[j, k]) < F[P_DUP]:
                        same = False
                if same:
                    ok[j] = False
    for s in range(BRANCHES):
        if not ok[s]:
            _zero_row(Q, s)


@numba.njit(cache=True, inline="always")
def _zero_row(Q, s):
    """Q[s, :] = 0 (a loop: the slice would be a view)."""
    for k in range(Q.shape[1]):
        Q[s, k] = 0.0


# ---------------------------------------------------------------- what ik_all adds


@numba.njit(cache=True, inline="always")
def _moved(F, flags, k0, Q, i, CS, j, x, direction):
    """Point (or direction) x moved by joints k0, k0 - 1, ..., 0 (polish.moved_axes' order).

    q = Q[i], its cos, sin CS[j] (6, 2).
    """
    for k in range(k0, -1, -1):
        c, s = CS[j, k, 0], CS[j, k, 1]
        if not direction:
            x = _move_cs(F, flags, k, Q[i, k], c, s, x)
        elif not flags[I_PRIS + k]:
            x = _rotate(_v(F, O_W + 3 * k), x, c, s)
    return x


@numba.njit(cache=True)
def _label(F, flags, Q, i, CS, j):
    """Branch index shoulder_right * 4 + elbow_up * 2 + noflip of q = Q[i] (labels._spatial).

    CS[j] (6, 2): cos q, sin q (from _finish's FK check of q, or of q before its
    2 pi wrap: the same up to rounding). Only the axes the names need are
    moved: points of axes 1-4, directions of axes 2, 4, 5, 6, and the wrist point.
    """
    ur = flags[I_KIND] == KIND_UR
    wp = _v(F, O_S + (U_P0 if ur else D_CENTRE))
    wp = _moved(F, flags, 3 if ur else 2, Q, i, CS, j, wp, False)
    p0 = _v(F, O_P)
    p1 = _moved(F, flags, 0, Q, i, CS, j, _v(F, O_P + 3), False)
    p2 = _moved(F, flags, 1, Q, i, CS, j, _v(F, O_P + 6), False)
    c = _moved(F, flags, 2, Q, i, CS, j, _v(F, O_P + 9), False) if ur else wp
    w1 = _v(F, O_W)
    w2 = _moved(F, flags, 0, Q, i, CS, j, _v(F, O_W + 3), True)
    right = _dot(_cross(w1, w2), _sub(wp, p0)) >= 0
    s = _sub(p1, _scale(w2, _dot(_sub(p1, c), w2)))
    e = _sub(p2, _scale(w2, _dot(_sub(p2, c), w2)))
    d = _sub(c, s)
    es = _sub(e, s)
    off = _sub(es, _scale(d, _dot(es, d) / max(_dot(d, d), 1e-300)))
    side = _dot(off, w1)
    if abs(side) <= 1e-12 * max(1.0, math.sqrt(_dot(off, off))):
        side = -_dot(w2, _cross(es, d))
    up = side >= 0
    w4 = _moved(F, flags, 2, Q, i, CS, j, _v(F, O_W + 9), True)
    w5 = _moved(F, flags, 3, Q, i, CS, j, _v(F, O_W + 12), True)
    w6 = _moved(F, flags, 4, Q, i, CS, j, _v(F, O_W + 15), True)
    noflip = _dot(_cross(w4, w5), w6) >= 0
    return 4 * int(right) + 2 * int(up) + int(noflip)


@numba.njit(cache=True, inline="always")
def _representative(F, flags, Q, j, q0, near, out, n):
    """The 2 pi copy of q = Q[j] nearest q0 (near), else in [-pi, pi], else nearest mid.

    (ik_all's.) Written to out[n].
    """
    for i in range(6):
        out[n, i] = Q[j, i]
        lo, hi = F[O_RLO + i], F[O_RHI + i]
        if not (flags[I_REV + i] and hi - lo > TWO_PI):
            continue
        v = Q[j, i]
        if near:  # the copy nearest q0, when no other copy can be as near
            c = v + TWO_PI * round((q0[i] - v) / TWO_PI)
            if lo <= c <= hi and abs(c - q0[i]) < math.pi - 1e-9:
                out[n, i] = c
                continue
        elif lo <= v <= hi and abs(v) < math.pi - 1e-9:  # the one copy in [-pi, pi]
            continue
        mid = 0.5 * (lo + hi)
        k0 = math.ceil((lo - 1e-10 - v) / TWO_PI)
        k1 = math.floor((hi + 1e-10 - v) / TWO_PI)
        best, bflag, bkey = v, 2, np.inf
        for m in range(int(k1 - k0) + 1):
            c = min(max(v + TWO_PI * (k0 + m), lo), hi)
            if near:
                flag, key = 0, abs(c - q0[i])
            else:
                flag, key = (1 if abs(c) > math.pi + 1e-12 else 0), abs(c - mid)
            if flag < bflag or (flag == bflag and key < bkey):
                best, bflag, bkey = c, flag, key
        out[n, i] = best


@numba.njit(cache=True, inline="always")
def _all_solutions(T, F, flags, q0, near, labelled, Q, ok, R, lab, poses, CSb, errs, S, keep):
    """Distinct, checked representatives R[:count] (ik_all), sorted by q0 if near.

    With ``labelled``, lab[:count] receives their branch indices (else -1).

    The pose check (log3, as ik_all's) runs on the poses _finish computed, and
    only for a solution whose _finish error d = errs[s] is above MATCH / 2 (it
    never is on a well-built arm): below, d bounds the check. With R the FK's
    rotation and any target Rt, E = R Rt^T has |E - I|_F = |R - Rt|_F = sqrt 2 d
    (R orthogonal), so the skew vector w of E has |w| <= 2 d, and log3's angle
    is |w| / 2 (1 + theta^2 / 6) <= d (1 + 1e-18) for d <= 1e-9; the position
    error is the same number in both.
    """
    n = _distinct(F, flags, Q, ok, keep)
    count = 0
    for m in range(n):
        j = keep[m]
        good = errs[j] <= 0.5 * F[P_MATCH]
        if not good:
            e, Es = _check_views(S)
            mask = keep[BRANCHES:]  # ones: every pose row
            _, pe, oe = task_error_from_poses(poses[j], T, mask, e, Es)
            good = pe <= F[P_MATCH] and oe <= F[P_MATCH]
        for k in range(6):
            if Q[j, k] < F[O_ULO + k] - 1e-12 or Q[j, k] > F[O_UHI + k] + 1e-12:
                good = False
        if not good:
            continue
        lab[count] = _label(F, flags, Q, j, CSb, j) if labelled else -1
        _representative(F, flags, Q, j, q0, near, R, count)
        count += 1
    if near:
        _sort_by_distance(R, count, q0, _sort_views(S), lab)
    return count


@numba.njit(cache=True, inline="always")
def _distinct(F, flags, Q, ok, keep):
    """keep[:n] = the first of each group of rows Q[s] with ok[s] equal modulo 2 pi; n.

    Equal: every joint within P_SAME (revolute ones, I_REV, modulo 2 pi).
    """
    n = 0
    for s in range(ok.shape[0]):
        if not ok[s]:
            continue
        dup = False
        for m in range(n):
            same = True
            for k in range(6):
                d = Q[s, k] - Q[keep[m], k]
                if flags[I_REV + k]:
                    d = _wrap(d, 0.0)
                if not abs(d) < F[P_SAME]:
                    same = False
                    break
            if same:
                dup = True
                break
        if not dup:
            keep[n] = s
            n += 1
    return n


@numba.njit(cache=True, inline="always")
def _sort_by_distance(R, count, q0, dist, lab):
    """R[:count] sorted by distance to q0 (stable insertion sort: ik_all's stable argsort).

    dist (>= count,) float scratch; lab[:count] is permuted alongside (labels,
    or any int scratch).
    """
    for m in range(count):
        s = 0.0
        for k in range(6):
            s += (R[m, k] - q0[k]) ** 2
        dist[m] = math.sqrt(s)
    for m in range(1, count):
        j = m
        while j > 0 and dist[j - 1] > dist[j]:
            dist[j - 1], dist[j] = dist[j], dist[j - 1]
            lab[j - 1], lab[j] = lab[j], lab[j - 1]
            for k in range(6):
                R[j - 1, k], R[j, k] = R[j, k], R[j - 1, k]
            j -= 1


#: float64 scratch of one target, carved by _views and the others below: the offsets of
#: poses (8, 4, 4), CSb (8, 6, 2), Q (8, 6), J, G (6, 6), P, W (6, 3), Es (3, 3), TM (3, 4),
#: errs, dist (8), rhs, e (6), each after the one before
S_POSES, S_CSB = 0, 16 * BRANCHES
S_Q = S_CSB + 12 * BRANCHES
S_J = S_Q + 6 * BRANCHES
S_G, S_P = S_J + 36, S_J + 72
S_W, S_ES = S_P + 18, S_P + 36
S_TM = S_ES + 9
S_ERRS = S_TM + 12
S_DIST = S_ERRS + BRANCHES
S_RHS = S_DIST + BRANCHES
S_E = S_RHS + 6
SCRATCH = S_E + 6


@numba.njit(cache=True, inline="always")
def _v2(S, o, n, m):
    """S[o : o + n m] as an (n, m) C-order view (as_strided: no reshape call)."""
    return as_strided(S[o:], shape=(n, m), strides=(8 * m, 8))


@numba.njit(cache=True, inline="always")
def _v3(S, o, n, m, k):
    """S[o : o + n m k] as an (n, m, k) C-order view."""
    return as_strided(S[o:], shape=(n, m, k), strides=(8 * m * k, 8 * k, 8))


@numba.njit(cache=True, inline="always")
def _views(S):
    """Every target's scratch arrays, views of S (SCRATCH,): poses, CSb, TM, errs.

    The rarer steps carve theirs when they run (_polish_views, _check_views,
    _sort_views): a view is cheap, not free.
    """
    poses, CSb = _v3(S, S_POSES, BRANCHES, 4, 4), _v3(S, S_CSB, BRANCHES, 6, 2)
    return poses, CSb, _v2(S, S_TM, 3, 4), S[S_ERRS : S_ERRS + BRANCHES]


@numba.njit(cache=True, inline="always")
def _polish_views(S):
    """_polish's scratch: P, W (6, 3), J, G (6, 6), rhs (6,)."""
    P, W, J, G = _v2(S, S_P, 6, 3), _v2(S, S_W, 6, 3), _v2(S, S_J, 6, 6), _v2(S, S_G, 6, 6)
    return P, W, J, G, S[S_RHS : S_RHS + 6]


@numba.njit(cache=True, inline="always")
def _check_views(S):
    """The log3 check's scratch: e (6,), Es (3, 3)."""
    return S[S_E : S_E + 6], _v2(S, S_ES, 3, 3)


@numba.njit(cache=True, inline="always")
def _sort_views(S):
    """The sort by distance's scratch: dist (8,)."""
    return S[S_DIST : S_DIST + BRANCHES]


@numba.njit(cache=True)
def _solve_target(T, F, flags, q0, full, labelled, Q, R, S, views, ok, lab, keep, known):
    """One target: (status, count); Q (8, 6) and ok (8,) as solve_batch, R[:count] as ik_all.

    labelled: lab[:count] receives the branch indices of R[:count] (see _all_solutions).

    status: 0, or the target check that failed (full only; no solve then).
    S: SCRATCH floats, views = _views(S) (made once by the caller); ok, lab,
    known (8,), keep (8 + 6,) int scratch (keep's last 6 must be ones: the task mask).
    """
    poses, CSb, TM, errs = views
    status = _check_target(T, F) if full else 0  # solve_batch: checked already
    count = 0
    for s in range(BRANCHES):
        ok[s], known[s] = False, 0
    if status != 0:
        for s in range(BRANCHES):
            _zero_row(Q, s)
        return status, 0
    if flags[I_KIND] == KIND_UR:
        _candidates_ur(T, F, flags, TM, Q, ok, CSb, known)
    else:
        _candidates_decoupled(T, F, flags, TM, Q, ok, CSb, known)
    _finish(T, F, flags, Q, ok, poses, CSb, known, errs, S)
    if full:
        count = _all_solutions(
            T,
            F,
            flags,
            q0,
            full == 2,
            labelled,
            Q,
            ok,
            R,
            lab,
            poses,
            CSb,
            errs,
            S,
            keep,
        )
    return 0, count


@numba.njit(cache=True, nogil=True)
def solve_closed_form(Ts, F, flags, q0, full, S, Q, R, info):
    """Solve targets Ts (N, 4, 4), one after the other.

    Per target t: the branch candidates Q[t] (8, 6) and their flags
    info[t, INFO_OK:] as AnalyticSolver.solve_batch; with ``full`` (1; 2: sorted
    by q0 (6,)) also ik_all's distinct representatives R[t, :count] (R: (N, 8, 6)),
    their label indices info[t, INFO_LABEL:] and count = info[t, INFO_COUNT].
    info[t, INFO_STATUS]: 0, or the target check that failed (full only; no
    solve then). S: SCRATCH floats of the caller's (every array is borrowed:
    :mod:`robokin.kernel_arrays`).
    """
    Ts, F, flags, q0, S = borrowed(Ts), borrowed(F), borrowed(flags), borrowed(q0), borrowed(S)
    Q, R, info = borrowed(Q), borrowed(R), borrowed(info)
    ok = np.empty(BRANCHES, dtype=np.bool_)
    lab, known = np.empty(BRANCHES, dtype=np.int64), np.empty(BRANCHES, dtype=np.int64)
    keep = np.ones(BRANCHES + 6, dtype=np.int64)  # distinct slots, then the task mask
    views = _views(S)
    labelled = flags[I_LABEL] != 0
    for t in range(Ts.shape[0]):
        status, count = _solve_target(
            Ts[t], F, flags, q0, full, labelled, Q[t], R[t], S, views, ok, lab, keep, known
        )
        info[t, INFO_STATUS] = status
        info[t, INFO_COUNT] = count
        for s in range(BRANCHES):
            info[t, INFO_OK + s] = ok[s]
            info[t, INFO_LABEL + s] = lab[s] if s < count else -1


#: The single call's buffer B (float64), one per robot: F (SIZE), flags (I_SIZE int64
#: bits), the int scratch (lab, known (8), keep (8 + 6, the last 6 ones) as int64
#: bits), ok (8 bools in one float) and the scratch (SCRATCH); offsets
B_FLAGS = SIZE
B_INT = B_FLAGS + I_SIZE
B_KEEP = B_INT + 2 * BRANCHES
B_OK = B_KEEP + BRANCHES + 6
B_S = B_OK + 1
B_SIZE = B_S + SCRATCH


@numba.njit(cache=True)
def solve_one(T, B, q0, full, R):
    """ik_all of one target T (4, 4) (``full`` 1; 2: sorted by q0 (6,)), the single call.

    B: the robot's buffer (F, flags and the scratch at the B_ offsets: one
    array to convert, not four, and no allocation; q0 is an argument, so that
    no other thread's q0 can be written between its write and the call: any
    float64 (6,) array when full is 1); R (8, 6) receives the distinct
    representatives R[:count]. Returns count, or -status when T fails a check
    (status as solve_closed_form's). No labels: the caller asks label_rows
    when they are read. The arguments are borrowed (no reference counts:
    :mod:`robokin.kernel_arrays`). The GIL is kept: a call of ~3 us gains
    nothing from releasing it (~50 ns), and so one B per robot serves every
    thread.
    """
    T, B, q0, R = borrowed(T), borrowed(B), borrowed(q0), borrowed(R)
    F, flags, S = B[:B_FLAGS], B[B_FLAGS:B_INT].view(np.int64), B[B_S:]
    ints = B[B_INT:B_OK].view(np.int64)
    lab, known, keep = ints[:BRANCHES], ints[BRANCHES : 2 * BRANCHES], ints[2 * BRANCHES :]
    ok = B[B_OK:B_S].view(np.bool_)
    # Q in C order and labelled a bool (not the literal False): the batch entry's argument
    # types, so _solve_target and what it inlines compile once for both entries
    Q = S[S_Q : S_Q + 6 * BRANCHES].reshape((BRANCHES, 6))
    views = _views(S)
    status, count = _solve_target(
        T, F, flags, q0, full, full < 0, Q, R, S, views, ok, lab, keep, known
    )
    return -status if status != 0 else count


@numba.njit(cache=True, nogil=True)
def label_rows(Q, F, flags, lab):
    """lab[i]: the branch index of solution Q[i] (Q (n, 6), lab (n,) int64; -1: none)."""
    Q, F, flags, lab = borrowed(Q), borrowed(F), borrowed(flags), borrowed(lab)
    CS = np.empty((1, 6, 2))
    for i in range(Q.shape[0]):
        for k in range(6):
            CS[0, k, 0], CS[0, k, 1] = math.cos(Q[i, k]), math.sin(Q[i, k])
        lab[i] = _label(F, flags, Q, i, CS, 0) if flags[I_LABEL] else -1
