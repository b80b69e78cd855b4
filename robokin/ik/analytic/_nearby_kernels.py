"""The calibrated arms' candidates (``near_<structure>``), compiled (numba), target by target.

Imported lazily (numba is the optional ``fast`` extra) by
:mod:`robokin.ik.analytic.nearby` once :func:`robokin.jit.use_numba` said the
cache is warm. :func:`nearby_candidates` is the part of
``Nearby._candidates`` after the two candidate sets (both computed by the
kernels that already exist: the idealised arm's closed form and the general
6R elimination's 24 polished roots): the elimination's roots compacted to the
16 most accurate, the idealised candidates next to a root already found
dropped, the others polished on the arm's own lines, every FK error, and the
24 candidates ordered (valid first, the most accurate first), as the numpy
path does step for step. The tolerances are arguments (``F``), so numba's
disk cache never keeps a stale value.

:func:`nearby_one` is ``ik_all`` of one target in one compiled call (the
single call, :mod:`robokin.ik.analytic.nearby_single`): the kernels the batch
path runs for one target, in the same order and on the same arrays (the
closed forms' target check, the idealised arm's candidates from its closed
form's kernel or ``decoupled_skew``, the elimination's roots,
:func:`nearby_candidates`, ``finish_pose``), then what
:func:`robokin.ik.all_solutions.ik_all` does in numpy after ``solve_batch``:
the distinct configurations modulo 2 pi, the pose check, the robot's limits,
each one's 2 pi copy nearest q0 (or in [-pi, pi]: the closed forms'
``_representative``) and the sort by distance to q0. The pose check is
bounded by ``finish_pose``'s own check, as in the closed forms'
``_all_solutions`` (the bound is in its docstring): a solution whose error on
the arm's lines is at most MATCH / 2 passes ik_all's log3 check; a larger one
(never seen on a well-built arm) sends the call to the numpy path
(FALLBACK), as a failed LAPACK call of the elimination does.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from robokin import kernel_cache  # noqa: F401 (the caches' stamps; before any @njit)
from robokin.ik.analytic._compiled_kernels import (
    INFO_OK,
    O_UHI,
    O_ULO,
    P_MATCH,
    _check_target,
    _distinct,
    _representative,
    _sort_by_distance,
    solve_closed_form,
)
from robokin.ik.analytic._general6r_kernels import (
    _polish_row,
    _pose_error,
    decoupled_skew,
    finish_pose,
    general_candidates,
)

# F of nearby_candidates
N_VERIFY, N_COVERED, N_STEPS, N_DAMP, N_DONE, N_GENERAL = 0, 1, 2, 3, 4, 5
N_SIZE = 6
TWO_PI = 2.0 * math.pi


@numba.njit(cache=True)
def _stable_order(key, order):
    """order[:] = the indices of key sorted ascending, ties in index order (argsort stable)."""
    n = len(key)
    for i in range(n):
        order[i] = i
    for i in range(1, n):
        j = i
        while j > 0 and key[order[j - 1]] > key[order[j]]:
            order[j - 1], order[j] = order[j], order[j - 1]
            j -= 1


@numba.njit(cache=True, nogil=True)
def nearby_candidates(Ts, Qi, oki, Qr, real, err_r, reverse, W, Pp, M, F, Q, ok, err):
    """Nearby._candidates from the two candidate sets, target by target (see the module).

    Args:
        Ts: (N, 4, 4) targets.
        Qi: (N, S, 6) the idealised arm's candidates [rad].
        oki: (N, S) their flags.
        Qr: (N, R, 6) the general 6R elimination's polished roots (GeneralSixR's
            compiled_roots; of the arm read backwards, q in reversed order, when
            ``reverse``).
        real: (N, R) whether each root was tried as real.
        err_r: (N, R) its FK error [m, rad] (on the chain it was solved on).
        reverse: Whether the elimination ran on the arm read backwards (the
            roots' q is then reversed and its FK error taken on this arm).
        W: (6, 3) the arm's axis directions.
        Pp: (6, 3) a point on each axis [m].
        M: (4, 4) tool0 at q = 0.
        F: (N_SIZE,) tolerances and the elimination's width G (16).
        Q: (N, G + S, 6) out: the candidates, valid first, the most accurate first.
        ok: (N, G + S) out: their flags.
        err: (N, G + S) out: their FK error [m, rad] (inf where not valid).
    """
    N, S = oki.shape
    R = real.shape[1]
    G = int(F[N_GENERAL])
    prismatic = np.zeros(6, dtype=np.bool_)
    steps = int(F[N_STEPS])
    key = np.empty(R)
    order_r = np.empty(R, dtype=np.int64)
    both = np.empty(G + S)
    order = np.empty(G + S, dtype=np.int64)
    Qc = np.empty((G + S, 6))
    okc = np.empty(G + S, dtype=np.bool_)
    ec = np.empty(G + S)
    for t in range(N):
        T = Ts[t]
        # the elimination's roots: the G most accurate first (general6r.compact)
        for j in range(R):
            key[j] = err_r[t, j] if real[t, j] else np.inf
        _stable_order(key, order_r)
        for j in range(G):
            r = order_r[j]
            okc[j] = real[t, r]
            for k in range(6):
                Qc[j, k] = Qr[t, r, 5 - k] if reverse else Qr[t, r, k]
            if not okc[j]:
                ec[j] = np.inf
            elif reverse:  # the error on this arm, as the numpy path's FK check
                ec[j] = _pose_error(W, Pp, M, prismatic, Qc[j], T)
            else:
                ec[j] = err_r[t, r]
        # the idealised candidates: dropped next to a root found, else polished to the end
        for s in range(S):
            m = G + s
            good = oki[t, s]
            for k in range(6):
                Qc[m, k] = Qi[t, s, k]
                if not math.isfinite(Qi[t, s, k]):
                    good = False
            if good:
                for j in range(G):
                    if not ec[j] <= F[N_VERIFY]:
                        continue
                    far = 0.0
                    for k in range(6):
                        d = (Qc[m, k] - Qc[j, k] + math.pi) % TWO_PI - math.pi
                        far = max(far, abs(d))
                    if far < F[N_COVERED]:
                        good = False
                        break
            okc[m] = good
            ec[m] = np.inf
            if good:
                _polish_row(W, Pp, M, prismatic, True, Qc[m], T, steps, F[N_DAMP], F[N_DONE])
                ec[m] = _pose_error(W, Pp, M, prismatic, Qc[m], T)
        # every candidate: the valid first, the most accurate first (general6r.compact)
        for m in range(G + S):
            both[m] = ec[m] if okc[m] else np.inf
        _stable_order(both, order)
        for m in range(G + S):
            b = order[m]
            Q[t, m] = Qc[b]
            ok[t, m] = okc[b]
            err[t, m] = ec[b]


#: nearby_one's answer when the numpy path must answer (see the module)
FALLBACK = -100


@numba.njit(cache=True)
def nearby_one(T, q0, full, C, closed, ideal, skew, general, reverse, arm, finish, work, R):
    """ik_all of one target T (4, 4): the count of R[:count], or < 0 (see below).

    Args:
        T: (4, 4) target, C order.
        q0: (6,) the configuration to sort by (``full`` 2), else unused.
        full: 1, or 2: copies nearest q0 and sorted by distance to it.
        C: (F, flags) in the closed forms' layout (``_compiled_kernels``): the
            target check's and ik_all's tolerances, the robot's limits (O_RLO,
            O_RHI: unbounded revolute joints as [-pi, pi]; O_ULO, O_UHI: as
            given) and its revolute joints (I_REV).
        closed: Whether the idealised candidates come from ``ideal``, else ``skew``.
        ideal: ``solve_closed_form``'s F, flags, q0, scratch, R, info (the
            idealised arm's closed form).
        skew: ``decoupled_skew``'s S, W, Pp, M, lower, upper.
        general: GeneralSixR's packed arrays (general_candidates).
        reverse: The elimination runs on the arm read backwards (target T^-1).
        arm: (W, Pp, M, F) of nearby_candidates.
        finish: finish_pose's arrays after Ts (W, Pp, M, kinds, limits, F).
        work: (Qi, oki, Qr, real, err_r, status, Q, ok, err, keep): the batch
            kernels' arrays for N = 1 and keep (width,) int64 scratch.
        R: (width, 6) out: the solutions R[:count].

    Returns:
        count; -status (1-4) when T fails a check of check_targets; FALLBACK
        when the numpy path must answer.
    """
    F, flags = C
    status = _check_target(T, F)
    if status != 0:
        return -status
    Qi, oki, Qr, real, err_r, lapack, Q, ok, err, keep = work
    Ts = T.reshape((1, 4, 4))
    if closed:
        Fi, flagsi, q0i, Si, Ri, info = ideal
        solve_closed_form(Ts, Fi, flagsi, q0i, 0, Si, Qi, Ri, info)
        for s in range(oki.shape[1]):
            oki[0, s] = info[0, INFO_OK + s] != 0
    else:
        decoupled_skew(Ts, skew[0], skew[1], skew[2], skew[3], skew[4], skew[5], Qi, oki)
    Tg = np.ascontiguousarray(np.linalg.inv(T)).reshape((1, 4, 4)) if reverse else Ts
    general_candidates(Tg, *general, Qr, real, err_r, lapack)
    if lapack[0] != 0:
        return FALLBACK
    nearby_candidates(Ts, Qi, oki, Qr, real, err_r, reverse, *arm, Q, ok, err)
    finish_pose(Q, ok, Ts, *finish)
    return _distinct_checked(T, F, flags, q0, full == 2, Q[0], ok[0], finish, keep, R)


@numba.njit(cache=True)
def _distinct_checked(T, F, flags, q0, near, Q, ok, finish, keep, R):
    """ik_all after solve_batch on one target's Q (width, 6), ok: R[:count] and count."""
    n = _distinct(F, flags, Q, ok, keep)  # distinct modulo 2 pi: the first of each group
    W, Pp, M, kinds = finish[0], finish[1], finish[2], finish[3]
    count = 0
    for m in range(n):
        j = keep[m]
        if _pose_error(W, Pp, M, kinds, Q[j], T) > 0.5 * F[P_MATCH]:
            return FALLBACK  # the bound does not decide: ik_all's own check
        inside = True
        for k in range(6):
            if Q[j, k] < F[O_ULO + k] - 1e-12 or Q[j, k] > F[O_UHI + k] + 1e-12:
                inside = False
        if inside:
            _representative(F, flags, Q, j, q0, near, R, count)
            count += 1
    if near:  # keep (its slots read already) is the sort's int scratch
        _sort_by_distance(R, count, q0, np.empty(count), keep)
    return count
