"""Vectorised loop closure: :class:`LoopClosure.solve` for many configurations at once.

:func:`solve_batch` runs the per-configuration algorithm of
:meth:`robokin.kinematics.closed_chain.LoopClosure.solve` (continuation from the
reference configuration along the straight segment of the active joints, a
tangent predictor and a Gauss-Newton corrector per step, the same adaptive step
halving and doubling, the same tolerances) on stacks of configurations: every
configuration keeps its own path parameter t and step h, and each round
advances all unfinished configurations by one continuation step. The closure
error and its Jacobian over every joint come from :class:`TreeBatch`, a numpy
forward-kinematics pass over the whole spanning tree (joint placements, world
joint axes and origins, analytic ``LOCAL_WORLD_ALIGNED`` linear Jacobians of
the loop frames). The small least-squares problems are solved with one stacked
SVD per iteration, with the same singular-value cut-off as the per-row solver.

Configurations whose batched path fails (the step shrinks below MIN_STEP, or
too many rounds) are returned as "not done"; the caller solves them with the
per-row solver, so its fallbacks and errors (``ConvergenceError`` naming the
loop and residual) are unchanged.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

#: Continuation rounds before the remaining configurations are left to the per-row solver.
MAX_ROUNDS = 200
#: Line-search halvings per Newton iteration (as the per-row solver).
LINE_SEARCH = 30
#: Condition number below which a least-squares step uses the normal equations.
WELL_CONDITIONED = 1e3


class TreeBatch:
    """Forward kinematics of a Pinocchio tree of one-coordinate joints, vectorised.

    Args:
        model: A Pinocchio model whose joints are all revolute or prismatic
            (one coordinate, q index = v index).

    Raises:
        ValueError: A joint is not a one-coordinate revolute or prismatic joint.

    """

    def __init__(self, model: pin.Model):
        self.model = model
        data = model.createData()
        pin.forwardKinematics(model, data, pin.neutral(model))
        n = model.njoints
        self.parent = np.array(model.parents, dtype=int)
        self.R = np.zeros((n, 3, 3))
        self.p = np.zeros((n, 3))
        self.axis = np.zeros((n, 3))
        self.revolute = np.zeros(n, dtype=bool)
        self.col = np.zeros(n, dtype=int)
        for j in range(1, n):
            if model.nqs[j] != 1 or model.nvs[j] != 1 or model.idx_qs[j] != model.idx_vs[j]:
                raise ValueError(f"joint {model.names[j]!r} is not a one-coordinate joint")
            M = model.jointPlacements[j]
            self.R[j], self.p[j] = M.rotation, M.translation
            S = np.asarray(data.joints[j].S).reshape(6)
            v, w = S[:3], S[3:]
            if np.linalg.norm(w) > 0.5 and np.linalg.norm(v) < 1e-12:
                self.axis[j], self.revolute[j] = w / np.linalg.norm(w), True
            elif np.linalg.norm(w) < 1e-12 and np.linalg.norm(v) > 0.5:
                self.axis[j] = v / np.linalg.norm(v)
            else:
                raise ValueError(f"joint {model.names[j]!r} is neither revolute nor prismatic")
            self.col[j] = model.idx_qs[j]
        # revolute joints about +x, +y, +z: the columns (a, b) that R Rx/Ry/Rz(q) mixes
        self.planes = {}
        for j in np.flatnonzero(self.revolute):
            for e, pair in ((0, (1, 2)), (1, (2, 0)), (2, (0, 1))):
                if self.axis[j, e] == 1.0:
                    self.planes[int(j)] = pair
        self.support = {}  # joint id -> joints from the root to it (inclusive)
        for j in range(1, n):
            path, k = [], j
            while k > 0:
                path.append(k)
                k = int(self.parent[k])
            self.support[j] = path[::-1]

    def joints(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World rotations (njoints, N, 3, 3) and origins (njoints, N, 3) of the joints.

        Args:
            Q: Full Pinocchio configurations (N, nq) [rad or m].

        """
        N = len(Q)
        n = self.model.njoints
        R = np.empty((n, N, 3, 3))
        o = np.empty((n, N, 3))
        R[0] = np.eye(3)
        o[0] = 0.0
        for j in range(1, n):
            flat = R[self.parent[j]].reshape(3 * N, 3)
            o[j] = o[self.parent[j]] + (flat @ self.p[j]).reshape(N, 3)
            Rj = (flat @ self.R[j]).reshape(N, 3, 3)
            q = Q[:, self.col[j]]
            u = self.axis[j]
            if not self.revolute[j]:
                o[j] += (Rj.reshape(3 * N, 3) @ u).reshape(N, 3) * q[:, None]
            elif j in self.planes:  # about a coordinate axis: mix two columns
                a, b = self.planes[j]
                c, s = np.cos(q)[:, None], np.sin(q)[:, None]
                ca, cb = Rj[:, :, a].copy(), Rj[:, :, b]
                Rj[:, :, a] = c * ca + s * cb
                Rj[:, :, b] = c * cb - s * ca
            else:  # Rodrigues
                c, s = np.cos(q)[:, None, None], np.sin(q)[:, None, None]
                K = np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])
                Rj = Rj @ (np.eye(3) + s * K + (1.0 - c) * (K @ K))
            R[j] = Rj
        return R, o

    def closure(
        self, Q: np.ndarray, frames: list[tuple[int, int]]
    ) -> tuple[np.ndarray, np.ndarray]:
        """Closure errors (N, 3 L) [m] and their Jacobians (N, 3 L, nv) over every joint.

        Args:
            Q: Full configurations (N, nq).
            frames: (frame_a, frame_b) Pinocchio frame ids per loop.

        Returns:
            e = p_a - p_b per loop, and de/dq: the linear rows of the
            ``LOCAL_WORLD_ALIGNED`` frame Jacobians of a minus those of b.

        """
        R, o = self.joints(Q)
        N = len(Q)
        L = len(frames)
        e = np.empty((N, 3 * L))
        J = np.zeros((N, 3 * L, self.model.nv))
        z = {}  # world joint axes, by joint
        for k, pair in enumerate(frames):
            rows = slice(3 * k, 3 * k + 3)
            for sign, fid in zip((1.0, -1.0), pair):  # noqa: B905
                frame = self.model.frames[fid]
                j = frame.parentJoint
                offset = np.asarray(frame.placement.translation)
                point = o[j] + (R[j].reshape(3 * N, 3) @ offset).reshape(N, 3)
                if sign > 0:
                    e[:, rows] = point
                else:
                    e[:, rows] -= point
                for i in self.support.get(j, []):
                    if i not in z:
                        z[i] = (R[i].reshape(3 * N, 3) @ self.axis[i]).reshape(N, 3)
                    zi = z[i]
                    if self.revolute[i]:
                        r = point - o[i]
                        column = np.empty((N, 3))
                        column[:, 0] = zi[:, 1] * r[:, 2] - zi[:, 2] * r[:, 1]
                        column[:, 1] = zi[:, 2] * r[:, 0] - zi[:, 0] * r[:, 2]
                        column[:, 2] = zi[:, 0] * r[:, 1] - zi[:, 1] * r[:, 0]
                    else:
                        column = zi
                    J[:, rows, self.col[i]] += sign * column
        return e, J


def _pinv_svd(A: np.ndarray, b: np.ndarray, rcond: float) -> np.ndarray:
    U, S, Vt = np.linalg.svd(A, full_matrices=False)
    keep = S > rcond * S[:, :1]
    Ub = np.einsum("nmr,nm->nr", U, b)
    y = np.where(keep, Ub / np.where(keep, S, 1.0), 0.0)
    return np.einsum("nrk,nr->nk", Vt, y)


def pinv_solve(A: np.ndarray, b: np.ndarray, rcond: float) -> np.ndarray:
    """Minimum-norm least-squares x = pinv(A) b for stacks A (N, m, n), b (N, m).

    Singular values at or below ``rcond`` times the largest are dropped (as
    ``np.linalg.lstsq``); an all-zero A gives x = 0. Well-conditioned rows
    (condition number below WELL_CONDITIONED, so no singular value is dropped)
    are solved from the normal equations with a stacked symmetric
    eigendecomposition, several times quicker than a stacked SVD; the others
    with the SVD.
    """
    N, _, n = A.shape
    if N == 0 or n == 0:
        return np.zeros((N, n))
    M = np.einsum("nki,nkj->nij", A, A)
    g = np.einsum("nki,nk->ni", A, b)
    lam, V = np.linalg.eigh(M)  # ascending; lam = singular values squared
    good = lam[:, 0] > lam[:, -1] / WELL_CONDITIONED**2
    x = np.empty((N, n))
    y = np.einsum("nki,nk->ni", V[good], g[good]) / lam[good]
    x[good] = np.einsum("nik,nk->ni", V[good], y)
    if not good.all():
        x[~good] = _pinv_svd(A[~good], b[~good], rcond)
    return x


class BatchSolver:
    """Stacked Gauss-Newton and continuation for a :class:`LoopClosure`.

    Args:
        closure: The per-row solver whose algorithm and constants are used.

    Raises:
        ValueError: The model has a joint the vectorised tree cannot evaluate.

    """

    def __init__(self, closure):
        from robokin.kinematics import closed_chain as cc

        self.cc = cc
        self.closure = closure
        self.tree = TreeBatch(closure.model)
        self.frames = list(closure.frame_ids)

    def residual_and_jacobian(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Closure errors (N, 3 L) and Jacobians (N, 3 L, nv) at full configurations Q."""
        return self.tree.closure(Q, self.frames)

    def newton(self, Q: np.ndarray, max_iter: int):
        """:meth:`LoopClosure.newton` on every row of Q (N, nq), vectorised.

        Returns:
            (Q, residual norms (N,), iterations (N,), Jacobians (N, 3 L, nv)).

        """
        cc, p = self.cc, self.closure.passive_idx
        Q = np.array(Q, dtype=float)
        e, J = self.residual_and_jacobian(Q)
        norm = np.linalg.norm(e, axis=1)
        floor = 1e-14 * self.closure.length_scale
        iterations = np.full(len(Q), max_iter, dtype=int)
        running = np.ones(len(Q), dtype=bool)
        for it in range(max_iter):
            stop = running & (norm <= floor)
            iterations[stop], running[stop] = it, False
            idx = np.flatnonzero(running)
            if idx.size == 0:
                break
            dq = -pinv_solve(J[idx][:, :, p], e[idx], cc.RCOND)
            biggest = np.max(np.abs(dq), axis=1) if dq.shape[1] else np.zeros(idx.size)
            zero = biggest == 0.0
            iterations[idx[zero]], running[idx[zero]] = it, False
            idx, dq, biggest = idx[~zero], dq[~zero], biggest[~zero]
            big = biggest > cc.MAX_STEP
            dq[big] *= (cc.MAX_STEP / biggest[big])[:, None]
            t = np.ones(idx.size)
            pending = np.arange(idx.size)
            for _ in range(LINE_SEARCH):
                if pending.size == 0:
                    break
                rows = idx[pending]
                trial = Q[rows].copy()
                trial[:, p] += t[pending, None] * dq[pending]
                e_t, J_t = self.residual_and_jacobian(trial)
                n_t = np.linalg.norm(e_t, axis=1)
                better = n_t < norm[rows]
                good = rows[better]
                Q[good], e[good], J[good], norm[good] = (
                    trial[better],
                    e_t[better],
                    J_t[better],
                    n_t[better],
                )
                t[pending[~better]] *= 0.5
                pending = pending[~better]
            # no descent left: a minimum of |e| (closed, or the loop cannot close)
            rows = idx[pending]
            iterations[rows], running[rows] = it, False
        return Q, norm, iterations, J

    def solve(self, Qa: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Full configurations for active rows Qa (N, n_active), from the reference.

        Returns:
            (Q_full (N, nq), done (N,) bool). Rows with done False were not
            solved (the batched path failed): solve them with the per-row
            solver. Passive revolute joints of solved rows are wrapped to (-pi, pi].

        Raises:
            ConvergenceError: The loop cannot close at the reference configuration.

        """
        cc, closure = self.cc, self.closure
        a, p = closure.active_idx, closure.passive_idx
        N = len(Qa)
        start = closure.reference()
        q_start, _, _, J_start = closure.newton(start, max_iter=3)  # as solve()
        q0 = q_start[a].copy()
        Q = np.tile(q_start, (N, 1))
        J = np.tile(J_start, (N, 1, 1))
        delta = Qa - q0
        scale = np.max(np.abs(delta) / closure.active_step, axis=1, initial=0.0)
        h = np.minimum(1.0, 1.0 / np.maximum(scale, 1e-300))
        span = np.max(np.abs(delta), axis=1, initial=0.0)
        t = np.zeros(N)
        failed = np.zeros(N, dtype=bool)
        for _ in range(MAX_ROUNDS):
            idx = np.flatnonzero((t < 1.0) & ~failed)
            if idx.size == 0:
                break
            h[idx] = np.minimum(h[idx], 1.0 - t[idx])
            step = delta[idx] * h[idx, None]
            trial = Q[idx].copy()
            Jc = J[idx]
            trial[:, p] -= pinv_solve(
                Jc[:, :, p], np.einsum("nij,nj->ni", Jc[:, :, a], step), cc.RCOND
            )
            predicted = trial[:, p].copy()
            trial[:, a] = q0 + delta[idx] * (t[idx] + h[idx])[:, None]
            trial, norm, iterations, J_trial = self.newton(trial, cc.MAX_CORRECTOR)
            correction = np.max(np.abs(trial[:, p] - predicted), axis=1, initial=0.0)
            ok = (norm <= cc.TOL) & (correction <= cc.MAX_CORRECTION)
            acc, rej = idx[ok], idx[~ok]
            Q[acc], J[acc] = trial[ok], J_trial[ok]
            t[acc] += h[acc]
            h[acc[iterations[ok] <= 3]] *= 2.0
            h[rej] *= 0.5
            failed[rej[h[rej] * span[rej] < cc.MIN_STEP]] = True
        done = (t >= 1.0) & ~failed
        Q[:, a] = Qa
        if closure.passive_revolute.any():
            idx = p[closure.passive_revolute]
            Q[:, idx] = np.mod(Q[:, idx] + np.pi, 2 * np.pi) - np.pi
        return Q, done
