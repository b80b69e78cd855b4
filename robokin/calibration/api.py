"""``calibrate(table, measurements)``: the calibration as one call."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from robokin.calibration.identify import (
    Plausible,
    Solution,
    Weights,
    residuals,
    solve,
    structural_set,
)
from robokin.calibration.jacobian import phi_analytic
from robokin.calibration.measurements import Measurements
from robokin.calibration.model import ParamModel, hayati_rows, parallel_axes, parse_identify
from robokin.calibration.threads import single_threaded
from robokin.dh.table import DHTable
from robokin.errors import ConvergenceError, MeasurementError

STRUCTURE_POSES = 200
PARALLEL_TOL = 1e-2


def errors(
    model: ParamModel, gamma: np.ndarray, meas: Measurements, poses=None
) -> dict[str, float]:
    """RMS over poses of the position error norm [m] (and rotation angle [rad]).

    ``poses``: a boolean mask or indices of the poses to include (default all).
    """
    r = residuals(model, gamma, meas)
    if poses is not None:
        r = r[poses]
    out = {
        "position_rms": float(np.sqrt(np.mean(np.sum(r[:, :3] ** 2, axis=1)))),
        "position_max": float(np.max(np.linalg.norm(r[:, :3], axis=1))),
    }
    if meas.has_orientation:
        out["orientation_rms"] = float(np.sqrt(np.mean(np.sum(r[:, 3:] ** 2, axis=1))))
    return out


def structural_identifiable(
    model: ParamModel,
    candidates: np.ndarray,
    orientation: bool,
    weights: Weights,
    rank_tol: float = 1e-8,
    seed: int = 0,
    prefer=None,
) -> np.ndarray:
    """Identifiable parameters at the nominal model for many random configurations.

    Their number is what a well-spread data set identifies; the measurement
    count is checked against it before solving.
    """
    rng = np.random.default_rng(seed)
    t = model.table
    Q = rng.uniform(t.lower_limits(), t.upper_limits(), (STRUCTURE_POSES, t.nq))
    Phi_w = _whitened_phi(model, Q, orientation, weights)
    return structural_set(Phi_w, candidates, rank_tol, prefer)


def _whitened_phi(model: ParamModel, Q: np.ndarray, orientation: bool, weights: Weights):
    """Phi at the nominal parameters, rows divided by their noise sigma, stacked (m, P)."""
    Phi, _ = phi_analytic(model, model.gamma0, Q, orientation)
    w = np.array(
        [1 / weights.position] * 3 + ([1 / weights.orientation] * 3 if orientation else [])
    )
    return (Phi * w[None, :, None]).reshape(-1, model.size)


def poses_identifiable(
    model: ParamModel,
    candidates: np.ndarray,
    meas: Measurements,
    weights: Weights,
    rank_tol: float = 1e-8,
    prefer=None,
) -> np.ndarray:
    """Candidates the stacked Jacobian at the measured poses determines (full rank)."""
    Phi_w = _whitened_phi(model, meas.Q, meas.has_orientation, weights)
    return structural_set(Phi_w, candidates, rank_tol, prefer)


def _extrapolation(model, gamma, meas: Measurements, held: Measurements) -> list[str]:
    """A warning when held-out poses have a joint outside the fitting data's range."""
    from robokin.calibration.measurements import outside_ranges

    names = [f"q{k}" for k in range(1, meas.Q.shape[1] + 1)]
    mask, joints = outside_ranges(meas.Q, held.Q, names)
    if not mask.any():
        return []
    e = np.linalg.norm(residuals(model, gamma, held)[:, :3], axis=1)
    where = "" if mask.all() else f", {np.sqrt(np.mean(e[~mask] ** 2)):.3g} m on the others"
    return [
        f"{int(mask.sum())} of {held.n} validation poses lie outside the joint ranges of the "
        f"fitting data ({', '.join(joints)}): the model extrapolates there (position "
        f"error {np.sqrt(np.mean(e[mask] ** 2)):.3g} m RMS there{where})"
    ]


@dataclass
class CalibrationResult:
    """What :func:`calibrate` found.

    Attributes:
        table: The calibrated table (same name, convention, rows, limits).
        nominal: The nominal table.
        model: The parameterised model.
        solution: Solver output (estimate, identifiability, covariance, ...).
        identify: The parameter groups that were candidates.
        candidates: Boolean mask over the parameter vector.
        fit_before: Errors of the nominal model on the fitting data.
        fit_after: Errors of the calibrated model on the fitting data.
        validate_before: The same on held-out data (or None).
        validate_after: The same on held-out data (or None).
        noise_sigma: Estimated noise: {"position": m, "orientation": rad}.
        warnings: Human-readable warnings (parallel axes, held parameters...).
        weights: The noise sigmas used as weights.
        measurements: Number of fitting poses.
        parameterization: ``auto``, ``dh`` or ``hayati`` (as asked).
        hayati: Rows calibrated with beta instead of d.
        plausible: The plausible errors used by the identifiability test.
        pose_quality: Observability of the fitting poses and of random ones.
        by_construction: Candidates no data can separate from the others (the
            model's structure makes them redundant): held, and not a warning.
    """

    table: DHTable
    nominal: DHTable
    model: ParamModel
    solution: Solution
    identify: tuple[str, ...]
    candidates: np.ndarray
    fit_before: dict
    fit_after: dict
    validate_before: dict | None
    validate_after: dict | None
    noise_sigma: dict
    weights: Weights
    measurements: int
    warnings: list[str] = field(default_factory=list)
    parameterization: str = "auto"
    hayati: tuple[int, ...] = ()
    plausible: Plausible = field(default_factory=Plausible)
    pose_quality: dict | None = None
    by_construction: tuple[str, ...] = ()

    @property
    def converged(self) -> bool:
        """Whether the solver met its stopping criterion."""
        return self.solution.converged

    @property
    def identifiable(self) -> list[str]:
        """Names of the estimated parameters."""
        return [self.model.names[j] for j in self.solution.identifiability.kept]

    @property
    def unidentifiable(self) -> list[str]:
        """Names of the candidate parameters held at nominal."""
        return [self.model.names[j] for j in self.solution.identifiability.held]

    def report(self) -> dict:
        """The JSON report (see docs/calibration.md)."""
        from robokin.calibration.report import report_from_result

        return report_from_result(self)


@single_threaded
def calibrate(
    table: DHTable,
    measurements: Measurements,
    identify="dh",
    weights: Weights | None = None,
    validate: Measurements | None = None,
    max_iter: int = 50,
    rank_tol: float = 1e-8,
    method: str = "analytic",
    strict: bool = False,
    parameterization: str = "auto",
    loss: str = "l2",
    plausible: Plausible | None = None,
    criterion: str = "O1",
    fix=(),
    free=(),
    prefer=(),
) -> CalibrationResult:
    """Identify DH (and base/tool) errors from measured tool poses.

    Args:
        table: Nominal table (serial chain or tree; closed chains raise TableError).
        measurements: Fitting data (position-only or full pose).
        identify: Groups to estimate: ``"dh"``, ``"base"``, ``"tool"`` (comma
            text or sequence).
        weights: Noise sigmas used as weights (default 1e-4 m, 1e-4 rad).
        validate: Held-out data: errors before/after are reported.
        max_iter: Gauss-Newton iterations at most.
        rank_tol: Relative tolerance of the identifiability test.
        method: Phi by ``analytic`` (default) or ``fd`` (finite differences
            through rebuilt URDF models; slow, for checking).
        strict: Raise ConvergenceError instead of returning converged=False.
        parameterization: ``auto`` (default: beta instead of d for nearly
            parallel consecutive axes), ``dh`` (never) or ``hayati`` (every
            consecutive pair within 45 degrees of parallel); see
            :func:`~robokin.calibration.model.hayati_rows`.
        loss: ``l2`` (default), ``huber`` or ``cauchy`` (gross outliers).
        plausible: Plausible parameter errors for the identifiability test
            (default :class:`Plausible`).
        criterion: Observability index reported for the poses against random
            ones (``O1``, ``O3`` or ``D``).
        fix: Parameter names (``d_1``, ``base.z``) held at nominal whatever the groups.
        free: Parameter names estimated besides the groups.
        prefer: Groups (``base``, ``tool``) whose parameters are estimated
            before the DH parameters they cannot be told apart from (a marker
            file's unknown measurement frame and marker: the dependent DH
            parameters are then held at nominal).

    Raises:
        MeasurementError: Data do not match the table, or fewer poses than
            identifiable parameters.
        ConvergenceError: With ``strict``, when the solver did not converge.
    """
    model = ParamModel(table)
    groups = parse_identify(identify)
    hayati = hayati_rows(table, parameterization)
    weights = weights or Weights()
    plausible = plausible or Plausible()
    for name, meas in (("measurements", measurements), ("validation data", validate)):
        if meas is not None and meas.nq != table.nq:
            raise MeasurementError(
                f"{meas.nq} joint columns, but the table has {table.nq} active joints",
                source=meas.source,
                where=name,
            )
    from robokin.calibration.chain import apply_fix_free

    candidates = apply_fix_free(model.candidates(groups, hayati), model.names, fix, free)
    first = [j for j, p in enumerate(model.parameters) if p.group in prefer] or None
    structural = structural_identifiable(
        model, candidates, measurements.has_orientation, weights, rank_tol, prefer=first
    )
    at_poses = poses_identifiable(model, candidates, measurements, weights, rank_tol, first)
    equations = measurements.n * measurements.rows_per_pose
    if at_poses.size == 0 or equations <= at_poses.size:
        raise MeasurementError(
            f"{measurements.n} poses give {equations} equations, not enough for the "
            f"{at_poses.size} parameters they determine ({','.join(groups)}): give more poses",
            source=measurements.source,
        )
    missing = sorted(set(structural.tolist()) - set(at_poses.tolist()))
    sol = solve(
        model,
        measurements,
        candidates,
        weights,
        max_iter=max_iter,
        rank_tol=rank_tol,
        method=method,
        prior=plausible.vector(model),
        loss=loss,
        prefer=first,
    )
    if strict and not sol.converged:
        raise ConvergenceError(
            f"calibration did not converge: {sol.message}", source=measurements.source
        )
    calibrated = model.table_from_gamma(sol.gamma)
    warnings = [
        f"joint axes of rows {i} and {j} are (nearly) parallel (angle {angle:.3g} rad): "
        f"standard DH parameters are ill-conditioned there (d_{j} and the common normal "
        "are not unique); a real misalignment about the common-normal axis cannot be "
        "represented: use --parameterization auto or hayati (beta instead of d)"
        for i, j, angle in parallel_axes(table, PARALLEL_TOL)
        if (i if table.convention == "dh" else j) not in hayati
    ]
    if not sol.converged:
        warnings.append(f"not converged: {sol.message}")
    ident = sol.identifiability
    if missing:
        names = ", ".join(model.names[j] for j in missing[:12])
        more = f" and {len(missing) - 12} more" if len(missing) > 12 else ""
        warnings.append(
            f"these poses cannot separate {len(missing)} parameter(s) that other poses "
            f"would determine ({names}{more}): held at nominal; measure more, or more "
            "varied, poses (robokin plan-poses)"
        )
    never = set(np.flatnonzero(candidates).tolist()) - set(structural.tolist())
    by_data = [j for j in ident.held.tolist() if j not in never and j not in set(missing)]
    if by_data:
        held = ", ".join(model.names[j] for j in by_data)
        warnings.append(
            f"these data do not determine {held} better than their plausible error "
            "(--plausible): held at nominal"
        )
    if sol.outliers.size:
        warnings.append(
            f"{sol.outliers.size} outlier poses rejected by the {loss} loss: "
            + ", ".join(str(int(j) + 1) for j in sol.outliers[:20])
            + (" ..." if sol.outliers.size > 20 else "")
        )
    if validate is not None:
        warnings += _extrapolation(model, sol.gamma, measurements, validate)
    # estimated noise (inlier poses): split the degrees of freedom in proportion to the rows
    inl = sol.inliers
    r = residuals(model, sol.gamma, measurements)[inl]
    k = measurements.rows_per_pose
    m, p = r.size, ident.kept.size
    noise = {}
    dof = (m - p) / m if m > p else float("nan")
    n_in = len(r)
    noise["position"] = float(np.sqrt(np.sum(r[:, :3] ** 2) / (3 * n_in * dof)))
    if k == 6:
        noise["orientation"] = float(np.sqrt(np.sum(r[:, 3:] ** 2) / (3 * n_in * dof)))
    from robokin.calibration.planning import pose_quality

    quality = pose_quality(model, measurements, structural, weights, plausible, criterion)
    return CalibrationResult(
        table=calibrated,
        nominal=table,
        model=model,
        solution=sol,
        identify=groups,
        candidates=candidates,
        fit_before=errors(model, model.gamma0, measurements),
        fit_after=errors(model, sol.gamma, measurements, inl),
        validate_before=None if validate is None else errors(model, model.gamma0, validate),
        validate_after=None if validate is None else errors(model, sol.gamma, validate),
        noise_sigma=noise,
        weights=weights,
        measurements=measurements.n,
        warnings=warnings,
        parameterization=parameterization,
        hayati=hayati,
        plausible=plausible,
        pose_quality=quality,
        by_construction=tuple(model.names[j] for j in sorted(never)),
    )
