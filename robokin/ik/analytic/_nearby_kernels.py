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
"""

from __future__ import annotations

import math

import numba
import numpy as np

from robokin import kernel_cache  # noqa: F401 (the caches' stamps; before any @njit)
from robokin.ik.analytic._general6r_kernels import _polish_row, _pose_error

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
