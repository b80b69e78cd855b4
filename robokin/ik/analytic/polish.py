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

from robokin import jit
from robokin.ik.analytic.chain import AxisLines

STEPS = 4
DAMPING = 1e-12
DONE_TOL = 1e-14  # [m] / [rad]: a row this close stops
#: the compiled steps (:mod:`robokin.ik.analytic._general6r_kernels`) run when numba's
#: cache of them is warm, or for at least this many rows (compiled first)
COLD_MIN = 200_000


def moved_axes(chain: AxisLines, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(points (..., n, 3), directions (..., n, 3)) of the joint axes at Q (..., n) [m]."""
    lead = Q.shape[:-1]
    Q = Q.reshape(-1, chain.n)
    if jit.use_numba(len(Q), 1, COLD_MIN, jit.GENERAL_6R_KERNELS, "axes_rows"):
        from robokin.ik.analytic._general6r_kernels import axes_rows

        P, W = np.empty(Q.shape + (3,)), np.empty(Q.shape + (3,))
        axes_rows(*_packed(chain), np.array(Q, dtype=float, order="C"), P, W)
    else:
        _, P, W = fk_and_axes(chain, Q)
    return P.reshape(lead + P.shape[1:]), W.reshape(lead + W.shape[1:])


def _packed(chain: AxisLines) -> tuple:
    """(w, p, M, prismatic) as the kernels take them (C order, float64 / bool)."""
    return chain.kernel_arrays


def pose_errors(chain: AxisLines, Q: np.ndarray, Ts: np.ndarray) -> np.ndarray | None:
    """The ``pose`` task error (K,) [m, rad] of FK(Q) (K, n) against Ts (K, 4, 4), compiled.

    As ``AnalyticSolver.task_error(chain.fk(Q), Ts)``; None when numba's cache
    of the kernel is not warm (the caller computes it in numpy).
    """
    if not jit.use_numba(max(len(Q), 1), 1, COLD_MIN, jit.GENERAL_6R_KERNELS, "pose_errors"):
        return None
    from robokin.ik.analytic._general6r_kernels import pose_errors as kernel

    out = np.empty(len(Q))
    kernel(*_packed(chain), np.array(Q, dtype=float, order="C"), np.array(Ts, order="C"), out)
    return out


def fk_and_axes(chain: AxisLines, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(T (K, 4, 4) of tool0, axis points (K, n, 3), axis directions (K, n, 3)) at Q (K, n).

    One pass along the chain: G_i = e_1 ... e_i as (R, t); axis i at q is
    (G_(i-1) p_i, R_(i-1) w_i), and T = G_n M.
    """
    K, n = Q.shape
    R = np.broadcast_to(np.eye(3), (K, 3, 3))
    t = np.zeros((K, 3))
    P, W = np.empty((K, n, 3)), np.empty((K, n, 3))
    for i in range(n):
        w, p = chain.w[i], chain.p[i]
        P[:, i] = R @ p + t
        W[:, i] = R @ w
        if chain.prismatic[i]:
            t = t + Q[:, i, None] * W[:, i]
            continue
        S = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
        c, s = np.cos(Q[:, i])[:, None, None], np.sin(Q[:, i])[:, None, None]
        E = np.eye(3) + s * S + (1.0 - c) * (S @ S)  # Rodrigues
        RE = R @ E
        t = t + R @ p - RE @ p  # e_i x = E (x - p) + p
        R = RE
    T = np.zeros((K, 4, 4))
    T[:, :3, :3] = R @ chain.M[:3, :3]
    T[:, :3, 3] = R @ chain.M[:3, 3] + t
    T[:, 3, 3] = 1.0
    return T, P, W


def polish(
    chain: AxisLines, task: str, Q: np.ndarray, Ts: np.ndarray, steps: int = STEPS
) -> np.ndarray:
    """Q (K, n) after Gauss-Newton steps towards the targets Ts (K, 4, 4) on ``task``.

    The same steps compiled, row by row, when numba's cache of them is warm
    (:func:`robokin.jit.use_numba`).
    """
    if len(Q) == 0:
        return np.array(Q, dtype=float)
    prismatic = np.array(chain.prismatic, dtype=bool)
    if task in ("pose", "position") and jit.use_numba(
        len(Q), 1, COLD_MIN, jit.GENERAL_6R_KERNELS, "polish_rows"
    ):
        jit.announce(jit.GENERAL_6R_KERNELS, "polish_rows", "polishing kernel")
        from robokin.ik.analytic._general6r_kernels import polish_rows

        out = np.array(Q, dtype=float, order="C")
        W, P, M, _ = _packed(chain)
        Tc = np.array(Ts, dtype=float, order="C")
        polish_rows(W, P, M, prismatic, task == "pose", out, Tc, steps, DAMPING, DONE_TOL)
        return out
    Q = Q.copy()
    active = np.arange(len(Q))
    for _ in range(steps):
        q, Tt = Q[active], Ts[active]
        T, P, W = fk_and_axes(chain, q)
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
        active, e, x, P, W = active[going], e[going], x[going], P[going], W[going]
        q = q[going]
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
