"""Levenberg-Marquardt on the task error, vectorised over targets (the numpy engine).

Per target, from its seed q (inside the limits):

1. e = task rows of [p - p*; log3(R R*^T)], J = the same rows of the
   LOCAL_WORLD_ALIGNED Jacobian, E = |e|^2.
2. dq = -J^T (J J^T + lambda I)^-1 e (the damped least-squares step, m x m),
   where the columns of joints that sit on a limit and whose step points
   outward are removed (re-solved, up to 3 passes: an active set), scaled
   down to |dq|_inf <= MAX_STEP, then q' = clip(q + dq, lower, upper): every
   iterate is inside the limits. A revolute joint whose limits span a full
   turn (q +- 2 pi still inside them: the same pose) is not held on its limit
   but wrapped to the other side, so it keeps moving the way the step points.
3. E(q') < E(q): accept, lambda *= LAMBDA_DOWN; else reject, lambda *= LAMBDA_UP.
4. Solved when the position rows' norm <= tol_position and the orientation
   rows' norm <= tol_orientation. Stuck (E not below STALL_RATIO of its value
   STALL_WINDOW iterations earlier: a local minimum, often against a limit;
   or lambda > LAMBDA_MAX, or max_iterations in this attempt): restart, at most
   ``restarts`` times, from the nearest (position-weighted task error) of
   CANDIDATES random q inside the limits (:mod:`robokin.ik.restarts`; restart
   a draws (a - 1) CANDIDATES + 1 ... a CANDIDATES); then report the best q
   found and its errors. An attempt still converging (E fell below PROGRESS
   of its value max_iterations iterations ago: the slow, linear convergence
   next to a singularity) gets up to MAX_WINDOWS more windows.

The numba engine (:mod:`robokin.ik._lm_numba`) is the same algorithm compiled,
one target per loop iteration; this module is its reference.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robokin.ik import restarts as _restarts
from robokin.ik.target import error_norms
from robokin.kinematics.task import task_error_from_poses

LAMBDA_INIT = 1.0  # a cautious first step: fewer starts run into a joint limit
LAMBDA_DOWN = 0.25
LAMBDA_UP = 8.0
LAMBDA_MIN = 1e-12
LAMBDA_MAX = 1e8
MAX_STEP = 1.0  # [rad or m] largest joint change per iteration (inf-norm)
#: An attempt that cut E below PROGRESS times its value max_iterations ago goes on
#: (a slow, linear convergence near a singularity), up to MAX_WINDOWS more times.
PROGRESS = 0.9
MAX_WINDOWS = 40
#: An attempt whose E did not fall below STALL_RATIO times its value STALL_WINDOW
#: iterations earlier is stuck (a local minimum, often against a limit): restart.
STALL_WINDOW = 6
STALL_RATIO = 0.999
#: A restart starts from the nearest of CANDIDATES random draws, by
#: |e_position|^2 + CANDIDATE_WEIGHT |e_orientation|^2 [m^2, with 1 rad ~ sqrt(w) m].
CANDIDATES = 8
CANDIDATE_WEIGHT = 0.1


@dataclass(frozen=True)
class Options:
    """Solver settings.

    Attributes:
        tol_position: Position tolerance [m] on the task's position rows (norm).
        tol_orientation: Orientation tolerance [rad] on its angular rows (norm).
        max_iterations: Iterations per attempt before a restart.
        restarts: Random restarts after the seed's attempt fails.
        seed: Seed of the restart draws.

    """

    tol_position: float = 1e-6
    tol_orientation: float = 1e-6
    max_iterations: int = 30
    restarts: int = 100
    seed: int = 0


@dataclass
class Raw:
    """Per-target arrays of a solve (before wrapping into the result objects)."""

    q: np.ndarray
    position_error: np.ndarray
    orientation_error: np.ndarray
    iterations: np.ndarray
    success: np.ndarray


def _errors(evaluate, Q, Ts, mask):
    T, J = evaluate(Q)
    e = task_error_from_poses(T, Ts) * mask
    E = np.einsum("ni,ni->n", e, e)
    E[~np.isfinite(E)] = np.inf
    return e, J, E


def damped_step(J, e, lam, free):
    """Dq = -J_f^T (J_f J_f^T + lam I)^-1 e for J (M, m, nq), e (M, m); J_f = J * free."""
    Jf = J * free[:, None, :]
    A = Jf @ np.swapaxes(Jf, 1, 2) + lam[:, None, None] * np.eye(J.shape[1])
    with np.errstate(invalid="ignore"):
        y = np.linalg.solve(A, e[:, :, None])
    dq = -(np.swapaxes(Jf, 1, 2) @ y)[:, :, 0]
    dq[~np.isfinite(dq)] = 0.0
    return dq


def step(J, e, lam, q, lower, upper, period):
    """(dq, q): the damped step with the joints that sit on a limit and push outward held still.

    Such a joint whose ``period`` (2 pi for a revolute joint, 0 for a prismatic
    one) fits inside its limits is wrapped to the other side instead (the same
    pose), in the returned copy of q.
    """
    q = q.copy()
    free = np.ones(q.shape)
    for _ in range(3):
        dq = damped_step(J, e, lam, free)
        low = (free > 0) & (q <= lower) & (dq < 0)
        high = (free > 0) & (q >= upper) & (dq > 0)
        up = low & (period > 0) & (q + period <= upper)
        down = high & (period > 0) & (q - period >= lower)
        q = np.where(up, q + period, np.where(down, q - period, q))
        blocked = (low & ~up) | (high & ~down)
        if not blocked.any():
            break
        free[blocked] = 0.0
    return dq, q


def _nearest_draw(evaluate, Ts, mask, seed, index, attempt, lower, upper):
    """(q, e, J, E) of the restart: the nearest of CANDIDATES draws (the first on a tie)."""
    for c in range(CANDIDATES):
        draw = (attempt - 1) * CANDIDATES + c + 1
        qc = _restarts.restart_q(seed, index, draw, lower, upper)
        ec, Jc, Ec = _errors(evaluate, qc, Ts, mask)
        pe, oe = error_norms(ec, mask)
        score = pe**2 + CANDIDATE_WEIGHT * oe**2
        if c == 0:
            q, e, J, E, best = qc, ec, Jc, Ec, score
            continue
        take = score < best
        q[take], e[take], J[take], E[take], best[take] = (
            qc[take],
            ec[take],
            Jc[take],
            Ec[take],
            score[take],
        )
    return q, e, J, E


def solve(evaluate, Ts, seeds, lower, upper, mask, opts: Options, period=None) -> Raw:
    """Solve every target Ts (N, 4, 4) from seeds (N, nq) inside [lower, upper].

    ``period`` (nq,): 2 pi for the revolute joints that may wrap at a limit, 0
    otherwise (None: no joint wraps).
    """
    N, n = seeds.shape
    period = np.zeros(n) if period is None else np.asarray(period, dtype=float)
    rows = np.flatnonzero(mask)
    index = _restarts.target_keys(Ts)
    q = np.clip(seeds, lower, upper).astype(float)
    e, J, E = _errors(evaluate, q, Ts, mask)
    lam = np.full(N, LAMBDA_INIT)
    attempt = np.zeros(N, dtype=np.int64)
    it_attempt = np.zeros(N, dtype=np.int64)
    iterations = np.zeros(N, dtype=np.int64)
    best_q, best_E = q.copy(), E.copy()
    E_mark, windows = E.copy(), np.zeros(N, dtype=np.int64)
    hist, k_att = np.empty((N, STALL_WINDOW)), np.zeros(N, dtype=np.int64)
    hist[:, 0] = E

    def converged(err):
        pe, oe = error_norms(err, mask)
        return (pe <= opts.tol_position) & (oe <= opts.tol_orientation)

    done = converged(e)
    success = done.copy()
    while not done.all():
        a = np.flatnonzero(~done)
        dq, q[a] = step(J[a][:, rows, :], e[a][:, rows], lam[a], q[a], lower, upper, period)
        big = np.abs(dq).max(axis=1)
        dq *= np.minimum(1.0, MAX_STEP / np.maximum(big, 1e-300))[:, None]
        qt = np.clip(q[a] + dq, lower, upper)
        et, Jt, Et = _errors(evaluate, qt, Ts[a], mask)
        iterations[a] += 1
        it_attempt[a] += 1
        acc = Et < E[a]
        ia = a[acc]
        q[ia], e[ia], J[ia], E[ia] = qt[acc], et[acc], Jt[acc], Et[acc]
        lam[ia] = np.maximum(lam[ia] * LAMBDA_DOWN, LAMBDA_MIN)
        lam[a[~acc]] *= LAMBDA_UP
        better = a[E[a] < best_E[a]]
        best_q[better], best_E[better] = q[better], E[better]
        k_att[a] += 1
        slot = k_att[a] % STALL_WINDOW
        stalled = np.zeros(N, dtype=bool)
        stalled[a] = (k_att[a] >= STALL_WINDOW) & (E[a] > STALL_RATIO * hist[a, slot])
        hist[a, slot] = E[a]
        solved = ia[converged(et[acc])]
        done[solved] = success[solved] = True
        going = a[
            ~done[a]
            & (it_attempt[a] >= opts.max_iterations)
            & (lam[a] <= LAMBDA_MAX)
            & (E[a] < PROGRESS * E_mark[a])
            & (windows[a] < MAX_WINDOWS)
        ]
        windows[going] += 1
        it_attempt[going] = 0
        E_mark[going] = E[going]
        stuck = a[
            ~done[a] & (stalled[a] | (lam[a] > LAMBDA_MAX) | (it_attempt[a] >= opts.max_iterations))
        ]
        attempt[stuck] += 1
        windows[stuck] = 0
        give_up = stuck[attempt[stuck] > opts.restarts]
        done[give_up] = True
        again = stuck[attempt[stuck] <= opts.restarts]
        if again.size:
            q[again], e[again], J[again], E[again] = _nearest_draw(
                evaluate, Ts[again], mask, opts.seed, index[again], attempt[again], lower, upper
            )
            lam[again] = LAMBDA_INIT
            it_attempt[again] = 0
            E_mark[again] = E[again]
            k_att[again] = 0
            hist[again, 0] = E[again]
            better = again[E[again] < best_E[again]]
            best_q[better], best_E[better] = q[better], E[better]
            fresh = again[converged(e[again])]
            done[fresh] = success[fresh] = True
    q = np.where(success[:, None], q, best_q)
    e_final, _, _ = _errors(evaluate, q, Ts, mask)
    pe, oe = error_norms(e_final, mask)
    return Raw(q, pe, oe, iterations, success)
