"""Closed kinematic chains: the loop-closure q-map (one algorithm, stacked over N configurations).

A closed chain (contract section 1: rows with ``parent``, ``passive`` and a
table ``loops`` list) is modelled as its spanning tree, the URDF robokin writes,
plus loop constraints: for every loop the origins of two frames coincide,

    e(q) = p_a(q) - p_b(q) = 0            (3 equations per loop, world frame)

Given the active joints q_a, the passive joints q_p are found by Gauss-Newton
on e over q_p, with the pseudo-inverse of the constraint Jacobian
J_p = de/dq_p (a planar loop has an all-zero z row: the rank cut-off ignores it),
a step-length cap and a backtracking line search.

Branch selection (a loop has several assemblies for the same q_a): the solver
follows the assembly continuously, in small steps of q_a with a tangent
predictor, from a start configuration: the reference configuration (q = 0 of
the Pinocchio model, i.e. every row at its table offsets) unless a previous
solution is given (``start=``). The branch of ``fk(q)`` is therefore the one
connected to the reference configuration along the straight segment of q_a.
If that path fails (it meets a singular or unassemblable configuration, or
takes more than ``max_steps`` continuation steps), Newton starts straight from
the start configuration; if that fails too, ConvergenceError names the loop.

All of this runs on stacks of N configurations (:meth:`LoopClosure.solve`):
every configuration keeps its own path parameter and step, and each round
advances the unfinished ones. One configuration is the case N = 1. The
closure error and its Jacobian come from the kinematic tree
(:class:`~robokin.kinematics.tree.Tree`), the small least-squares problems
from one stacked solve per iteration. Tolerances: :class:`LoopSettings`.

Velocities: J_p qdot_p + J_a qdot_a = 0, so qdot_p = -pinv(J_p) J_a qdot_a and
any frame Jacobian of the closed chain is J_frame,a + J_frame,p (-pinv(J_p) J_a).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from robokin.errors import ConvergenceError, DescriptionError, SingularityError
from robokin.kinematics.joints import JointMap
from robokin.kinematics.loop_specs import LoopSpec
from robokin.kinematics.tree import PRISMATIC, UNSUPPORTED, Tree, linear_column

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class LoopSettings:
    """Tolerances and step sizes of the loop closure (SI units).

    Attributes:
        tol: Closure residual [m] accepted as closed.
        rcond: Relative singular-value cut-off of the constraint Jacobian.
        max_iter: Newton iterations when starting straight from a configuration.
        max_step: Largest Newton step on the passive joints [rad or m].
        step_revolute: Largest continuation step of a revolute active joint [rad].
        step_prismatic: Largest continuation step of a prismatic active joint [m].
        max_correction: Largest corrector move accepted on a continuation step [rad or m].
        max_corrector: Newton iterations per continuation step.
        min_step: Smallest continuation step before the path is given up [rad or m].
        max_steps: Continuation rounds before the path is given up (bounds the
            work whatever q is).
        line_search: Step halvings per Newton iteration.
        well_conditioned: Condition number below which a least-squares step
            uses the normal equations (else an SVD).
        chunk: Configurations per chunk of a batch.
        pinocchio_rows: Up to this many configurations, the closure error and
            its Jacobian are evaluated by Pinocchio row by row (else numpy).

    """

    tol: float = 1e-10
    rcond: float = 1e-9
    max_iter: int = 60
    max_step: float = 0.5
    step_revolute: float = 1.0
    step_prismatic: float = 0.2
    max_correction: float = 0.25
    max_corrector: int = 8
    min_step: float = 1e-7
    max_steps: int = 500
    line_search: int = 30
    well_conditioned: float = 1e3
    chunk: int = 65536
    pinocchio_rows: int = 4


SETTINGS = LoopSettings()


def pinv_solve(A: np.ndarray, b: np.ndarray, rcond: float, well_conditioned: float = 1e3):
    """Minimum-norm least-squares x = pinv(A) b for stacks A (N, m, n), b (N, m).

    Singular values at or below ``rcond`` times the largest are dropped (as
    ``np.linalg.lstsq``); an all-zero A gives x = 0. Well-conditioned rows
    (condition number below ``well_conditioned``, so no singular value is
    dropped) are solved from the normal equations with a stacked symmetric
    eigendecomposition, several times quicker than a stacked SVD; the others
    with the SVD (as is a single system, N = 1).
    """
    N, _, n = A.shape
    if N == 0 or n == 0:
        return np.zeros((N, n))
    if N == 1:  # one system: one SVD is quicker than the stacked machinery
        U, S, Vt = np.linalg.svd(A[0], full_matrices=False)
        if S[0] == 0.0:
            return np.zeros((1, n))
        r = int(np.sum(S > rcond * S[0]))
        return (Vt[:r].T @ ((U[:, :r].T @ b[0]) / S[:r]))[None, :]
    M = np.einsum("nki,nkj->nij", A, A)
    g = np.einsum("nki,nk->ni", A, b)
    lam, V = np.linalg.eigh(M)  # ascending; lam = singular values squared
    good = lam[:, 0] > lam[:, -1] / well_conditioned**2
    x = np.empty((N, n))
    y = np.einsum("nki,nk->ni", V[good], g[good]) / lam[good]
    x[good] = np.einsum("nik,nk->ni", V[good], y)
    if not good.all():
        U, S, Vt = np.linalg.svd(A[~good], full_matrices=False)
        keep = S > rcond * S[:, :1]
        Ub = np.einsum("nmr,nm->nr", U, b[~good])
        y = np.where(keep, Ub / np.where(keep, S, 1.0), 0.0)
        x[~good] = np.einsum("nrk,nr->nk", Vt, y)
    return x


class LoopClosure:
    """The loop-closure q-map of a closed chain.

    Args:
        model: The tree model (every joint one coordinate).
        joints: The joint map of the active joints (the entries of q).
        passive: Names of the passive joints.
        loops: The loop closures.
        settings: Tolerances (default :data:`SETTINGS`).
        source: Name used in error messages.

    Attributes:
        active_idx, passive_idx: q (= v) indices of the active / passive joints.
        active_step: (n_active,) largest continuation step per active joint.
        passive_names: Names of the passive joints.
        tree: The kinematic tree, columns = Pinocchio's q indices.

    """

    identity = False
    closed = True
    tree_is_q = False

    def __init__(
        self,
        model: pin.Model,
        joints: JointMap,
        passive: list[str],
        loops: list[LoopSpec],
        settings: LoopSettings = SETTINGS,
        source: str | None = None,
    ):
        self.model = model
        self.source = source
        self.settings = settings
        self.loops = list(loops)
        if not self.loops:
            raise DescriptionError("a closed chain needs at least one loop", source=source)
        self.active_names, self.passive_names = list(joints.names), list(passive)
        self.active_idx = self._indices(self.active_names)
        self.passive_idx = self._indices(self.passive_names)
        both = list(self.active_idx) + list(self.passive_idx)
        if len(set(both)) != len(both):
            raise DescriptionError("a joint is listed as both active and passive", source=source)
        self.tree = Tree(model, {j: int(model.idx_qs[j]) for j in range(1, model.njoints)})
        for j in range(1, model.njoints):
            if self.tree.kind[j] == UNSUPPORTED:
                raise DescriptionError(
                    f"closed chain: joint {model.names[j]!r} is not a revolute or prismatic joint",
                    source=source,
                )
        ids = [model.getJointId(n) for n in self.passive_names]
        self.passive_revolute = np.array([self.tree.kind[j] != PRISMATIC for j in ids], dtype=bool)
        ids = [model.getJointId(n) for n in self.active_names]
        self.active_step = np.array(
            [
                settings.step_prismatic
                if self.tree.kind[j] == PRISMATIC
                else settings.step_revolute
                for j in ids
            ],
            dtype=float,
        )
        self.frame_ids = []
        for loop in self.loops:
            for name in (loop.frame_a, loop.frame_b):
                if not model.existFrame(name):
                    raise DescriptionError(
                        f"{loop.label}: no frame {name!r} in the model", source=source
                    )
            self.frame_ids.append((model.getFrameId(loop.frame_a), model.getFrameId(loop.frame_b)))
        self.q_reference = pin.neutral(model)
        self._data = model.createData()
        self._reference: np.ndarray | None = None
        self.length_scale = max(1.0, float(np.abs(model.jointPlacements[1].translation).sum()))

    def _indices(self, joint_names: list[str]) -> np.ndarray:
        out = []
        for name in joint_names:
            if not self.model.existJointName(name):
                raise DescriptionError(f"no joint {name!r} in the model", source=self.source)
            joint = self.model.joints[self.model.getJointId(name)]
            if joint.nq != 1 or joint.nv != 1:
                raise DescriptionError(
                    f"joint {name!r} is not a one-coordinate joint", source=self.source
                )
            out.append(joint.idx_q)
        return np.array(out, dtype=int)

    @property
    def n_active(self) -> int:
        """Number of active joints."""
        return len(self.active_idx)

    # -- residual and constraint Jacobian ---------------------------------------------------

    def residual_and_jacobian(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Closure errors (N, 3 L) [m] and their Jacobians (N, 3 L, nv) at full configurations Q.

        e = p_a - p_b per loop; de/dq are the linear rows of the
        ``LOCAL_WORLD_ALIGNED`` frame Jacobians of a minus those of b. A few
        rows are evaluated by Pinocchio row by row (quicker than numpy's
        per-call overhead), more by a numpy pass over the kinematic tree; the
        two agree to rounding (the tests compare them).
        """
        if len(Q) <= self.settings.pinocchio_rows:
            return self._closure_pinocchio(Q)
        return self._closure_tree(Q)

    def _closure_pinocchio(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        model, data, nv = self.model, self._data, self.model.nv
        N, L = len(Q), len(self.frame_ids)
        e = np.empty((N, 3 * L))
        J = np.empty((N, 3 * L, nv))
        for n, q in enumerate(Q):
            pin.computeJointJacobians(model, data, q)
            pin.updateFramePlacements(model, data)
            for k, (fa, fb) in enumerate(self.frame_ids):
                e[n, 3 * k : 3 * k + 3] = data.oMf[fa].translation - data.oMf[fb].translation
                Ja = pin.getFrameJacobian(model, data, fa, _LWA).reshape(6, nv)
                Jb = pin.getFrameJacobian(model, data, fb, _LWA).reshape(6, nv)
                J[n, 3 * k : 3 * k + 3] = Ja[:3] - Jb[:3]
        return e, J

    def _closure_tree(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        tree = self.tree
        R, o = tree.joint_poses(Q)
        N, L = len(Q), len(self.frame_ids)
        e = np.empty((N, 3 * L))
        J = np.zeros((N, 3 * L, self.model.nv))
        z = {}  # world joint axes, by joint
        for k, pair in enumerate(self.frame_ids):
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
                for i in tree.support.get(j, []):
                    if i not in z:
                        z[i] = (R[i].reshape(3 * N, 3) @ tree.axis[i]).reshape(N, 3)
                    column = linear_column(z[i], point - o[i], tree.kind[i] == PRISMATIC)
                    J[:, rows, tree.column[i]] += sign * column
        return e, J

    def residual(self, q_full: np.ndarray) -> np.ndarray:
        """Closure error e (3 L,) [m] at one full Pinocchio configuration."""
        return self.residual_and_jacobian(np.asarray(q_full, dtype=float)[None, :])[0][0]

    def passive_map(self, q_full: np.ndarray) -> np.ndarray:
        """dq_p/dq_a (n_passive, n_active) at a closed configuration.

        Raises:
            SingularityError: The loop is at a singular assembly: the passive
                velocities are not determined by the active ones.

        """
        _, J = self.residual_and_jacobian(np.asarray(q_full, dtype=float)[None, :])
        Jp, Ja = J[0][:, self.passive_idx], J[0][:, self.active_idx]
        S = np.linalg.svd(Jp, compute_uv=False)
        if len(S) == 0:
            return np.zeros((0, self.n_active))
        if S[-1] <= self.settings.rcond * max(S[0], 1e-300) * 1e3 or len(S) < len(self.passive_idx):
            raise SingularityError(
                f"{self._loop_names()} at a singular assembly (constraint Jacobian over the passive"
                f" joints has singular values {np.array2string(S, precision=3)}): the passive"
                " velocities are not determined",
                source=self.source,
            )
        return -np.linalg.lstsq(Jp, Ja, rcond=None)[0]

    def _loop_names(self) -> str:
        return "; ".join(lp.label for lp in self.loops)

    # -- solving ---------------------------------------------------------------------------

    def newton(self, Q: np.ndarray, max_iter: int):
        """Gauss-Newton on the passive joints of every row of Q (N, nq) (active ones held).

        Returns:
            (Q, residual norms (N,), iterations (N,), Jacobians (N, 3 L, nv)).
            Never raises; the caller decides.

        """
        s, p = self.settings, self.passive_idx
        Q = np.array(Q, dtype=float)
        e, J = self.residual_and_jacobian(Q)
        norm = np.linalg.norm(e, axis=1)
        floor = 1e-14 * self.length_scale
        iterations = np.full(len(Q), max_iter, dtype=int)
        running = np.ones(len(Q), dtype=bool)
        for it in range(max_iter):
            stop = running & (norm <= floor)
            iterations[stop], running[stop] = it, False
            idx = np.flatnonzero(running)
            if idx.size == 0:
                break
            dq = -pinv_solve(J[idx][:, :, p], e[idx], s.rcond, s.well_conditioned)
            biggest = np.max(np.abs(dq), axis=1) if dq.shape[1] else np.zeros(idx.size)
            zero = biggest == 0.0
            iterations[idx[zero]], running[idx[zero]] = it, False
            idx, dq, biggest = idx[~zero], dq[~zero], biggest[~zero]
            big = biggest > s.max_step
            dq[big] *= (s.max_step / biggest[big])[:, None]
            t = np.ones(idx.size)
            pending = np.arange(idx.size)
            for _ in range(s.line_search):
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

    def reference(self) -> np.ndarray:
        """The closed reference configuration (q = 0 closed by Newton), cached.

        Raises:
            ConvergenceError: The loop cannot close near the reference.

        """
        if self._reference is None:
            Q, norm, _, _ = self.newton(self.q_reference[None, :], self.settings.max_iter)
            if norm[0] > self.settings.tol:
                raise self._fail(Q[0, self.active_idx], Q[0], float(norm[0]))
            self._reference = Q[0]
        return self._reference.copy()

    def _fail(self, q_active: np.ndarray, q: np.ndarray, norm: float) -> ConvergenceError:
        e, J = self.residual_and_jacobian(q[None, :])
        errors = e[0].reshape(-1, 3)
        worst = int(np.argmax(np.linalg.norm(errors, axis=1)))
        gradient = float(np.linalg.norm(J[0][:, self.passive_idx].T @ e[0]))
        hint = (
            " (the links are too short or too long to meet there, or the assembly is singular)"
            if gradient < 1e-6 * max(norm, 1e-300) * self.length_scale or norm > 1e-6
            else ""
        )
        return ConvergenceError(
            f"{self.loops[worst].label} cannot close at active q = "
            f"{np.array2string(q_active, precision=6, separator=', ')}: closure residual "
            f"{norm:.3e} m (tolerance {self.settings.tol:.0e} m){hint}",
            source=self.source,
        )

    def solve(self, Qa: np.ndarray, start: np.ndarray | None = None) -> np.ndarray:
        """Full configurations for active rows Qa (N, n_active), each continued from ``start``.

        Args:
            Qa: Active joint values, one configuration per row [rad or m].
            start: A closed full configuration to continue from (e.g. the
                previous solution of a trajectory); default: the reference.

        Returns:
            Full configurations (N, model.nq), passive revolute joints wrapped
            to (-pi, pi].

        Raises:
            ConvergenceError: The loop cannot be closed for some row (the first one).

        """
        s = self.settings
        a, p = self.active_idx, self.passive_idx
        Qa = np.asarray(Qa, dtype=float)
        N = len(Qa)
        start = self.reference() if start is None else np.asarray(start, dtype=float)
        q_start, _, _, J_start = self.newton(start[None, :], 3)
        q0 = q_start[0, a].copy()
        Q = np.tile(q_start[0], (N, 1))
        J = np.tile(J_start[0], (N, 1, 1))
        delta = Qa - q0
        scale = np.max(np.abs(delta) / self.active_step, axis=1, initial=0.0)
        h = np.minimum(1.0, 1.0 / np.maximum(scale, 1e-300))
        span = np.max(np.abs(delta), axis=1, initial=0.0)
        t = np.zeros(N)
        failed = np.zeros(N, dtype=bool)
        for _ in range(s.max_steps):
            idx = np.flatnonzero((t < 1.0) & ~failed)
            if idx.size == 0:
                break
            h[idx] = np.minimum(h[idx], 1.0 - t[idx])
            step = delta[idx] * h[idx, None]
            trial = Q[idx].copy()
            Jc = J[idx]
            if len(p):  # tangent predictor: dq_p = -pinv(J_p) J_a dq_a
                trial[:, p] -= pinv_solve(
                    Jc[:, :, p],
                    np.einsum("nij,nj->ni", Jc[:, :, a], step),
                    s.rcond,
                    s.well_conditioned,
                )
            predicted = trial[:, p].copy()
            trial[:, a] = q0 + delta[idx] * (t[idx] + h[idx])[:, None]
            trial, norm, iterations, J_trial = self.newton(trial, s.max_corrector)
            correction = np.max(np.abs(trial[:, p] - predicted), axis=1, initial=0.0)
            ok = (norm <= s.tol) & (correction <= s.max_correction)
            acc, rej = idx[ok], idx[~ok]
            Q[acc], J[acc] = trial[ok], J_trial[ok]
            t[acc] += h[acc]
            h[acc[iterations[ok] <= 3]] *= 2.0
            h[rej] *= 0.5
            failed[rej[h[rej] * span[rej] < s.min_step]] = True
        lost = np.flatnonzero(~((t >= 1.0) & ~failed))  # the path failed or took too long
        if lost.size:  # Newton straight from the start
            trial = np.tile(start, (lost.size, 1))
            trial[:, a] = Qa[lost]
            trial, norm, _, _ = self.newton(trial, s.max_iter)
            for k in np.flatnonzero(norm > s.tol)[:1]:
                raise self._fail(Qa[lost[k]], trial[k], float(norm[k]))
            Q[lost] = trial
        Q[:, a] = Qa
        if self.passive_revolute.any():
            idx = p[self.passive_revolute]
            Q[:, idx] = np.mod(Q[:, idx] + np.pi, 2 * np.pi) - np.pi
        return Q

    # -- the q-map protocol ------------------------------------------------------------------

    def expand(self, q: np.ndarray, start: np.ndarray | None = None) -> np.ndarray:
        """The full configuration (model.nq,) of a checked active q (N = 1 of :meth:`solve`)."""
        return self.solve(np.asarray(q, dtype=float).reshape(1, -1), start=start)[0]

    def expand_batch(self, Q: np.ndarray, continuous: bool = False) -> np.ndarray:
        """Full configurations (N, model.nq), ``settings.chunk`` rows at a time.

        Args:
            Q: Checked active configurations (N, n_active).
            continuous: Treat Q as a path: each row continues from the
                previous row's assembly (one row at a time).

        """
        if continuous:
            out, previous = np.empty((len(Q), self.model.nq)), None
            for k, q in enumerate(Q):
                out[k] = previous = self.expand(q, start=previous)
            return out
        step = max(1, int(self.settings.chunk))
        parts = [self.solve(Q[i : i + step]) for i in range(0, len(Q), step)]
        return np.vstack(parts) if parts else np.empty((0, self.model.nq))

    def tree_batch(self, Q: np.ndarray, continuous: bool = False) -> np.ndarray:
        """The tree's batch input: the full configurations."""
        return self.expand_batch(Q, continuous=continuous)

    def reduce(self, J_full: np.ndarray, q_full: np.ndarray) -> np.ndarray:
        """Jacobian over the active joints: J_a + J_p (-pinv(J_c,p) J_c,a).

        Raises:
            SingularityError: At a singular assembly of the loop.

        """
        X = self.passive_map(q_full)
        return J_full[:, self.active_idx] + J_full[:, self.passive_idx] @ X


__all__ = ["SETTINGS", "LoopClosure", "LoopSettings", "pinv_solve"]
