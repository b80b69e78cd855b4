"""The :class:`RobotModel`: a Pinocchio model, a joint map and a q-map behind the contract's API.

Joint vectors ``q`` are in SI units: [rad] for revolute joints, [m] for
prismatic ones. For a robot built from a DH table, q lists the active joints
in row order (row i's joint is the URDF joint ``joint_i``); for a foreign URDF,
q lists its one-DoF joints in Pinocchio's (depth-first) order, one angle per
continuous joint. :attr:`RobotModel.joint_names` says which joint each entry drives.

Composition: the :class:`~robokin.kinematics.joints.JointMap` (names, ids,
limits, q/v indices; the q checks) and the q-map
(:class:`~robokin.kinematics.qmap.OpenChain` or
:class:`~robokin.kinematics.loops.LoopClosure`: q -> Pinocchio's q, and
Jacobians back) are chosen by :mod:`robokin.kinematics.factory`; batch FK
runs the engines of :mod:`robokin.kinematics.engines` on the kinematic tree
(:mod:`robokin.kinematics.tree`).

Per call, ``fk`` and ``jacobian`` of a robot whose q-map is the identity are
per-robot functions written out when it is built (one limit test, then the
raw Pinocchio call; :mod:`robokin.kinematics.fastpath`); anything unusual
goes through the methods below, which validate and report.

Joint limits: a value outside ``[lower, upper]`` (by more than 1e-9) gives a
:class:`JointLimitWarning` by default and a :class:`~robokin.errors.JointError`
when ``strict=True`` (per robot, or per call). Wrong length, NaN, inf or
``|q| > MAX_ABS_Q`` (1e15) always raise JointError.

``frame=None`` (the default everywhere) is :attr:`RobotModel.default_frame`:
``tool0`` for a robot built from a DH table; for a foreign URDF the tool link
:mod:`robokin.kinematics.tip` picks (or ``tip=``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin

from robokin import names
from robokin.dh.table import DHTable
from robokin.errors import FrameNotFound, RobokinError
from robokin.kinematics import buffers, engines, fastpath, opspace
from robokin.kinematics.joints import LIMIT_TOL, MAX_ABS_Q, JointLimitWarning  # noqa: F401
from robokin.kinematics.opspace import ChoiceError, ReferenceNotFound
from robokin.kinematics.tree import Chain

REFERENCES = {
    "world": pin.ReferenceFrame.WORLD,
    "local": pin.ReferenceFrame.LOCAL,
    "local_world_aligned": pin.ReferenceFrame.LOCAL_WORLD_ALIGNED,
}

_forward = pin.forwardKinematics
_frame_placement = pin.updateFramePlacement
_frame_jacobian = pin.computeFrameJacobian
_LWA = REFERENCES["local_world_aligned"]


class RobotModel:
    """A robot's kinematics: Pinocchio model + data, joint map, q-map, and the DH table if known.

    The algorithms (IK, workspace, viewer) are free functions over it;
    :class:`robokin.robot.Robot`, the facade users get from
    :func:`robokin.load`, adds them as methods.

    Args:
        urdf: The URDF text.
        table: The DH table it was written from, if any.
        source: Where it came from (catalog name or path), for error messages.
        strict: Whether out-of-limit joint values raise (True) or warn (False).
        base: A foreign URDF's base link (default: its root); the robot is the
            subtree under it (:mod:`robokin.kinematics.tip`).
        tip: The tool link, the default frame (default: the rules of
            :mod:`robokin.kinematics.tip`; ``tool0`` for a DH table).

    Attributes:
        model: The ``pinocchio.Model``.
        data: Its ``pinocchio.Data`` (scratch space, overwritten by every call).
        joints: The :class:`~robokin.kinematics.joints.JointMap`.
        qmap: The q-map (``OpenChain`` or ``LoopClosure``).
        table: The DH table, or None for a foreign URDF.
        urdf: The URDF text.
        name: The robot name.
        source: Where it came from, for error messages.
        strict: Whether out-of-limit joint values raise (True) or warn (False).
        joint_names: The joint driven by each entry of q.
        default_frame: The tool frame (``tip``; see :mod:`robokin.kinematics.tip`).

    """

    def __init__(
        self,
        urdf: str,
        table: DHTable | None = None,
        source: str | None = None,
        strict: bool = False,
        base: str | None = None,
        tip: str | None = None,
    ):
        from robokin.kinematics import factory

        built = factory.assemble(urdf, table, source, base=base, tip=tip)
        self.model, self.joints, self.qmap, self.table = (
            built.model,
            built.joints,
            built.qmap,
            built.table,
        )
        self.urdf = built.urdf
        self.source = source
        self.strict = strict
        self.data = self.model.createData()
        self.name = table.name if table is not None else self.model.name
        self.joint_names: list[str] = list(self.joints.names)
        self._fids: dict[str, int] = {}
        for i, f in enumerate(self.model.frames):
            if i > 0 and f.name not in self._fids:
                self._fids[f.name] = i
        if built.tip is not None:
            self.default_frame = built.tip
        elif names.TOOL in self._fids:
            self.default_frame = names.TOOL
        else:
            bodies = [f.name for f in self.model.frames if f.type == pin.FrameType.BODY]
            self.default_frame = bodies[-1] if bodies else self.model.frames[-1].name
        # the per-call fast paths: frame name (or None) -> id, the one q test, no q-map work
        self._fid_of = {**self._fids, None: self._fids.get(self.default_frame, 0)}
        self._install_fast_paths()

    def _install_fast_paths(self) -> None:
        """Per-robot ``fk``/``jacobian`` entry points (:mod:`robokin.kinematics.fastpath`)."""
        self._inside = self.joints.inside
        cls = type(self)
        for name, fast in (
            ("fk", fastpath.fk_function(self, cls.fk.__get__(self))),
            ("jacobian", fastpath.jacobian_function(self, cls.jacobian.__get__(self), REFERENCES)),
        ):
            if fast is not None:
                setattr(self, name, fast)

    def __getstate__(self) -> dict:
        state = dict(self.__dict__)
        for name in ("fk", "jacobian", "_inside"):  # generated code: rebuilt on unpickling
            state.pop(name, None)
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._install_fast_paths()

    # ------------------------------------------------------------------ building

    @classmethod
    def from_table(cls, table: DHTable, strict: bool = False, tip: str | None = None) -> RobotModel:
        """Build from a DH table (via its xacro model and URDF)."""
        from robokin.kinematics import factory

        return factory.from_table(table, strict=strict, tip=tip, cls=cls)

    @classmethod
    def from_urdf(
        cls, path: str | Path, strict: bool = False, base: str | None = None, tip: str | None = None
    ) -> RobotModel:
        """Build from any URDF file (also foreign ones); base and tip as in :meth:`load`."""
        from robokin.kinematics import factory

        return factory.from_urdf(path, strict=strict, base=base, tip=tip, cls=cls)

    @classmethod
    def load(
        cls, source, strict: bool = False, base: str | None = None, tip: str | None = None
    ) -> RobotModel:
        """Build from a catalog name, a table file, a URDF file or a DHTable.

        ``base`` and ``tip`` choose the arm of a foreign URDF: the base link
        (default: the root; poses are in its frame) and the tool link, the
        default frame (rules in :mod:`robokin.kinematics.tip`). q lists the
        moving joints between them.
        """
        from robokin.kinematics import factory

        return factory.load(source, strict=strict, base=base, tip=tip, cls=cls)

    # ------------------------------------------------------------------ joints and frames

    @property
    def nq(self) -> int:
        """Number of joint values in q (active joints)."""
        return self.joints.n

    @property
    def lower(self) -> np.ndarray:
        """Lower joint limits (nq,) [rad or m] (-inf for a continuous joint)."""
        return self.joints.lower.copy()

    @property
    def upper(self) -> np.ndarray:
        """Upper joint limits (nq,) [rad or m] (+inf for a continuous joint)."""
        return self.joints.upper.copy()

    @property
    def frame_names(self) -> list[str]:
        """Names of every frame of the model (without Pinocchio's ``universe``)."""
        return list(self._fids)

    def frame_id(self, frame: str | None = None) -> int:
        """Pinocchio id of a frame (None: the default); FrameNotFound lists the valid ones."""
        fid = self._fids.get(self.default_frame if frame is None else frame)
        if fid is None:
            raise FrameNotFound(
                f"no frame {frame!r}; valid: {', '.join(self._fids)}", source=self.source
            )
        return fid

    def check_q(self, q, strict: bool | None = None) -> np.ndarray:
        """Validate a joint vector and return it as a float array (nq,).

        Args:
            q: Joint values, SI ([rad] revolute, [m] prismatic).
            strict: Raise on out-of-limit values (default: ``self.strict``);
                otherwise a JointLimitWarning is issued.

        Raises:
            JointError: Wrong length, NaN/inf, |q| > MAX_ABS_Q, or (strict) a
                value out of limits (its ``joints`` and ``values`` name them).

        """
        return self.joints.check(q, self.strict if strict is None else strict)

    def check_Q(self, Q, strict: bool | None = None) -> np.ndarray:
        """Validate many configurations Q (N, nq); returns a C-contiguous float array.

        Raises:
            JointError: Not (N, nq), NaN/inf, |q| > MAX_ABS_Q, or (strict)
                values out of limits (otherwise one JointLimitWarning for all rows).

        """
        return self.joints.check_batch(Q, self.strict if strict is None else strict)

    def full_q(self, q: np.ndarray, start: np.ndarray | None = None) -> np.ndarray:
        """Expand a (checked) q (nq,) into Pinocchio's configuration (model.nq,).

        Continuous joints become (cos, sin); a closed chain solves its passive
        joints, continuing from ``start`` (a closed full configuration, e.g. the
        previous solution of a path; default: the reference configuration).
        """
        if start is None:
            return self.qmap.expand(q)
        return self.qmap.expand(q, start=start)

    def reduce_jacobian(self, J_full: np.ndarray, q_full: np.ndarray) -> np.ndarray:
        """Columns of a full-model Jacobian (6, model.nv) for the entries of q."""
        return self.qmap.reduce(J_full, q_full)

    # ------------------------------------------------------------------ closed chains

    @property
    def is_closed_chain(self) -> bool:
        """Whether q drives a closed chain (a loop-closure q-map)."""
        return self.qmap.closed

    @property
    def closure(self):
        """The :class:`~robokin.kinematics.loops.LoopClosure` q-map, or None for an open chain."""
        return self.qmap if self.qmap.closed else None

    @property
    def active_joints(self) -> list[str]:
        """Names of the active joints, in the order of q."""
        return list(self.joint_names)

    @property
    def passive_joints(self) -> list[str]:
        """Names of the passive joints of a closed chain (empty for an open chain)."""
        return list(self.qmap.passive_names) if self.qmap.closed else []

    def _closed(self):
        if not self.qmap.closed:
            raise RobokinError("not a closed chain (no loop closures)", source=self.source)
        return self.qmap

    def q_passive(self, q, start: np.ndarray | None = None) -> np.ndarray:
        """Passive joint values [rad or m] (offsets from the table's theta/d, as in the URDF)."""
        closure = self._closed()
        return self.full_q(self.check_q(q), start=start)[closure.passive_idx]

    def closure_error(self, q_full) -> np.ndarray:
        """Loop closure error (3 L,) [m] at a full Pinocchio configuration."""
        return self._closed().residual(np.asarray(q_full, dtype=float))

    # ------------------------------------------------------------------ kinematics

    def fk(self, q, frame: str | None = None, strict: bool | None = None) -> np.ndarray:
        """(4, 4) pose of ``frame`` in the world (``base_link``) at ``q``.

        Args:
            q: Joint values (nq,), SI.
            frame: Frame name (None: :attr:`default_frame`).
            strict: Out-of-limit values raise instead of warning.

        """
        try:  # a float vector inside the limits and a known frame: no further checks
            if strict is None and self._inside(q):
                return self._pose(q, self._fid_of[frame])
        except (KeyError, ValueError, TypeError, AttributeError):  # the full path reports
            pass
        return self._pose(self.check_q(q, strict), self.frame_id(frame))

    def _pose(self, q: np.ndarray, fid: int) -> np.ndarray:
        """(4, 4) pose of frame ``fid`` at an already checked q."""
        _forward(self.model, self.data, self.qmap.expand(q))
        return _frame_placement(self.model, self.data, fid).homogeneous

    def _jacobian(self, q: np.ndarray, fid: int, ref) -> np.ndarray:
        """(6, nq) Jacobian of frame ``fid`` at an already checked q."""
        full = self.qmap.expand(q)
        J = _frame_jacobian(self.model, self.data, full, fid, ref)
        if J.ndim == 1:  # Pinocchio returns (6,) when nv == 1
            J = J.reshape(6, 1)
        return self.qmap.reduce(J, full)

    def fk_jacobian(
        self,
        q,
        frame: str | None = None,
        reference: str = "local_world_aligned",
        strict: bool | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """(pose (4, 4), Jacobian (6, nq)) of ``frame`` at ``q``: :meth:`fk` and :meth:`jacobian`.

        The two from one expansion of q (a closed chain solves its loops once,
        not twice): the same numbers as the two calls.
        """
        ref, fid = self._ref(reference), self.frame_id(frame)
        full = self.qmap.expand(self.check_q(q, strict))
        _forward(self.model, self.data, full)
        T = _frame_placement(self.model, self.data, fid).homogeneous
        J = _frame_jacobian(self.model, self.data, full, fid, ref)
        if J.ndim == 1:  # Pinocchio returns (6,) when nv == 1
            J = J.reshape(6, 1)
        return T, self.qmap.reduce(J, full)

    def frames(self, q, names=None, strict: bool | None = None) -> dict[str, np.ndarray]:
        """Poses (4, 4) in the world of every frame (or of ``names``) at ``q``."""
        q = self.qmap.expand(self.check_q(q, strict))
        fids = self._fids if names is None else {n: self.frame_id(n) for n in names}
        pin.framesForwardKinematics(self.model, self.data, q)
        return {name: self.data.oMf[fid].homogeneous for name, fid in fids.items()}

    def jacobian(
        self,
        q,
        frame: str | None = None,
        reference: str = "local_world_aligned",
        strict: bool | None = None,
    ) -> np.ndarray:
        """(6, nq) frame Jacobian, rows [v; omega] (Pinocchio's order).

        Args:
            q: Joint values (nq,), SI.
            frame: Frame name (None: :attr:`default_frame`).
            reference: ``local_world_aligned`` (v = d/dt of the frame origin,
                omega, both in world axes), ``local`` (both in the frame's
                axes) or ``world`` (spatial velocity: v of the point at the
                world origin moving with the frame, omega, world axes).
            strict: Out-of-limit values raise instead of warning.

        Raises:
            ReferenceNotFound: Unknown reference (a RobokinError).

        """
        try:  # as fk's
            if strict is None and self._inside(q):
                return self._jacobian(q, self._fid_of[frame], REFERENCES[reference])
        except (KeyError, ValueError, TypeError, AttributeError):
            pass
        ref, fid = self._ref(reference), self.frame_id(frame)  # checked in this order
        return self._jacobian(self.check_q(q, strict), fid, ref)

    def _ref(self, reference: str):
        """Pinocchio's reference frame of a name of :data:`REFERENCES` (else ReferenceNotFound)."""
        ref = REFERENCES.get(reference)
        if ref is None:
            raise ReferenceNotFound(
                f"unknown reference {reference!r}; valid: {', '.join(REFERENCES)}",
                source=self.source,
            )
        return ref

    # ------------------------------------------------------------------ operational space

    def operational(
        self,
        q,
        frame: str | None = None,
        representation: str = "zyz",
        strict: bool | None = None,
    ) -> np.ndarray:
        """Operational-space vector x = [Omega; p] (6,) of the notes, eq (84).

        Omega [rad] is ``zyz`` (phi, theta, psi; theta in [0, pi]) or ``rpy``
        (roll, pitch, yaw); p [m] the frame origin in the world. At a
        representation singularity Omega still describes the orientation,
        with phi = 0 (zyz) or yaw = 0 (rpy); see :mod:`robokin.kinematics.opspace`.
        """
        opspace.check_representation(representation, self.source)
        T = self._pose(self.check_q(q, strict), self.frame_id(frame))
        return np.concatenate([opspace.angles_from_R(T[:3, :3], representation), T[:3, 3]])

    x = operational

    def analytic_jacobian(
        self,
        q,
        frame: str | None = None,
        representation: str = "zyz",
        order: str = "p_omega",
        tol: float = opspace.SINGULAR_TOL,
        strict: bool | None = None,
    ) -> np.ndarray:
        """Analytical Jacobian J_A = diag(I, T(Omega)^-1) J_lwa, (6, nq).

        Args:
            q: Joint values (nq,), SI.
            frame: Frame name (None: :attr:`default_frame`).
            representation: ``zyz`` or ``rpy``.
            order: ``p_omega`` (rows [p; Omega], the CLI's ``--analytic``) or
                ``omega_p`` (rows [Omega; p], d x / d q for the notes' x).
            tol: |det T(Omega)| below which the representation is singular.
            strict: Out-of-limit values raise instead of warning.

        Raises:
            SingularityError: At a representation singularity (zyz: theta = 0
                or pi; rpy: pitch = +-pi/2).

        """
        opspace.check_representation(representation, self.source)
        if order not in ("p_omega", "omega_p"):
            raise ChoiceError(
                f"unknown row order {order!r}; valid: p_omega, omega_p", source=self.source
            )
        fid = self.frame_id(frame)
        q = self.check_q(q, strict)
        T = self._pose(q, fid)
        omega = opspace.angles_from_R(T[:3, :3], representation)
        Tinv = opspace.T_inverse(omega, representation, tol, source=self.source)
        J = self._jacobian(q, fid, _LWA)
        JA = np.vstack([J[:3], Tinv @ J[3:]])
        return JA if order == "p_omega" else np.vstack([JA[3:], JA[:3]])

    # ------------------------------------------------------------------ batch

    def chain(self, frame: str | None = None) -> Chain:
        """The world-to-frame product of ``frame`` as flat arrays (cached).

        Its ``column`` indexes q for an open chain, Pinocchio's full q for a
        closed chain (the output of ``qmap.tree_batch``). See
        :class:`~robokin.kinematics.tree.Chain`.

        Raises:
            RobokinError: A joint on the path is not a one-DoF revolute or
                prismatic joint driven by q.

        """
        fid = self.frame_id(frame)
        try:
            return self.qmap.tree.chain(fid)
        except RobokinError as err:
            raise RobokinError(err.what, source=self.source) from err

    @property
    def kinematic_model(self):
        """The frozen :class:`~robokin.kinematics.model.KinematicModel` of the tool chain (cached).

        Joint axes as lines at q = 0, fixed placements, tool placement, kinds,
        limits, and the DH table when known.
        """
        model = self.__dict__.get("_kinematic_model")
        if model is None:
            from robokin.kinematics.model import kinematic_model

            model = self._kinematic_model = kinematic_model(self)
        return model

    def fk_batch(
        self,
        Q,
        frame: str | None = None,
        engine: str = "auto",
        strict: bool | None = None,
        chunk: int = engines.CHUNK,
        continuous: bool = False,
        out: np.ndarray | None = None,
    ) -> np.ndarray:
        """Poses (N, 4, 4) of ``frame`` for configurations Q (N, nq).

        Args:
            Q: Configurations, one per row, SI.
            frame: Frame name (None: :attr:`default_frame`).
            engine: ``auto`` (numba if installed and N >= 2048, else numpy), ``numba``,
                ``numpy`` or ``pinocchio`` (a Python loop; the reference).
            strict: Out-of-limit rows raise instead of one warning.
            chunk: Rows per chunk of the numpy engine (bounds its temporaries).
            continuous: Closed chains: treat Q as a path, each row continuing
                from the previous row's assembly (rows solved one by one and
                posed by Pinocchio); otherwise every row is solved from the
                reference configuration, as :meth:`fk` does.
            out: A C-contiguous float64 (N, 4, 4) array to fill and return
                (reusing one spares the allocation and first touch of fresh
                memory, which costs about as much as the compiled FK itself).
                Without it, a large output takes the memory of an earlier
                output the caller has dropped, if any
                (:mod:`robokin.kinematics.buffers`).

        Raises:
            JointError: Q is not (N, nq), or has NaN/inf (or strict limits).
            EngineNotFound: Unknown engine (a ChoiceError listing the valid ones).
            OptionalDependencyError: ``engine="numba"`` without numba.
            ConvergenceError: A closed chain cannot close for some row.

        """
        rows = np.shape(Q)[0] if np.ndim(Q) else 0
        run = engines.engine_named(engine, rows, source=self.source)
        fid = self.frame_id(frame)
        Q = self.joints.as_batch(Q)
        strict = self.strict if strict is None else strict
        if continuous and self.qmap.closed:
            run = engines.fk_pinocchio
        joints = self.joints

        def poses(Qc: np.ndarray, out: np.ndarray) -> None:
            previous = None
            for k, q in enumerate(Qc):
                full = self.full_q(q, start=previous)
                previous = full if continuous and self.qmap.closed else None
                _forward(self.model, self.data, full)
                out[k] = _frame_placement(self.model, self.data, fid).homogeneous

        job = engines.BatchJob(
            chain=lambda: self.chain(frame),
            lower=joints.fast_lower,
            upper=joints.fast_upper,
            check=lambda Qc: joints.report_batch(Qc, *joints.count_bad(Qc), strict),
            report=lambda Qc, nonfinite, outside: joints.report_batch(
                Qc, nonfinite, outside, strict
            ),
            tree_batch=self.qmap.tree_batch,
            fused=self.qmap.tree_is_q,
            poses=poses,
            chunk=chunk,
        )
        if out is None:
            out = buffers.empty((len(Q), 4, 4))  # reuses the memory of freed outputs
        elif not (
            isinstance(out, np.ndarray)
            and out.dtype == np.float64
            and out.shape == (len(Q), 4, 4)
            and out.flags.c_contiguous
            and out.flags.writeable
        ):
            raise RobokinError(
                f"out must be a writeable C-contiguous float64 ({len(Q)}, 4, 4) array, got "
                f"{getattr(out, 'dtype', type(out).__name__)} {np.shape(out)}",
                source=self.source,
            )
        run(job, Q, out)
        return out

    def __repr__(self) -> str:
        kind = f", passive={self.passive_joints}" if self.qmap.closed else ""
        return f"{type(self).__name__}({self.name!r}, nq={self.nq}{kind}, source={self.source!r})"


__all__ = ["REFERENCES", "JointLimitWarning", "RobotModel"]
