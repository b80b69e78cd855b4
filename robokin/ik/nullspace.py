"""Secondary goal for redundant tasks: move solved targets toward a preferred q.

From a solution q (task within tolerance), repeat: z = q_pref - q; its
projection on the null space of the task Jacobian, N z = z - J^+ (J z); a
trial q' = clip(q + alpha N z); a Levenberg-Marquardt correction from q'
(without restarts) brings the task back within the tolerances. The trial is
kept only if it is solved and strictly closer to q_pref (then alpha doubles,
up to 1; else it halves). Stops when |N z| < NULL_TOL, alpha < ALPHA_MIN or
after MAX_STEPS. So the task never leaves its tolerance and |q - q_pref| only
decreases; for a non-redundant task N = 0 and nothing moves.
"""

from __future__ import annotations

import numpy as np

from robokin.ik.lm import Raw

MAX_STEPS = 40
ALPHA_MIN = 1.0 / 64.0
NULL_TOL = 1e-9  # [rad or m] null-space step norm below which q_pref is reached
RCOND = 1e-12  # damping of J J^T in the projection


def null_step(J: np.ndarray, z: np.ndarray) -> np.ndarray:
    """(M, nq) projections of z (M, nq) on the null spaces of J (M, m, nq)."""
    A = J @ np.swapaxes(J, 1, 2) + RCOND * np.eye(J.shape[1])
    y = np.linalg.solve(A, (J @ z[:, :, None]))
    return z - (np.swapaxes(J, 1, 2) @ y)[:, :, 0]


def refine_toward(raw: Raw, q_pref, Ts, mask, evaluate, correct, lower, upper) -> Raw:
    """Move the solved targets of ``raw`` toward ``q_pref`` (N, nq) in the task's null space.

    Args:
        raw: The primary solve.
        q_pref: Preferred configurations (N, nq), inside the limits.
        Ts: Targets (N, 4, 4).
        mask: (6,) task mask.
        evaluate: Q (M, nq) -> (T (M, 4, 4), J (M, 6, nq)).
        correct: (Ts (M, 4, 4), seeds (M, nq)) -> Raw, a solve without restarts.
        lower: Lower joint limits (nq,).
        upper: Upper joint limits (nq,).

    """
    rows = np.flatnonzero(mask)
    q = raw.q.copy()
    pe, oe, its = raw.position_error.copy(), raw.orientation_error.copy(), raw.iterations.copy()
    alpha = np.ones(len(q))
    live = raw.success.copy() & (len(rows) < q.shape[1])
    for _ in range(MAX_STEPS):
        idx = np.flatnonzero(live)
        if idx.size == 0:
            break
        _, J = evaluate(q[idx])
        step = null_step(J[:, rows, :], q_pref[idx] - q[idx])
        small = np.linalg.norm(step, axis=1) < NULL_TOL
        live[idx[small]] = False
        idx, step = idx[~small], step[~small]
        if idx.size == 0:
            break
        trial = np.clip(q[idx] + alpha[idx, None] * step, lower, upper)
        fixed = correct(Ts[idx], trial)
        closer = np.linalg.norm(fixed.q - q_pref[idx], axis=1) < np.linalg.norm(
            q[idx] - q_pref[idx], axis=1
        )
        keep = fixed.success & closer
        k = idx[keep]
        q[k], pe[k], oe[k] = (
            fixed.q[keep],
            fixed.position_error[keep],
            fixed.orientation_error[keep],
        )
        its[idx] += fixed.iterations
        alpha[k] = np.minimum(1.0, 2.0 * alpha[k])
        alpha[idx[~keep]] *= 0.5
        live[idx[~keep][alpha[idx[~keep]] < ALPHA_MIN]] = False
    return Raw(q, pe, oe, its, raw.success.copy())
