"""Newton polishing of closed-form candidates that are near, not at, a solution.

Near a singularity a closed form loses digits: at a UR's q5 = 1e-7, q6 comes
from a vector 1e-7 long, and the candidate misses the target by more than
the check's 1e-9. A few Gauss-Newton steps on the arm's own axis lines (the
geometric Jacobian: column i is (w_i x (x - p_i), w_i) for a revolute joint,
(w_i, 0) for a prismatic one, at q) bring such a candidate onto the
solution next to it; the base class then checks it as any other. Only the
``pose`` and ``position`` tasks are polished (square or full-rank systems).
"""

from __future__ import annotations

import numpy as np

from robokin.ik.analytic.chain import AxisLines, rotate

STEPS = 4
DAMPING = 1e-12
DONE_TOL = 1e-14  # [m] / [rad]: a row this close stops


def moved_axes(chain: AxisLines, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(points (..., n, 3), directions (..., n, 3)) of the joint axes at Q (..., n) [m]."""
    lead = Q.shape[:-1]
    P = np.broadcast_to(chain.p, lead + chain.p.shape).copy()
    W = np.broadcast_to(chain.w, lead + chain.w.shape).copy()
    for i in range(1, chain.n):
        for k in range(i - 1, -1, -1):
            P[..., i, :] = chain.move(k, Q[..., k], P[..., i, :])
            if not chain.prismatic[k]:
                c, s = np.cos(Q[..., k]), np.sin(Q[..., k])
                W[..., i, :] = rotate(chain.w[k], W[..., i, :], c, s)
    return P, W


def polish(
    chain: AxisLines, task: str, Q: np.ndarray, Ts: np.ndarray, steps: int = STEPS
) -> np.ndarray:
    """Q (K, n) after Gauss-Newton steps towards the targets Ts (K, 4, 4) on ``task``."""
    prismatic = np.array(chain.prismatic, dtype=bool)
    Q = Q.copy()
    active = np.arange(len(Q))
    for _ in range(steps):
        q, Tt = Q[active], Ts[active]
        T = chain.fk(q)
        x = T[:, :3, 3]
        dp = Tt[:, :3, 3] - x
        if task == "position":
            e = dp
        else:
            E = Tt[:, :3, :3] @ np.swapaxes(T[:, :3, :3], 1, 2)  # R_t R^T, near I
            dw = 0.5 * np.stack(
                [E[:, 2, 1] - E[:, 1, 2], E[:, 0, 2] - E[:, 2, 0], E[:, 1, 0] - E[:, 0, 1]],
                axis=-1,
            )
            e = np.concatenate([dp, dw], axis=-1)
        going = np.abs(e).max(axis=-1) > DONE_TOL  # converged rows stop here
        if not np.any(going):
            break
        active, q, e, x = active[going], q[going], e[going], x[going]
        P, W = moved_axes(chain, q)
        lin = np.where(prismatic[:, None], W, np.cross(W, x[:, None, :] - P))
        if task == "position":
            J = np.swapaxes(lin, 1, 2)
        else:
            ang = np.where(prismatic[:, None], 0.0, W)
            J = np.swapaxes(np.concatenate([lin, ang], axis=-1), 1, 2)
        JT = np.swapaxes(J, 1, 2)
        A = JT @ J + DAMPING * np.eye(chain.n)
        Q[active] = q + np.linalg.solve(A, (JT @ e[..., None]))[..., 0]
    return Q
