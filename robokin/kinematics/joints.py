"""The joint map of a robot: which Pinocchio joint each entry of q drives, and the q checks.

A :class:`JointMap` is frozen: names, Pinocchio joint ids, limits, q/v
indices and the continuous (cos/sin) columns are fixed when the robot is
built. Its checks are the only place joint values are validated:

- :meth:`JointMap.check` (one vector) and :meth:`JointMap.check_batch`
  (N rows): wrong shape, NaN/inf and ``|q| > MAX_ABS_Q`` raise
  :class:`~robokin.errors.JointError`; a value outside ``[lower, upper]``
  (by more than LIMIT_TOL) warns (:class:`JointLimitWarning`) or, strict,
  raises.
- :attr:`JointMap.inside`: the fast test of the per-call hot paths
  (:mod:`robokin.kinematics.fastpath`): True only for a float vector of the
  right length inside the limits and the bound; anything else goes through
  :meth:`check`.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from robokin.errors import DescriptionError, JointError
from robokin.kinematics.fastpath import inside_function

#: Slack [rad or m] allowed on joint limits before warning/raising.
LIMIT_TOL = 1e-9
#: Largest |q| [rad or m] accepted for any joint, limits or not (continuous joints
#: included): beyond ~9e15 a float64 angle does not even resolve 1 rad, and it
#: bounds the work of iterative solvers (loop closure) whatever q is.
MAX_ABS_Q = 1e15
#: Rows per chunk of the numpy checks (bounds their temporaries).
CHUNK = 32768
#: From this many rows on, batch checks use numba when it is installed.
COMPILED_CHECK_MIN = 2048


class JointLimitWarning(UserWarning):
    """A joint value lies outside its limits (raised as JointError when strict)."""


@dataclass(frozen=True)
class JointMap:
    """Entries of q -> Pinocchio joints, with their limits.

    Attributes:
        names: Joint driven by each entry of q.
        ids: Pinocchio joint ids (same order).
        lower: Lower limits (nq,) [rad or m] (-inf for a continuous joint).
        upper: Upper limits (nq,) [rad or m] (+inf for a continuous joint).
        idx_q: Index of each joint in Pinocchio's configuration vector.
        idx_v: Index of each joint in Pinocchio's velocity vector.
        continuous: Whether each joint is stored by Pinocchio as (cos, sin).
        source: Robot source, for error messages.

    """

    names: tuple[str, ...]
    ids: tuple[int, ...]
    lower: np.ndarray
    upper: np.ndarray
    idx_q: np.ndarray
    idx_v: np.ndarray
    continuous: np.ndarray
    source: str | None = None
    inside: Callable[[np.ndarray], bool] = field(init=False, repr=False, compare=False)
    fast_lower: np.ndarray = field(init=False, repr=False, compare=False)
    fast_upper: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        for name in ("lower", "upper", "idx_q", "idx_v", "continuous"):
            value = np.array(getattr(self, name))
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        lo = np.maximum(self.lower - LIMIT_TOL, -MAX_ABS_Q)
        hi = np.minimum(self.upper + LIMIT_TOL, MAX_ABS_Q)
        lo.setflags(write=False)
        hi.setflags(write=False)
        object.__setattr__(self, "fast_lower", lo)
        object.__setattr__(self, "fast_upper", hi)
        object.__setattr__(self, "inside", inside_function(lo.tolist(), hi.tolist()))

    def __reduce__(self):
        fields = ("names", "ids", "lower", "upper", "idx_q", "idx_v", "continuous", "source")
        return (JointMap, tuple(getattr(self, f) for f in fields))

    # ------------------------------------------------------------------ building

    @classmethod
    def of_joints(
        cls,
        model: pin.Model,
        names: list[str],
        lower=None,
        upper=None,
        source: str | None = None,
    ) -> JointMap:
        """The map of the named joints (limits from the model unless given)."""
        ids = []
        for name in names:
            if not model.existJointName(name):
                raise DescriptionError(f"the URDF has no joint {name!r}", source=source)
            ids.append(model.getJointId(name))
        for j in ids:
            _check_one_dof(model, j, source)
        if lower is None or upper is None:
            lower, upper = _model_limits(model, ids)
        return cls(
            names=tuple(names),
            ids=tuple(ids),
            lower=np.asarray(lower, dtype=float),
            upper=np.asarray(upper, dtype=float),
            idx_q=np.array([model.idx_qs[j] for j in ids], dtype=int),
            idx_v=np.array([model.idx_vs[j] for j in ids], dtype=int),
            continuous=np.array([model.nqs[j] == 2 for j in ids], dtype=bool),
            source=source,
        )

    @classmethod
    def of_model(cls, model: pin.Model, source: str | None = None, skip=()) -> JointMap:
        """Every one-DoF joint in Pinocchio's order (mimic joints and ``skip`` left out)."""
        names = []
        for j in range(1, model.njoints):
            if model.nvs[j] == 0 or model.names[j] in skip:  # mimic joints: driven by another
                continue
            _check_one_dof(model, j, source)
            names.append(model.names[j])
        return cls.of_joints(model, names, source=source)

    # ------------------------------------------------------------------ properties

    @property
    def n(self) -> int:
        """Number of entries of q."""
        return len(self.names)

    # ------------------------------------------------------------------ checks

    def check(self, q, strict: bool = False) -> np.ndarray:
        """Validate a joint vector and return it as a float array (nq,).

        Args:
            q: Joint values, SI ([rad] revolute, [m] prismatic).
            strict: Raise on out-of-limit values; otherwise a JointLimitWarning.

        Raises:
            JointError: Wrong length, NaN/inf, |q| > MAX_ABS_Q or (strict) a
                value out of limits; ``joints`` and ``values`` name them.

        """
        try:
            q = np.array(q, dtype=float).reshape(-1)
        except (TypeError, ValueError) as err:
            raise JointError(f"joint values must be numbers: {err}", source=self.source) from err
        if q.shape != (self.n,):
            raise JointError(
                f"expected {self.n} joint values ({', '.join(self.names)}), got {q.size}",
                source=self.source,
                values=q,
            )
        bad = np.flatnonzero(~np.isfinite(q))
        if bad.size:
            raise JointError(
                f"joint values must be finite; not finite: {self._list(bad)}",
                source=self.source,
                joints=[self.names[k] for k in bad],
                values=q[bad],
            )
        self._check_bound(q[None, :], 0)
        outside = np.flatnonzero((q < self.lower - LIMIT_TOL) | (q > self.upper + LIMIT_TOL))
        if outside.size:
            parts = [
                f"{self.names[k]} = {q[k]:.6g} not in [{self.lower[k]:.6g}, {self.upper[k]:.6g}]"
                for k in outside
            ]
            self._limit_violation(
                "; ".join(parts),
                strict,
                joints=[self.names[k] for k in outside],
                values=q[outside],
                lower=self.lower[outside],
                upper=self.upper[outside],
            )
        return q

    def as_batch(self, Q) -> np.ndarray:
        """Q as a C-contiguous float (N, nq) array (shape checked, values not)."""
        try:
            Q = np.ascontiguousarray(Q, dtype=np.float64)
        except (TypeError, ValueError) as err:
            raise JointError(f"joint values must be numbers: {err}", source=self.source) from err
        if Q.ndim != 2 or Q.shape[1] != self.n:
            raise JointError(
                f"expected an (N, {self.n}) array of configurations, got shape {Q.shape}",
                source=self.source,
            )
        return Q

    def count_bad(self, Q: np.ndarray) -> tuple[int, int]:
        """(rows with NaN/inf, finite rows outside the fast bounds) of a float (N, nq) Q."""
        lo, hi = self.fast_lower, self.fast_upper
        if len(Q) >= COMPILED_CHECK_MIN:
            from robokin.kinematics import engines

            if engines.use_numba(len(Q), "count_bad"):
                nonfinite, outside = engines.numba_kernels().count_bad(Q, lo, hi)
                return int(nonfinite), int(outside)
        nonfinite = outside = 0
        for start in range(0, len(Q), CHUNK):
            Qc = Q[start : start + CHUNK]
            finite = np.isfinite(Qc).all(axis=1)
            nonfinite += int((~finite).sum())
            inside = ((Qc >= lo) & (Qc <= hi)).all(axis=1)
            outside += int((finite & ~inside).sum())
        return nonfinite, outside

    def report_batch(self, Q: np.ndarray, nonfinite: int, outside: int, strict: bool) -> None:
        """Raise or warn for the counts of :meth:`count_bad` (nothing if both are 0)."""
        if nonfinite:
            row = int(np.flatnonzero(~np.isfinite(Q).all(axis=1))[0])
            cols = np.flatnonzero(~np.isfinite(Q[row]))
            raise JointError(
                f"{nonfinite} configuration(s) with NaN/inf, first at row {row}",
                source=self.source,
                joints=[self.names[k] for k in cols],
                values=Q[row, cols],
            )
        if outside:
            self._check_bound(Q, 0)
            self._limit_violation(f"{outside} of {len(Q)} configurations", strict)

    def check_batch(self, Q, strict: bool = False) -> np.ndarray:
        """Validate configurations Q (N, nq); returns a C-contiguous float array.

        Raises:
            JointError: Not (N, nq), NaN/inf, |q| > MAX_ABS_Q, or (strict)
                values out of limits (otherwise one JointLimitWarning for all rows).

        """
        Q = self.as_batch(Q)
        self.report_batch(Q, *self.count_bad(Q), strict)
        return Q

    # ------------------------------------------------------------------ helpers

    def _list(self, columns) -> str:
        return ", ".join(self.names[k] for k in columns)

    def _check_bound(self, Q: np.ndarray, first_row: int) -> None:
        huge = np.abs(Q) > MAX_ABS_Q
        if not huge.any():
            return
        row = int(np.flatnonzero(huge.any(axis=1))[0])
        cols = np.flatnonzero(huge[row])
        where = f" (row {first_row + row})" if len(Q) > 1 else ""
        values = ", ".join(f"{self.names[k]} = {Q[row, k]:.6g}" for k in cols)
        raise JointError(
            f"joint values beyond +-{MAX_ABS_Q:g} rad or m{where}: {values}",
            source=self.source,
            joints=[self.names[k] for k in cols],
            values=Q[row, cols],
        )

    def _limit_violation(self, what: str, strict: bool, **data) -> None:
        if strict:
            raise JointError(f"outside the joint limits: {what}", source=self.source, **data)
        warnings.warn(
            f"{self.source}: outside the joint limits: {what}", JointLimitWarning, stacklevel=4
        )


def _check_one_dof(model: pin.Model, j: int, source: str | None) -> None:
    nq, nv = model.nqs[j], model.nvs[j]
    if nv != 1 or nq not in (1, 2):
        raise DescriptionError(
            f"joint {model.names[j]!r} ({model.joints[j].shortname()}) has {nv} DoF; "
            "only revolute, continuous and prismatic joints are supported",
            source=source,
        )


def _model_limits(model: pin.Model, ids) -> tuple[list[float], list[float]]:
    lower, upper = [], []
    for j in ids:
        if model.nqs[j] == 1:
            lower.append(model.lowerPositionLimit[model.idx_qs[j]])
            upper.append(model.upperPositionLimit[model.idx_qs[j]])
        else:  # continuous: one angle, no limits
            lower.append(-np.inf)
            upper.append(np.inf)
    return lower, upper


__all__ = ["CHUNK", "LIMIT_TOL", "MAX_ABS_Q", "JointLimitWarning", "JointMap"]
