"""The :class:`Robot`: a Pinocchio model and data behind the contract's API.

Joint vectors ``q`` are in SI units: [rad] for revolute joints, [m] for
prismatic ones. For a robot built from a DH table, q lists the active joints
in row order (row i's joint is the URDF joint ``joint_i``); for a foreign URDF,
q lists its one-DoF joints in Pinocchio's (depth-first) order, one angle per
continuous joint (Pinocchio stores those as cos/sin: :meth:`Robot.full_q`
expands). :attr:`Robot.joint_names` says which joint each entry drives.

Joint limits: a value outside ``[lower, upper]`` (by more than 1e-9) gives a
:class:`JointLimitWarning` by default and a :class:`~robokin.errors.JointError`
when ``strict=True`` (per robot, or per call). Wrong length, NaN or inf always
raise JointError.

Extension point for closed chains: a subclass overrides :meth:`full_q` (active
q -> the full Pinocchio q, solving the passive joints), :meth:`reduce_jacobian`
(full-model Jacobian -> columns of the active joints) and :meth:`fk_batch`, and
sets ``self._identity_q = False``.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin

from robokin.description.urdf import urdf_from_table
from robokin.dh.table import DHTable
from robokin.errors import DescriptionError, FrameNotFound, JointError, RobokinError
from robokin.kinematics import batch as _batch
from robokin.kinematics import opspace
from robokin.kinematics.opspace import ChoiceError, ReferenceNotFound
from robokin.sources import is_urdf, table_from_source

REFERENCES = {
    "world": pin.ReferenceFrame.WORLD,
    "local": pin.ReferenceFrame.LOCAL,
    "local_world_aligned": pin.ReferenceFrame.LOCAL_WORLD_ALIGNED,
}

_NDARRAY = np.ndarray
_forward = pin.forwardKinematics
_frame_placement = pin.updateFramePlacement
_frame_jacobian = pin.computeFrameJacobian
_F64 = np.dtype(np.float64)

#: Fast-path calls of fk/jacobian after which a robot uses numba's limit test.
COMPILED_CHECK_AFTER = 2000

#: Slack [rad or m] allowed on joint limits before warning/raising.
LIMIT_TOL = 1e-9


class JointLimitWarning(UserWarning):
    """A joint value lies outside its limits (raised as JointError when strict)."""


def _robot_class(cls: type, table: DHTable | None = None, urdf: str | None = None) -> type:
    """The class to build: a closed chain (table loops, URDF loop record) gets ClosedChainRobot."""
    from robokin.kinematics.closed_chain import robot_class_for  # imports this module

    return robot_class_for(cls, table=table, urdf=urdf)


class Robot:
    """A kinematic model: Pinocchio model + data, and the DH table if known.

    Attributes:
        model: The ``pinocchio.Model``.
        data: Its ``pinocchio.Data`` (scratch space, overwritten by every call).
        table: The DH table it was built from, or None for a foreign URDF.
        urdf: The URDF text.
        name: The robot name.
        source: Where it came from (catalog name or path), for error messages.
        strict: Whether out-of-limit joint values raise (True) or warn (False).
        joint_names: The joint driven by each entry of q.
        default_frame: ``tool0`` if the model has it, else its last body frame.

    """

    def __init__(
        self,
        urdf: str,
        table: DHTable | None = None,
        source: str | None = None,
        strict: bool = False,
    ):
        self.urdf = urdf
        self.table = table
        self.source = source
        self.strict = strict
        try:
            self.model = pin.buildModelFromXML(urdf)
        except Exception as err:  # Pinocchio raises RuntimeError/ValueError on bad URDF
            raise DescriptionError(f"Pinocchio cannot read the URDF: {err}", source=source) from err
        self.data = self.model.createData()
        self.name = table.name if table is not None else self.model.name
        self._setup_joints()
        self._setup_frames()
        self._in_limits = None  # None: count calls; False: Python test; else compiled
        self._fast_calls = 0
        self._chains: dict[int, _batch.Chain] = {}

    def _count_fast_call(self) -> None:
        """After COMPILED_CHECK_AFTER fast-path calls, switch to the compiled check.

        The per-call limit test in Python costs about as much as Pinocchio's FK;
        numba's is a fraction of it, but importing numba takes ~0.5 s, so only
        robots that are called many times switch (numba is the ``fast`` extra:
        without it the Python test stays).
        """
        self._fast_calls += 1
        if self._fast_calls < COMPILED_CHECK_AFTER:
            return
        self._in_limits = False
        if _batch.numba_available():
            from robokin.kinematics._numba_kernels import in_limits

            self._lo_arr, self._hi_arr = np.array(self._lol), np.array(self._hil)
            self._in_limits = in_limits

    # ------------------------------------------------------------------ building

    @classmethod
    def from_table(cls, table: DHTable, strict: bool = False) -> Robot:
        """Build from a DH table (via its xacro model and URDF)."""
        cls = _closed_chain_class(cls, table=table)  # issue 4: tables with loops
        klass = _robot_class(cls, table=table)
        return klass(
            urdf_from_table(table), table=table, source=table.source or table.name, strict=strict
        )

    @classmethod
    def from_urdf(cls, path: str | Path, strict: bool = False) -> Robot:
        """Build from any URDF file (also ones robokin did not write)."""
        path = Path(path)
        try:
            text = path.read_text(encoding="utf-8")
        except FileNotFoundError as err:
            raise DescriptionError("no such file", source=str(path)) from err
        except (OSError, UnicodeDecodeError) as err:
            raise DescriptionError(f"cannot read the file: {err}", source=str(path)) from err
        cls = _closed_chain_class(cls, urdf=text)  # issue 4: URDFs with <robokin_loop>
        return _robot_class(cls, urdf=text)(text, source=str(path), strict=strict)

    @classmethod
    def load(cls, source, strict: bool = False) -> Robot:
        """Build from a catalog name, a table file, a URDF file or a DHTable.

        ``robot.source`` (used in error messages) is then SOURCE as given.
        """
        if isinstance(source, DHTable):
            return cls.from_table(source, strict=strict)
        if is_urdf(source):
            return cls.from_urdf(source, strict=strict)
        robot = cls.from_table(table_from_source(source), strict=strict)
        robot.source = str(source)
        return robot

    def _setup_joints(self) -> None:
        """Map the entries of q to Pinocchio joints (idx_q, idx_v)."""
        m = self.model
        if self.table is not None:
            names = [f"joint_{i}" for i in self.table.active_rows]
            jids = []
            for name in names:
                if not m.existJointName(name):
                    raise DescriptionError(f"the URDF has no joint {name!r}", source=self.source)
                jids.append(m.getJointId(name))
            lower, upper = self.table.lower_limits(), self.table.upper_limits()
        else:
            jids, lower, upper = [], [], []
            for j in range(1, m.njoints):
                nq, nv = m.nqs[j], m.nvs[j]
                if nv == 0:  # mimic joints: driven by another joint
                    continue
                if nv != 1 or nq not in (1, 2):
                    raise DescriptionError(
                        f"joint {m.names[j]!r} ({m.joints[j].shortname()}) has {nv} DoF; "
                        "only revolute, continuous and prismatic joints are supported",
                        source=self.source,
                    )
                jids.append(j)
                if nq == 1:
                    lower.append(m.lowerPositionLimit[m.idx_qs[j]])
                    upper.append(m.upperPositionLimit[m.idx_qs[j]])
                else:  # continuous: one angle, no limits
                    lower.append(-np.inf)
                    upper.append(np.inf)
            names = [m.names[j] for j in jids]
        self.joint_names: list[str] = names
        self._jids = jids
        self._lower = np.asarray(lower, dtype=float)
        self._upper = np.asarray(upper, dtype=float)
        self._lol = (self._lower - LIMIT_TOL).tolist()
        self._hil = (self._upper + LIMIT_TOL).tolist()
        self._n = len(jids)
        self._shape = (self._n,)
        self._iq_scalar = np.array([m.idx_qs[j] for j in jids if m.nqs[j] == 1], dtype=int)
        self._col_scalar = np.array([k for k, j in enumerate(jids) if m.nqs[j] == 1], dtype=int)
        self._iq_circle = np.array([m.idx_qs[j] for j in jids if m.nqs[j] == 2], dtype=int)
        self._col_circle = np.array([k for k, j in enumerate(jids) if m.nqs[j] == 2], dtype=int)
        self._iv = np.array([m.idx_vs[j] for j in jids], dtype=int)
        self._q_neutral = pin.neutral(m)
        # q is Pinocchio's q as is: same order, no cos/sin joints, nothing else
        self._identity_q = (
            m.nq == self._n
            and len(self._iq_circle) == 0
            and np.array_equal(self._iq_scalar, np.arange(self._n))
        )
        self._identity_v = m.nv == self._n and np.array_equal(self._iv, np.arange(self._n))
        self._column_of_joint = {j: k for k, j in enumerate(jids)}

    def _setup_frames(self) -> None:
        self._fids: dict[str, int] = {}
        for i, f in enumerate(self.model.frames):
            if i > 0 and f.name not in self._fids:
                self._fids[f.name] = i
        if "tool0" in self._fids:
            self.default_frame = "tool0"
        else:
            bodies = [f.name for f in self.model.frames if f.type == pin.FrameType.BODY]
            self.default_frame = bodies[-1] if bodies else self.model.frames[-1].name

    # ------------------------------------------------------------------ joints and frames

    @property
    def nq(self) -> int:
        """Number of joint values in q (active joints)."""
        return self._n

    @property
    def lower(self) -> np.ndarray:
        """Lower joint limits (nq,) [rad or m] (-inf for a continuous joint)."""
        return self._lower.copy()

    @property
    def upper(self) -> np.ndarray:
        """Upper joint limits (nq,) [rad or m] (+inf for a continuous joint)."""
        return self._upper.copy()

    @property
    def frame_names(self) -> list[str]:
        """Names of every frame of the model (without Pinocchio's ``universe``)."""
        return list(self._fids)

    def frame_id(self, frame: str | None = None) -> int:
        """Pinocchio id of a frame; raises FrameNotFound listing the valid ones."""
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
            JointError: Wrong length, NaN/inf, or (strict) a value out of limits.

        """
        try:
            q = np.array(q, dtype=float).reshape(-1)
        except (TypeError, ValueError) as err:
            raise JointError(f"joint values must be numbers: {err}", source=self.source) from err
        if q.shape != self._shape:
            raise JointError(
                f"expected {self._n} joint values ({', '.join(self.joint_names)}), got {q.size}",
                source=self.source,
            )
        if not np.all(np.isfinite(q)):
            bad = [self.joint_names[k] for k in np.flatnonzero(~np.isfinite(q))]
            raise JointError(
                f"joint values must be finite; not finite: {', '.join(bad)}", source=self.source
            )
        outside = np.flatnonzero((q < self._lower - LIMIT_TOL) | (q > self._upper + LIMIT_TOL))
        if outside.size:
            parts = [
                f"{self.joint_names[k]} = {q[k]:.6g} not in [{self._lower[k]:.6g}, "
                f"{self._upper[k]:.6g}]"
                for k in outside
            ]
            self._limit_violation("; ".join(parts), strict)
        return q

    def _limit_violation(self, what: str, strict: bool | None) -> None:
        if self.strict if strict is None else strict:
            raise JointError(f"outside the joint limits: {what}", source=self.source)
        warnings.warn(
            f"{self.source}: outside the joint limits: {what}", JointLimitWarning, stacklevel=4
        )

    def _q(self, q) -> np.ndarray:
        """Fast path of check_q: a float64 (nq,) array inside the limits passes as is.

        Kept to a few cheap calls (the per-call overhead of ``fk`` matters): one
        chained comparison per joint (False for NaN too); anything else, or any
        doubt, goes through :meth:`check_q`. ``fk`` inlines the same test.
        """
        if q.__class__ is _NDARRAY and q.dtype is _F64 and q.shape == self._shape:
            for v, a, b in zip(q.tolist(), self._lol, self._hil):  # noqa: B905 (same length)
                if not a <= v <= b:
                    return self.check_q(q)
            return q
        return self.check_q(q)

    def full_q(self, q: np.ndarray) -> np.ndarray:
        """Expand a (checked) active q (nq,) into Pinocchio's configuration (model.nq,).

        Continuous joints become (cos, sin); a closed-chain subclass also solves
        the passive joints here.
        """
        if self._identity_q:
            return q
        full = self._q_neutral.copy()
        full[self._iq_scalar] = q[self._col_scalar]
        if len(self._iq_circle):
            angles = q[self._col_circle]
            full[self._iq_circle] = np.cos(angles)
            full[self._iq_circle + 1] = np.sin(angles)
        return full

    def reduce_jacobian(self, J_full: np.ndarray, q_full: np.ndarray) -> np.ndarray:
        """Columns of a full-model Jacobian (6, model.nv) for the entries of q."""
        return J_full[:, self._iv]

    # ------------------------------------------------------------------ kinematics

    def fk(self, q, frame: str | None = "tool0", strict: bool | None = None) -> np.ndarray:
        """(4, 4) pose of ``frame`` in the world (``base_link``) at ``q``.

        Args:
            q: Joint values (nq,), SI.
            frame: Frame name (default ``tool0``; None: :attr:`default_frame`).
            strict: Out-of-limit values raise instead of warning.

        """
        fid = self._fids.get(frame)
        if fid is None:
            fid = self.frame_id(frame)
        q = self._model_q(q, strict)
        model, data = self.model, self.data
        _forward(model, data, q)
        return _frame_placement(model, data, fid).homogeneous

    def _model_q(self, q, strict: bool | None) -> np.ndarray:
        """Check q (fast path for a float64 vector of the right shape) and expand it.

        The hot path of :meth:`fk` and :meth:`jacobian`: a plain range test of
        every value (which also catches NaN), compiled after a warm-up, and the
        full validation of :meth:`check_q` only when that test fails.
        """
        if (
            strict is None
            and q.__class__ is _NDARRAY
            and q.dtype is _F64
            and q.shape == self._shape
        ):
            ok = self._in_limits
            if ok:
                if not ok(q, self._lo_arr, self._hi_arr):
                    q = self.check_q(q)
            else:
                for v, a, b in zip(q.tolist(), self._lol, self._hil):  # noqa: B905
                    if not a <= v <= b:
                        q = self.check_q(q)
                        break
                if ok is None:
                    self._count_fast_call()
        else:
            q = self.check_q(q, strict)
        return q if self._identity_q else self.full_q(q)

    def _pose(self, q: np.ndarray, fid: int) -> np.ndarray:
        """(4, 4) pose of frame ``fid`` at an already checked q."""
        pin.forwardKinematics(self.model, self.data, self.full_q(q))
        return pin.updateFramePlacement(self.model, self.data, fid).homogeneous

    def _jacobian(self, q: np.ndarray, fid: int, ref) -> np.ndarray:
        """(6, nq) Jacobian of frame ``fid`` at an already checked q."""
        q = self.full_q(q)
        J = pin.computeFrameJacobian(self.model, self.data, q, fid, ref)
        if J.ndim == 1 or J.shape[1] != self.model.nv:
            J = J.reshape(6, self.model.nv)
        return J if self._identity_v else self.reduce_jacobian(J, q)

    def frames(self, q, names=None, strict: bool | None = None) -> dict[str, np.ndarray]:
        """Poses (4, 4) in the world of every frame (or of ``names``) at ``q``."""
        q = self.full_q(self.check_q(q, strict))
        fids = self._fids if names is None else {n: self.frame_id(n) for n in names}
        pin.framesForwardKinematics(self.model, self.data, q)
        return {name: self.data.oMf[fid].homogeneous for name, fid in fids.items()}

    def jacobian(
        self,
        q,
        frame: str | None = "tool0",
        reference: str = "local_world_aligned",
        strict: bool | None = None,
    ) -> np.ndarray:
        """(6, nq) frame Jacobian, rows [v; omega] (Pinocchio's order).

        Args:
            q: Joint values (nq,), SI.
            frame: Frame name.
            reference: ``local_world_aligned`` (v = d/dt of the frame origin,
                omega, both in world axes), ``local`` (both in the frame's
                axes) or ``world`` (spatial velocity: v of the point at the
                world origin moving with the frame, omega, world axes).
            strict: Out-of-limit values raise instead of warning.

        Raises:
            ReferenceNotFound: Unknown reference (a RobokinError).

        """
        ref = REFERENCES.get(reference)
        if ref is None:
            raise ReferenceNotFound(
                f"unknown reference {reference!r}; valid: {', '.join(REFERENCES)}",
                source=self.source,
            )
        fid = self._fids.get(frame)
        if fid is None:
            fid = self.frame_id(frame)
        q = self._model_q(q, strict)
        model, data = self.model, self.data
        J = _frame_jacobian(model, data, q, fid, ref)
        if J.ndim == 1:  # Pinocchio returns (6,) when nv == 1
            J = J.reshape(6, 1)
        if not self._identity_v:
            J = self.reduce_jacobian(J, q)
        return J

    # ------------------------------------------------------------------ operational space

    def operational(
        self,
        q,
        frame: str | None = "tool0",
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
        frame: str | None = "tool0",
        representation: str = "zyz",
        order: str = "p_omega",
        tol: float = opspace.SINGULAR_TOL,
        strict: bool | None = None,
    ) -> np.ndarray:
        """Analytical Jacobian J_A = diag(I, T(Omega)^-1) J_lwa, (6, nq).

        Args:
            q: Joint values (nq,), SI.
            frame: Frame name.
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
        J = self._jacobian(q, fid, REFERENCES["local_world_aligned"])
        JA = np.vstack([J[:3], Tinv @ J[3:]])
        return JA if order == "p_omega" else np.vstack([JA[3:], JA[:3]])

    # ------------------------------------------------------------------ batch

    def chain(self, frame: str | None = "tool0") -> _batch.Chain:
        """The world-to-frame product of ``frame`` as flat arrays (cached)."""
        fid = self.frame_id(frame)
        if fid not in self._chains:
            try:
                self._chains[fid] = _batch.chain_from_model(self.model, fid, self._column_of_joint)
            except (KeyError, ValueError) as err:
                raise RobokinError(
                    f"batch FK cannot follow the chain of {frame!r}: {err}", source=self.source
                ) from err
        return self._chains[fid]

    def _as_Q(self, Q) -> np.ndarray:
        """Q as a C-contiguous float (N, nq) array (shape checked, values not)."""
        try:
            Q = np.ascontiguousarray(Q, dtype=np.float64)
        except (TypeError, ValueError) as err:
            raise JointError(f"joint values must be numbers: {err}", source=self.source) from err
        if Q.ndim != 2 or Q.shape[1] != self._n:
            raise JointError(
                f"expected an (N, {self._n}) array of configurations, got shape {Q.shape}",
                source=self.source,
            )
        return Q

    def _report_Q(self, Q: np.ndarray, nonfinite: int, outside: int, strict: bool | None):
        if nonfinite:
            row = int(np.flatnonzero(~np.isfinite(Q).all(axis=1))[0])
            raise JointError(
                f"{nonfinite} configuration(s) with NaN/inf, first at row {row}",
                source=self.source,
            )
        if outside:
            self._limit_violation(f"{outside} of {len(Q)} configurations", strict)

    def check_Q(self, Q, strict: bool | None = None) -> np.ndarray:
        """Validate many configurations Q (N, nq); returns a C-contiguous float array.

        Raises:
            JointError: Not (N, nq), NaN/inf, or (strict) values out of limits
                (otherwise one JointLimitWarning for all rows).

        """
        Q = self._as_Q(Q)
        bad = _batch.count_bad(Q, self._lower - LIMIT_TOL, self._upper + LIMIT_TOL)
        self._report_Q(Q, *bad, strict)
        return Q

    def fk_batch(
        self,
        Q,
        frame: str | None = "tool0",
        engine: str = "auto",
        strict: bool | None = None,
        chunk: int = _batch.CHUNK,
    ) -> np.ndarray:
        """Poses (N, 4, 4) of ``frame`` for configurations Q (N, nq).

        Args:
            Q: Configurations, one per row, SI.
            frame: Frame name.
            engine: ``auto`` (numba if installed and N >= 2048, else numpy), ``numba``,
                ``numpy`` or ``pinocchio`` (a Python loop; the reference).
            strict: Out-of-limit rows raise instead of one warning.
            chunk: Rows per chunk of the numpy engine (bounds its temporaries).

        Raises:
            JointError: Q is not (N, nq), or has NaN/inf (or strict limits).
            OptionalDependencyError: ``engine="numba"`` without numba.

        """
        if engine not in _batch.ENGINES:
            raise ChoiceError(
                f"unknown engine {engine!r}; valid: {', '.join(_batch.ENGINES)}", source=self.source
            )
        fid = self.frame_id(frame)
        if engine == "auto":
            big = np.shape(Q)[0] >= _batch.AUTO_NUMBA_MIN if np.ndim(Q) else False
            engine = "numba" if big and _batch.numba_available() else "numpy"
        if engine == "numba":  # checks the input in the same compiled pass
            Q = self._as_Q(Q)
            chain = self.chain(frame)
            out = np.empty((len(Q), 4, 4))
            bad = _batch.fk_numba(Q, chain, out, self._lower - LIMIT_TOL, self._upper + LIMIT_TOL)
            self._report_Q(Q, *bad, strict)
            return out
        Q = self.check_Q(Q, strict)
        out = np.empty((len(Q), 4, 4))
        if engine == "pinocchio":
            for k, q in enumerate(Q):
                pin.forwardKinematics(self.model, self.data, self.full_q(q))
                out[k] = pin.updateFramePlacement(self.model, self.data, fid).homogeneous
            return out
        return _batch.fk_numpy(Q, self.chain(frame), out, chunk=max(1, int(chunk)))

    def __repr__(self) -> str:
        return f"Robot({self.name!r}, nq={self.nq}, source={self.source!r})"

    # ------------------------------------------------------------ inverse kinematics (issue 12)

    def ik(self, T, frame: str | None = None, q0=None, task: str = "pose", **options):
        """Numerical IK of ``frame`` for one target T (4, 4): :func:`robokin.ik.ik`."""
        from robokin.ik import ik

        return ik(self, T, frame, q0, task, **options)

    def ik_batch(self, Ts, frame: str | None = None, q0=None, task: str = "pose", **options):
        """Numerical IK for targets Ts (N, 4, 4): :func:`robokin.ik.ik_batch`."""
        from robokin.ik import ik_batch

        return ik_batch(self, Ts, frame, q0, task, **options)

    def ik_all(self, T, frame: str | None = None, task: str = "pose"):
        """Every closed-form solution inside the limits: :func:`robokin.ik.ik_all`."""
        from robokin.ik import ik_all

        return ik_all(self, T, frame, task)


def _closed_chain_class(cls: type, table: DHTable | None = None, urdf: str | None = None) -> type:
    """``ClosedChainRobot`` for a closed chain (table loops, URDF loop record), else ``cls``."""
    from robokin.kinematics.closed_chain import robot_class_for

    return robot_class_for(cls, table=table, urdf=urdf)
