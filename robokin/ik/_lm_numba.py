"""The numba engine: :mod:`robokin.ik.lm`'s algorithm compiled, one target per loop iteration.

Imported lazily (numba is the optional ``fast`` extra). Each target runs its
own Levenberg-Marquardt with the compiled FK + Jacobian and task error of
:mod:`robokin.kinematics._numba_chain` on the chain arrays of
``robot.chain(frame)``, a Cholesky solve of the m x m damped system, the joint
wrap, stall test and nearest-of-CANDIDATES restarts of :mod:`robokin.ik.lm`,
and the restart draws of :mod:`robokin.ik.restarts` (the same splitmix64
keys). The parallel loop runs over work items of CHUNK targets, handed out one
at a time (``numba.parallel_chunksize(1)``: a target that needs many restarts
does not leave the other thread idle); scratch arrays are allocated once per
item. Results do not depend on the schedule. Cached on disk (``cache=True``).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import prange

from robokin import kernel_cache  # noqa: F401 (the caches' stamps; before any @njit)
from robokin.ik import lm
from robokin.ik import restarts as _r
from robokin.ik.evaluate import joint_periods
from robokin.kinematics._numba_chain import fk_jacobian, task_error_from_poses

#: Batches from this many targets on run in parallel (below, thread start-up dominates).
PARALLEL_MIN = 16
#: Targets per work item of the parallel loop (scratch arrays are allocated once per
#: item; items are handed out one at a time, so a slow target does not idle a thread).
CHUNK = 16
_U = np.uint64
_GOLDEN, _KI, _KA, _KJ = _U(_r.GOLDEN), _U(_r.K_INDEX), _U(_r.K_ATTEMPT), _U(_r.K_JOINT)
_M1, _M2 = _U(0xBF58476D1CE4E5B9), _U(0x94D049BB133111EB)
_S30, _S27, _S31, _S11 = _U(30), _U(27), _U(31), _U(11)


@numba.njit(cache=True, inline="always")
def _uniform(base, index, attempt, j):
    z = base + _U(index) * _KI + _U(attempt) * _KA + _U(j) * _KJ
    z = (z ^ (z >> _S30)) * _M1
    z = (z ^ (z >> _S27)) * _M2
    z = z ^ (z >> _S31)
    return np.float64(z >> _S11) * (1.0 / 9007199254740992.0)


@numba.njit(cache=True)
def _damped_step(J, e, rows, lam, free, A, y, dq):
    """Dq = -J_f^T (J_f J_f^T + lam I)^-1 e_r by Cholesky; J_f: task rows, free columns."""
    m, n = rows.shape[0], J.shape[1]
    for a in range(m):
        for b in range(a + 1):
            s = 0.0
            for j in range(n):
                s += J[rows[a], j] * J[rows[b], j] * free[j]
            A[a, b] = s + (lam if a == b else 0.0)
    for a in range(m):  # Cholesky, lower triangle in place
        for b in range(a + 1):
            s = A[a, b]
            for k in range(b):
                s -= A[a, k] * A[b, k]
            if a == b:
                A[a, a] = math.sqrt(max(s, 1e-300))
            else:
                A[a, b] = s / A[b, b]
    for a in range(m):
        s = e[rows[a]]
        for k in range(a):
            s -= A[a, k] * y[k]
        y[a] = s / A[a, a]
    for a in range(m - 1, -1, -1):
        s = y[a]
        for k in range(a + 1, m):
            s -= A[k, a] * y[k]
        y[a] = s / A[a, a]
    for j in range(n):
        s = 0.0
        for a in range(m):
            s -= J[rows[a], j] * y[a]
        s *= free[j]
        dq[j] = s if math.isfinite(s) else 0.0


@numba.njit(cache=True)
def _step(J, e, rows, lam, q, lower, upper, period, free, A, y, dq, max_step):
    """The damped step with the joints that sit on a limit and push outward held still.

    A joint on a limit whose period (2 pi for a revolute joint, else 0) fits
    inside its limits is wrapped to the other side instead (the same pose).
    """
    n = J.shape[1]
    free[:] = 1.0
    for _ in range(3):
        _damped_step(J, e, rows, lam, free, A, y, dq)
        blocked = False
        for j in range(n):
            if free[j] == 0.0:
                continue
            if q[j] <= lower[j] and dq[j] < 0.0:
                if period[j] > 0.0 and q[j] + period[j] <= upper[j]:
                    q[j] += period[j]
                else:
                    free[j] = 0.0
                    blocked = True
            elif q[j] >= upper[j] and dq[j] > 0.0:
                if period[j] > 0.0 and q[j] - period[j] >= lower[j]:
                    q[j] -= period[j]
                else:
                    free[j] = 0.0
                    blocked = True
        if not blocked:
            break
    big = 0.0
    for j in range(n):
        big = max(big, abs(dq[j]))
    if big > max_step:
        for j in range(n):
            dq[j] *= max_step / big


@numba.njit(cache=True)
def _scratch(K, n, mask, W):
    """The work arrays of one target (K joints on the chain, n columns, task mask, W)."""
    m = 0
    for i in range(6):
        m += mask[i]
    rows = np.empty(m, dtype=np.int64)
    r = 0
    for i in range(6):
        if mask[i]:
            rows[r] = i
            r += 1
    return (
        np.empty((K, 3)), np.empty((K, 3)), np.empty((4, 4)),
        np.empty((3, 3)), np.empty(3), np.empty((3, 3)), np.empty((3, 3)),
        np.empty((6, n)), np.empty((6, n)), np.empty(6), np.empty(6),
        np.empty((m, m)), np.empty(m), np.empty(n),
        np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(W), rows,
    )  # fmt: skip


@numba.njit(cache=True)
def _solve_one(t, chain, Ts, seeds, limits, mask, settings, index, params, out, scratch):
    """Solve target t; fill row t of ``out`` = (Q, PE, OE, IT, OK).

    ``chain`` = (PR, Pp, kind, axis, column, FR, Fp), the chain arrays;
    ``limits`` = (lower, upper, box_lo, box_hi); ``settings`` = (tol_p, tol_o,
    max_iter, max_restarts, base); ``params`` holds :mod:`robokin.ik.lm`'s
    constants (an argument, not a global: numba's disk cache would keep a
    stale global); ``scratch`` is :func:`_scratch`'s tuple.
    """
    PR, Pp, kind, axis, column, FR, Fp = chain
    lower, upper, box_lo, box_hi, period = limits
    tol_p, tol_o, max_iter, max_restarts, base = settings
    Q, PE, OE, IT, OK = out
    LAMBDA_INIT, LAMBDA_DOWN, LAMBDA_UP, LAMBDA_MIN = params[0], params[1], params[2], params[3]
    LAMBDA_MAX, MAX_STEP, PROGRESS, MAX_WINDOWS = params[4], params[5], params[6], params[7]
    W, STALL = np.int64(params[8]), params[9]
    NC, CW = np.int64(params[10]), params[11]
    Z, Org, T, Rs, ps, tmp, Es, J, Jt, e, et, A, y, dq, q, qt, best, free, hist, rows = scratch
    Tt = Ts[t]
    n = seeds.shape[1]
    for j in range(n):
        q[j] = min(max(seeds[t, j], lower[j]), upper[j])
    fk_jacobian(q, PR, Pp, kind, axis, column, FR, Fp, Z, Org, T, J, Rs, ps, tmp)
    E, pe, oe = task_error_from_poses(T, Tt, mask, e, Es)
    best[:] = q
    best_E, best_pe, best_oe = E, pe, oe
    lam = LAMBDA_INIT
    attempt, it_attempt, its, windows = 0, 0, 0, 0
    E_mark = E
    k_att = 0
    hist[0] = E
    solved = pe <= tol_p and oe <= tol_o
    while not solved:
        _step(J, e, rows, lam, q, lower, upper, period, free, A, y, dq, MAX_STEP)
        for j in range(n):
            qt[j] = min(max(q[j] + dq[j], lower[j]), upper[j])
        fk_jacobian(qt, PR, Pp, kind, axis, column, FR, Fp, Z, Org, T, Jt, Rs, ps, tmp)
        Et, pet, oet = task_error_from_poses(T, Tt, mask, et, Es)
        its += 1
        it_attempt += 1
        if Et < E:
            q[:] = qt
            J[:, :] = Jt
            e[:] = et
            E, pe, oe = Et, pet, oet
            lam = max(lam * LAMBDA_DOWN, LAMBDA_MIN)
            if E < best_E:
                best[:] = q
                best_E, best_pe, best_oe = E, pe, oe
            if pe <= tol_p and oe <= tol_o:
                solved = True
                break
        else:
            lam *= LAMBDA_UP
        k_att += 1
        slot = k_att % W
        stalled = k_att >= W and E > STALL * hist[slot]
        hist[slot] = E
        if it_attempt >= max_iter and lam <= LAMBDA_MAX and E < PROGRESS * E_mark:
            if windows < MAX_WINDOWS:  # still converging (slowly, near a singularity)
                windows += 1
                it_attempt = 0
                E_mark = E
        if stalled or lam > LAMBDA_MAX or it_attempt >= max_iter:
            attempt += 1
            windows = 0
            if attempt > max_restarts:
                break
            score = 0.0
            for c in range(NC):  # the draw nearest the target (position-weighted) of NC
                draw = (attempt - 1) * NC + c + 1
                for j in range(n):
                    u = _uniform(base, index[t], draw, j)
                    qt[j] = box_lo[j] + u * (box_hi[j] - box_lo[j])
                fk_jacobian(qt, PR, Pp, kind, axis, column, FR, Fp, Z, Org, T, Jt, Rs, ps, tmp)
                Et, pet, oet = task_error_from_poses(T, Tt, mask, et, Es)
                sc = pet * pet + CW * oet * oet
                if c == 0 or sc < score:
                    score = sc
                    q[:] = qt
                    J[:, :] = Jt
                    e[:] = et
                    E, pe, oe = Et, pet, oet
            lam = LAMBDA_INIT
            it_attempt = 0
            E_mark = E
            k_att = 0
            hist[0] = E
            if E < best_E:
                best[:] = q
                best_E, best_pe, best_oe = E, pe, oe
            if pe <= tol_p and oe <= tol_o:
                solved = True
    if solved:
        Q[t, :] = q
        PE[t], OE[t] = pe, oe
    else:
        Q[t, :] = best
        PE[t], OE[t] = best_pe, best_oe
    IT[t] = its
    OK[t] = solved


@numba.njit(cache=True)
def _solve_range(lo, hi, chain, Ts, seeds, limits, mask, settings, index, params, out):
    """Targets lo..hi-1, one after the other, in one set of scratch arrays."""
    W = np.int64(params[8])
    scratch = _scratch(chain[2].shape[0], seeds.shape[1], mask, W)
    for t in range(lo, hi):
        _solve_one(t, chain, Ts, seeds, limits, mask, settings, index, params, out, scratch)


@numba.njit(parallel=True, cache=True)
def solve_parallel(chain, Ts, seeds, limits, mask, settings, index, params, out, chunk):
    """Every target, in parallel (prange over items of ``chunk`` targets)."""
    N = seeds.shape[0]
    for c in prange((N + chunk - 1) // chunk):
        lo = c * chunk
        hi = min(N, lo + chunk)
        _solve_range(lo, hi, chain, Ts, seeds, limits, mask, settings, index, params, out)


@numba.njit(cache=True)
def solve_serial(chain, Ts, seeds, limits, mask, settings, index, params, out):
    """Every target, one after the other (small batches: no thread start-up)."""
    _solve_range(0, seeds.shape[0], chain, Ts, seeds, limits, mask, settings, index, params, out)


def _params() -> np.ndarray:
    return np.array(
        [lm.LAMBDA_INIT, lm.LAMBDA_DOWN, lm.LAMBDA_UP, lm.LAMBDA_MIN, lm.LAMBDA_MAX, lm.MAX_STEP,
         lm.PROGRESS, lm.MAX_WINDOWS, lm.STALL_WINDOW, lm.STALL_RATIO, lm.CANDIDATES,
         lm.CANDIDATE_WEIGHT], dtype=np.float64,
    )  # fmt: skip


def solve_numba(chain, Ts, seeds, lower, upper, mask, opts: lm.Options) -> lm.Raw:
    """Solve targets Ts (N, 4, 4) from seeds (N, nq): parallel, or serial for a small batch."""
    N, n = seeds.shape
    index = _r.target_keys(Ts)
    box_lo, box_hi = _r.sampling_box(lower, upper)
    base = np.uint64((int(opts.seed) * _r.GOLDEN) & 0xFFFFFFFFFFFFFFFF)
    Q = np.empty((N, n))
    PE, OE = np.empty(N), np.empty(N)
    IT = np.empty(N, dtype=np.int64)
    OK = np.empty(N, dtype=np.bool_)
    args = (
        (chain.R, chain.p, chain.kind, chain.axis, chain.column, chain.R_frame, chain.p_frame),
        np.ascontiguousarray(Ts),
        np.ascontiguousarray(seeds),
        (lower, upper, box_lo, box_hi, joint_periods(chain, n)),
        np.asarray(mask, dtype=np.int64),
        (opts.tol_position, opts.tol_orientation, opts.max_iterations, opts.restarts, base),
        index,
        _params(),
        (Q, PE, OE, IT, OK),
    )
    if N >= PARALLEL_MIN:
        with numba.parallel_chunksize(1):  # dynamic: one item at a time to each thread
            solve_parallel(*args, CHUNK)
    else:
        solve_serial(*args)
    return lm.Raw(Q, PE, OE, IT, OK)
