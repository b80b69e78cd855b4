"""Closed kinematic chains: loop closure on Pinocchio frames, FK and Jacobians.

A closed chain (contract section 1: rows with ``parent``, ``passive`` and a
table ``loops`` list) is modelled as its spanning tree, the URDF robokin writes,
plus loop constraints: for every loop the origins of two frames coincide,

    e(q) = p_a(q) - p_b(q) = 0            (3 equations per loop, world frame)

Given the active joints q_a, the passive joints q_p are found by Gauss-Newton
on e over q_p, with the SVD pseudo-inverse of the constraint Jacobian
J_p = de/dq_p (a planar loop has an all-zero z row: the rank cut-off ignores it),
a step-length cap and a backtracking line search.

Branch selection (a loop has several assemblies for the same q_a): the solver
follows the assembly continuously, in small steps of q_a with a tangent
predictor, from a start configuration: the reference configuration (q = 0 of
the Pinocchio model, i.e. every row at its table offsets) unless a previous
solution is given (``start=``). The branch of ``fk(q)`` is therefore the one
connected to the reference configuration along the straight segment of q_a.

Velocities: J_p qdot_p + J_a qdot_a = 0, so qdot_p = -pinv(J_p) J_a qdot_a and
any frame Jacobian of the closed chain is J_frame,a + J_frame,p (-pinv(J_p) J_a).
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from robokin.dh.table import DHTable
from robokin.errors import ConvergenceError, DescriptionError, SingularityError
from robokin.kinematics.robot import Robot

LOOP_TAG = "robokin_loop"
PASSIVE_TAG = "robokin_passive"
TOL = 1e-10  # [m] closure residual accepted as closed
RCOND = 1e-9  # relative singular-value cut-off of the constraint Jacobian
MAX_ITER = 60
MAX_STEP = 0.5  # [rad] or [m]: largest Newton step on the passive joints
STEP_REVOLUTE = 1.0  # [rad] largest continuation step of the active joints
STEP_PRISMATIC = 0.2  # [m]
MAX_CORRECTION = 0.25  # [rad] or [m]: largest corrector move accepted on a continuation step
MAX_CORRECTOR = 8  # Newton iterations per continuation step
MIN_STEP = 1e-7  # [rad] or [m]: smallest continuation step before giving up the path
BATCH_CHUNK = 65536  # configurations per chunk of the vectorised fk_batch
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class LoopSpec:
    """One loop closure on the Pinocchio model.

    Attributes:
        frame_a: Name of the first frame (e.g. ``link_3``).
        frame_b: Name of the second frame (e.g. ``link_4``).
        label: How the loop is named in messages (the table's frame names).

    """

    frame_a: str
    frame_b: str
    label: str


def _row_label(table: DHTable, index: int) -> str:
    if index == 0:
        return "base"
    return table.rows[index - 1].label or str(index)


def specs_from_table(table: DHTable) -> tuple[list[str], list[str], list[LoopSpec]]:
    """Active joint names, passive joint names and loops of a closed-chain table."""
    active = [f"joint_{i}" for i in table.active_rows]
    passive = [f"joint_{i}" for i in table.passive_rows]
    loops = []
    for k, loop in enumerate(table.loops, 1):
        a, b = loop.frames
        label = (
            f"loop {k} (frames {_row_label(table, a)!s} and {_row_label(table, b)!s}:"
            f" link_{a}, link_{b})"
        )
        loops.append(LoopSpec(f"link_{a}", f"link_{b}", label))
    return active, passive, loops


def loop_records_from_urdf(
    urdf: str, source: str | None = None
) -> tuple[list[str], list[LoopSpec]]:
    """Read the passive joints and loops recorded in a URDF robokin wrote.

    robokin writes ``<robokin_loop frame_a="link_3" frame_b="link_4"/>`` and
    ``<robokin_passive joint="joint_2"/>`` as children of ``<robot>``; URDF
    parsers ignore them.

    Returns:
        (passive joint names, loops); both empty for a URDF without loops.

    """
    if LOOP_TAG not in urdf:
        return [], []
    try:
        root = ET.fromstring(urdf)
    except ET.ParseError as err:
        raise DescriptionError(f"not valid XML: {err}", source=source) from err
    loops, passive = [], []
    for k, element in enumerate(root.findall(LOOP_TAG), 1):
        a, b = element.get("frame_a"), element.get("frame_b")
        if not a or not b or a == b:
            raise DescriptionError(
                f"<{LOOP_TAG}> {k} needs two different frames frame_a, frame_b", source=source
            )
        loops.append(LoopSpec(a, b, f"loop {k} (frames {a}, {b})"))
    for element in root.findall(PASSIVE_TAG):
        name = element.get("joint")
        if not name:
            raise DescriptionError(f"<{PASSIVE_TAG}> needs a joint", source=source)
        passive.append(name)
    return passive, loops


class LoopClosure:
    """The loop-closure solver on a Pinocchio model.

    Args:
        model: The tree model (every joint one coordinate).
        active: Names of the active joints, in the order of the active q.
        passive: Names of the passive joints.
        loops: The loop closures.
        source: Name used in error messages.

    """

    def __init__(
        self,
        model: pin.Model,
        active: list[str],
        passive: list[str],
        loops: list[LoopSpec],
        source: str | None = None,
    ):
        self.model = model
        self.data = model.createData()
        self.source = source
        self.loops = list(loops)
        if not self.loops:
            raise DescriptionError("a closed chain needs at least one loop", source=source)
        self.active_idx = self._indices(active)
        self.passive_idx = self._indices(passive)
        both = list(self.active_idx) + list(self.passive_idx)
        if len(set(both)) != len(both):
            raise DescriptionError("a joint is listed as both active and passive", source=source)
        self.active_names, self.passive_names = list(active), list(passive)
        kinds = [model.joints[model.getJointId(n)].shortname() for n in passive]
        self.passive_revolute = np.array([k.startswith("JointModelR") for k in kinds], dtype=bool)
        kinds = [model.joints[model.getJointId(n)].shortname() for n in active]
        self.active_step = np.array(
            [STEP_PRISMATIC if k.startswith("JointModelP") else STEP_REVOLUTE for k in kinds],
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
        self._reference: np.ndarray | None = None
        self.length_scale = max(1.0, float(np.abs(model.jointPlacements[1].translation).sum()))

    def _indices(self, names: list[str]) -> np.ndarray:
        out = []
        for name in names:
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

    def residual(self, q: np.ndarray) -> np.ndarray:
        """Closure error e (3 L,) [m] at the full Pinocchio configuration q."""
        pin.forwardKinematics(self.model, self.data, q)
        out = []
        for fa, fb in self.frame_ids:
            pa = pin.updateFramePlacement(self.model, self.data, fa).translation
            pb = pin.updateFramePlacement(self.model, self.data, fb).translation
            out.append(pa - pb)
        return np.concatenate(out)

    def residual_and_jacobian(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Closure error (3 L,) and its Jacobian (3 L, nv) over every joint."""
        pin.computeJointJacobians(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        errors, rows = [], []
        nv = self.model.nv
        for fa, fb in self.frame_ids:
            errors.append(self.data.oMf[fa].translation - self.data.oMf[fb].translation)
            Ja = np.asarray(pin.getFrameJacobian(self.model, self.data, fa, _LWA)).reshape(6, nv)
            Jb = np.asarray(pin.getFrameJacobian(self.model, self.data, fb, _LWA)).reshape(6, nv)
            rows.append(Ja[:3] - Jb[:3])
        return np.concatenate(errors), np.vstack(rows)

    def passive_map(self, q: np.ndarray) -> np.ndarray:
        """dq_p/dq_a (n_passive, n_active) at a closed configuration q.

        Raises:
            SingularityError: The loop is at a singular assembly: the passive
                velocities are not determined by the active ones.

        """
        _, J = self.residual_and_jacobian(q)
        Jp, Ja = J[:, self.passive_idx], J[:, self.active_idx]
        S = np.linalg.svd(Jp, compute_uv=False)
        if len(S) == 0:
            return np.zeros((0, self.n_active))
        if S[-1] <= RCOND * max(S[0], 1e-300) * 1e3 or len(S) < len(self.passive_idx):
            raise SingularityError(
                f"{self._loop_names()} at a singular assembly (constraint Jacobian over the passive"
                f" joints has singular values {np.array2string(S, precision=3)}): the passive"
                " velocities are not determined",
                source=self.source,
            )
        X = -np.linalg.lstsq(Jp, Ja, rcond=None)[0]
        return X

    def _loop_names(self) -> str:
        return "; ".join(lp.label for lp in self.loops)

    # -- solving ---------------------------------------------------------------------------

    def _step(self, e: np.ndarray, Jp: np.ndarray) -> np.ndarray:
        U, S, Vt = np.linalg.svd(Jp, full_matrices=False)
        if len(S) == 0 or S[0] == 0.0:
            return np.zeros(Jp.shape[1])
        r = int(np.sum(S > RCOND * S[0]))
        return -Vt[:r].T @ ((U[:, :r].T @ e) / S[:r])

    def newton(self, q: np.ndarray, max_iter: int = MAX_ITER):
        """Gauss-Newton on the passive joints of q (active ones held).

        Returns:
            (q, residual norm [m], iterations, constraint Jacobian at q). Never
            raises; the caller decides.

        """
        q = np.array(q, dtype=float)
        p = self.passive_idx
        e, J = self.residual_and_jacobian(q)
        norm = float(np.linalg.norm(e))
        floor = 1e-14 * self.length_scale
        for it in range(max_iter):
            if norm <= floor:
                return q, norm, it, J
            dq = self._step(e, J[:, p])
            biggest = float(np.max(np.abs(dq))) if dq.size else 0.0
            if biggest == 0.0:
                return q, norm, it, J
            if biggest > MAX_STEP:
                dq *= MAX_STEP / biggest
            t = 1.0
            for _ in range(30):
                trial = q.copy()
                trial[p] += t * dq
                e_trial, J_trial = self.residual_and_jacobian(trial)
                n_trial = float(np.linalg.norm(e_trial))
                if n_trial < norm:
                    break
                t *= 0.5
            else:  # no descent left: a minimum of |e| (closed, or the loop cannot close)
                return q, norm, it, J
            q, e, J, norm = trial, e_trial, J_trial, n_trial
        return q, norm, max_iter, J

    def _fail(self, q_active: np.ndarray, q: np.ndarray, norm: float) -> ConvergenceError:
        errors = self.residual(q).reshape(-1, 3)
        worst = int(np.argmax(np.linalg.norm(errors, axis=1)))
        _, J = self.residual_and_jacobian(q)
        e = errors.reshape(-1)
        gradient = float(np.linalg.norm(J[:, self.passive_idx].T @ e))
        hint = (
            " (the links are too short or too long to meet there, or the assembly is singular)"
            if gradient < 1e-6 * max(norm, 1e-300) * self.length_scale or norm > 1e-6
            else ""
        )
        return ConvergenceError(
            f"{self.loops[worst].label} cannot close at active q = "
            f"{np.array2string(q_active, precision=6, separator=', ')}: closure residual "
            f"{norm:.3e} m (tolerance {TOL:.0e} m){hint}",
            source=self.source,
        )

    def reference(self) -> np.ndarray:
        """The closed reference configuration (q = 0 closed by Newton), cached.

        Raises:
            ConvergenceError: The loop cannot close near the reference.

        """
        if self._reference is None:
            q, norm, _, _ = self.newton(self.q_reference)
            if norm > TOL:
                raise self._fail(q[self.active_idx], q, norm)
            self._reference = q
        return self._reference.copy()

    def solve(self, q_active, start: np.ndarray | None = None) -> np.ndarray:
        """Solve the loop: the full Pinocchio configuration for the active joints.

        Args:
            q_active: Active joint values (n_active,) [rad or m].
            start: A closed full configuration to continue from (e.g. the
                previous solution of a trajectory); default: the reference
                configuration.

        Returns:
            Full q (model.nq,), passive revolute joints wrapped to (-pi, pi].

        Raises:
            ConvergenceError: The loop cannot be closed for these active joints.

        """
        q_active = np.asarray(q_active, dtype=float).reshape(-1)
        a, p = self.active_idx, self.passive_idx
        if start is None:
            start = self.reference()
        q, _, _, J = self.newton(start, max_iter=3)
        q0 = q[a].copy()
        delta = q_active - q0
        t, h = (
            0.0,
            min(
                1.0, 1.0 / max(float(np.max(np.abs(delta) / self.active_step, initial=0.0)), 1e-300)
            ),
        )
        ok = True
        while t < 1.0:
            h = min(h, 1.0 - t)
            step = delta * h
            trial = q.copy()
            if len(p):  # tangent predictor: dq_p = -pinv(J_p) J_a dq_a
                trial[p] -= np.linalg.lstsq(J[:, p], J[:, a] @ step, rcond=RCOND)[0]
            predicted = trial[p].copy()
            trial[a] = q0 + delta * (t + h)
            trial, norm, iterations, J_trial = self.newton(trial, max_iter=MAX_CORRECTOR)
            correction = float(np.max(np.abs(trial[p] - predicted), initial=0.0))
            if norm <= TOL and correction <= MAX_CORRECTION:
                q, J, t = trial, J_trial, t + h
                if iterations <= 3:
                    h *= 2.0
            else:
                h *= 0.5
                if h * float(np.max(np.abs(delta), initial=0.0)) < MIN_STEP:
                    ok = False  # the path reaches a singular or unassemblable configuration
                    break
        if not ok:  # the straight path left the assemblable region: Newton straight from the start
            q = np.array(start, dtype=float)
            q[a] = q_active
            q, norm, _, _ = self.newton(q)
            if norm > TOL:
                raise self._fail(q_active, q, norm)
        q[a] = q_active
        if self.passive_revolute.any():
            idx = p[self.passive_revolute]
            q[idx] = np.mod(q[idx] + np.pi, 2 * np.pi) - np.pi
        return q


class _ActiveRows:
    """The part of a DHTable that :meth:`Robot._setup_joints` reads, from a URDF's joints."""

    def __init__(self, rows: list[int], lower: np.ndarray, upper: np.ndarray):
        self.active_rows = tuple(rows)
        self._lower, self._upper = lower, upper

    def lower_limits(self) -> np.ndarray:
        return self._lower.copy()

    def upper_limits(self) -> np.ndarray:
        return self._upper.copy()


class ClosedChainRobot(Robot):
    """A :class:`Robot` whose q lists the active joints of a closed chain.

    Everything of :class:`Robot` (``fk``, ``jacobian``, ``frames``,
    ``operational``, ``analytic_jacobian``, ``fk_batch``) takes the active q
    (``nq`` = number of active joints, in row order); :meth:`full_q` solves the
    passive joints from the loop closures (:class:`LoopClosure`) and
    :meth:`reduce_jacobian` eliminates the passive velocities.

    Attributes:
        closure: The :class:`LoopClosure` solver.
        passive_joints: Names of the passive joints.

    """

    def __init__(
        self,
        urdf: str,
        table: DHTable | None = None,
        source: str | None = None,
        strict: bool = False,
    ):
        if table is not None and table.loops:
            _, passive, loops = specs_from_table(table)
        else:
            table = None
            passive, loops = loop_records_from_urdf(urdf, source=source)
            if not loops:
                raise DescriptionError(
                    "no loop closure (<robokin_loop>) in the description", source=source
                )
        self.passive_joints = list(passive)
        super().__init__(urdf, table=table, source=source, strict=strict)
        self.closure = LoopClosure(
            self.model, list(self.joint_names), self.passive_joints, loops, source=self.source
        )
        self._identity_q = False
        self._identity_v = False
        self._solver_cache = False  # False: not built yet; None: not available

    def _setup_joints(self) -> None:
        if self.table is not None:
            super()._setup_joints()
            return
        # a URDF with loop records: active = every other one-DoF joint, in row order (joint_i)
        m, rows, lower, upper = self.model, [], [], []
        for j in range(1, m.njoints):
            name = m.names[j]
            if name in self.passive_joints or m.nvs[j] == 0:
                continue
            match = re.fullmatch(r"joint_(\d+)", name)
            if match is None or m.nqs[j] != 1:
                raise DescriptionError(
                    f"closed chain: active joint {name!r} must be a one-"
                    "coordinate joint named joint_<row>",
                    source=self.source,
                )
            rows.append(int(match.group(1)))
            lower.append(m.lowerPositionLimit[m.idx_qs[j]])
            upper.append(m.upperPositionLimit[m.idx_qs[j]])
        order = np.argsort(rows)
        self.table = _ActiveRows(
            [rows[k] for k in order], np.asarray(lower)[order], np.asarray(upper)[order]
        )
        try:
            super()._setup_joints()
        finally:
            self.table = None

    @property
    def active_joints(self) -> list[str]:
        """Names of the active joints, in the order of q."""
        return list(self.joint_names)

    def full_q(self, q, start: np.ndarray | None = None) -> np.ndarray:
        """Pinocchio's full q (active and passive) for a (checked) active q.

        Args:
            q: Active joint values (nq,).
            start: A previous full solution to continue from (warm start);
                default: the reference configuration.

        Raises:
            ConvergenceError: The loop cannot close for this q.

        """
        return self.closure.solve(q, start=start)

    def q_passive(self, q, start: np.ndarray | None = None) -> np.ndarray:
        """Passive joint values [rad or m] (offsets from the table's theta/d, as in the URDF)."""
        return self.full_q(self.check_q(q), start=start)[self.closure.passive_idx]

    def closure_error(self, q_full) -> np.ndarray:
        """Loop closure error (3 L,) [m] at a full Pinocchio configuration."""
        return self.closure.residual(np.asarray(q_full, dtype=float))

    def reduce_jacobian(self, J_full: np.ndarray, q_full: np.ndarray) -> np.ndarray:
        """Jacobian over the active joints: J_a + J_p (-pinv(J_c,p) J_c,a).

        Raises:
            SingularityError: At a singular assembly of the loop.

        """
        X = self.closure.passive_map(q_full)
        return J_full[:, self.closure.active_idx] + J_full[:, self.closure.passive_idx] @ X

    def fk_batch(
        self,
        Q,
        frame: str | None = "tool0",
        engine: str = "auto",
        strict: bool | None = None,
        chunk: int = 0,
        continuous: bool = False,
    ) -> np.ndarray:
        """Poses (N, 4, 4) for active configurations Q (N, nq).

        By default every row is solved from the reference configuration,
        exactly as :meth:`fk` (same assembly branch), but vectorised over the
        rows (:mod:`robokin.kinematics.closed_chain_batch`), ``chunk`` rows at
        a time. Rows whose batched continuation fails are solved by the per-row
        solver, so its fallbacks and errors are unchanged.

        Args:
            Q: Active configurations.
            frame: Frame name.
            engine: ``pinocchio``: the per-row loop (the reference); any other
                engine: the vectorised solver.
            strict: Out-of-limit rows raise instead of one warning.
            chunk: Rows per chunk of the vectorised solver (bounds its
                temporaries; 0: BATCH_CHUNK).
            continuous: Treat Q as a path: each row continues from the previous
                row's assembly (warm start), one row at a time.

        Raises:
            ConvergenceError: The loop cannot close for some row (the first
                such row, as :meth:`fk` would report it).

        """
        fid = self.frame_id(frame)
        Q = self.check_Q(Q, strict)
        out = np.empty((len(Q), 4, 4))
        solver = None if continuous or engine == "pinocchio" else self._batch_solver()
        if solver is None:
            previous = None
            for k, q in enumerate(Q):
                full = self.full_q(q, start=previous)
                previous = full if continuous else None
                pin.forwardKinematics(self.model, self.data, full)
                out[k] = pin.updateFramePlacement(self.model, self.data, fid).homogeneous
            return out
        from robokin.kinematics import batch as _batch

        step = int(chunk) if chunk and int(chunk) > 0 else BATCH_CHUNK
        column = {j: int(self.model.idx_qs[j]) for j in range(1, self.model.njoints)}
        chain = _batch.chain_from_model(self.model, fid, column)
        for start in range(0, len(Q), step):
            Qc = Q[start : start + step]
            full, done = solver.solve(Qc)
            for k in np.flatnonzero(~done):  # the per-row solver: its fallbacks and errors
                full[k] = self.full_q(Qc[k])
            _batch.fk_numpy(full, chain, out[start : start + len(Qc)], chunk=len(Qc) or 1)
        return out

    def _batch_solver(self):
        """The vectorised solver (cached), or None if the model is outside its scope."""
        if self._solver_cache is False:
            from robokin.kinematics.closed_chain_batch import BatchSolver

            try:
                self._solver_cache = BatchSolver(self.closure)
            except ValueError:
                self._solver_cache = None
        return self._solver_cache

    def __repr__(self) -> str:
        return (
            f"ClosedChainRobot({self.name!r}, nq={self.nq}, passive={self.passive_joints}, "
            f"source={self.source!r})"
        )


def robot_class_for(cls: type, table: DHTable | None = None, urdf: str | None = None) -> type:
    """``ClosedChainRobot`` for a closed chain (table loops or URDF loop record), else ``cls``."""
    if issubclass(cls, ClosedChainRobot):
        return cls
    if table is not None and table.loops:
        return ClosedChainRobot
    if urdf is not None and f"<{LOOP_TAG}" in urdf:
        return ClosedChainRobot
    return cls
