"""Calibrating a URDF sub-chain from marker measurements.

1. Registration (closed form, before anything is judged): the measurement
   frame by Kabsch/Horn on the nominal model's predicted marker points against
   the measured ones, alternated with the markers' positions in the tip link by
   linear least squares (each a global minimum given the other), from the
   markers at the tip origin.
2. Identifiability at the registered start, counting equations (measured
   coordinates), not poses: the whitened Jacobian's columns are chosen by
   pivoted Gram-Schmidt (frame, markers and offsets first); a column within
   ``rank_tol`` of the span of the kept ones is held and named as one the
   data cannot separate.
3. Levenberg-Marquardt on the kept parameters (the analytic Jacobian of
   :mod:`robokin.calibration.chain_jacobian`), the frame re-centred after
   every step.
4. Judgement: the fitted residual RMS per coordinate against the noise
   sigma; far above (``FAR_ABOVE`` times) is a failed fit, reported as such.

A URDF cannot hold a load-dependent deflection, so when the fit estimates
joint compliances (``elasticity``) the URDF is written from
:func:`geometry_fit`, the same fit without them.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from robokin.calibration.chain import ChainModel, apply_fix_free
from robokin.calibration.chain_jacobian import marker_jacobian
from robokin.calibration.chain_select import (
    orientation_measured,
    rigid_groups,
    sequential_selection,
    tip_origin_candidates,
)
from robokin.calibration.identifiability import _structural
from robokin.calibration.marker_file import MarkerData
from robokin.calibration.registration import register_points
from robokin.calibration.threads import single_threaded
from robokin.dh.transforms import T_from_xyz_rpy

FAR_ABOVE = 20.0  # residual RMS per coordinate above this many noise sigmas: the fit failed


def register(
    model: ChainModel, theta: np.ndarray, data: MarkerData, fit_frame: bool, fit_markers: bool
) -> tuple[np.ndarray, np.ndarray]:
    """Closed-form first registration: (T_meas_base (4, 4), markers (K, 3)).

    See :func:`robokin.calibration.registration.register_points`.
    """
    T_tip = model.tip_poses(theta, data.Q)
    return register_points(T_tip, model.marker_points(theta), data.Y, fit_frame, fit_markers)


@dataclass
class ChainFit:
    """What :func:`fit_chain` found (see :func:`chain_report`)."""

    model: ChainModel
    theta: np.ndarray
    T_meas_base: np.ndarray
    kept: np.ndarray
    held: dict
    covariance: np.ndarray
    rms_before: dict
    rms_registered: dict
    rms_after: dict
    noise_sigma: float
    sigma: float
    iterations: int
    converged: bool
    message: str
    groups: tuple[str, ...]
    candidates: np.ndarray
    equations: int
    warnings: list[str] = field(default_factory=list)
    theta_registered: np.ndarray | None = None
    T_registered: np.ndarray | None = None
    Q: np.ndarray | None = None  # the fitting data's joint values (l, n)

    @property
    def elastic(self) -> bool:
        """Whether a joint compliance was estimated."""
        sl = self.model.sl_elastic
        return bool(np.any((self.kept >= sl.start) & (self.kept < sl.stop)))

    def calibrated(self):
        """This fit as a :class:`~robokin.calibration.chain_use.CalibratedChain`.

        It gives the poses at given joint readings, the gravity deflection included.
        """
        from robokin.calibration.chain_use import CalibratedChain

        return CalibratedChain(self.model, self.theta.copy(), self.T_meas_base.copy())

    @property
    def failed(self) -> bool:
        """Whether the fitted residual (per coordinate) stays far above the noise sigma."""
        return not self.rms_after["overall"] / np.sqrt(3.0) <= FAR_ABOVE * self.sigma


def rms(model, theta, F, data: MarkerData) -> dict:
    """RMS position error [m] per marker and overall (over measured markers)."""
    r = data.Y - model.predict(theta, F, data.Q)
    out = {}
    for k, name in enumerate(model.markers):
        e = r[:, k][np.isfinite(r[:, k]).all(axis=1)]
        sq = np.nansum(r[:, k] ** 2, axis=1)[np.isfinite(r[:, k]).any(axis=1)]
        out[name] = float(np.sqrt(np.mean(sq))) if sq.size else None
        del e
    sq = np.nansum(r**2, axis=2)[np.isfinite(r).any(axis=2)]
    out["overall"] = float(np.sqrt(np.mean(sq)))
    return out


def pose_errors(model, theta, F, data: MarkerData) -> np.ndarray:
    """RMS over the measured markers of each pose's position error (l,) [m]."""
    r = data.Y - model.predict(theta, F, data.Q)
    sq, seen = np.nansum(r**2, axis=2), np.isfinite(r).any(axis=2)
    return np.sqrt(np.sum(sq * seen, axis=1) / np.maximum(seen.sum(axis=1), 1))


def _residuals(model, theta, F, data, w, prior=None):
    r = ((data.Y - model.predict(theta, F, data.Q)) * w[:, None, None])[data.observed]
    if prior is None:
        return r
    return np.concatenate([r, -theta[prior[0]] / prior[1]])


def _jacobian(model, theta, F, data, w, cols, prior=None):
    """d(prediction)/d(theta[cols]), whitened, on the measured rows (then the prior rows)."""
    cols = np.asarray(cols, int)
    _, D = marker_jacobian(model, theta, F, data.Q)
    J = (D[..., cols] * w[:, None, None, None])[data.observed]
    if prior is None:
        return J
    Jp = np.zeros((len(prior[0]), cols.size))
    where = {int(j): c for c, j in enumerate(cols)}
    for r, j in enumerate(prior[0]):
        if int(j) in where:
            Jp[r, where[int(j)]] = 1.0 / prior[1][r]
    return np.vstack([J, Jp])


def _recentre(model, theta, F):
    d = theta[model.sl_frame]
    F = T_from_xyz_rpy(d[:3], d[3:]) @ F
    theta = theta.copy()
    theta[model.sl_frame] = 0.0
    return theta, F


@single_threaded
def fit_chain(
    model: ChainModel,
    data: MarkerData,
    groups: tuple[str, ...],
    sigma: float = 1e-3,
    max_iter: int = 100,
    rank_tol: float = 1e-6,
    prior: tuple[float, float] | None = None,
    fix=(),
    free=(),
) -> ChainFit:
    """Register, select the identifiable parameters, and fit (see the module docstring).

    Args:
        model: The chain (its markers named as in ``data``).
        data: Fitting data.
        groups: Parameter groups to estimate (``placements``, ``offsets``,
            ``frame``, ``markers``); the frame and markers are added when the
            file does not fix them.
        sigma: Position noise std [m] of a coordinate (rows with a ``sigma``
            column use theirs).
        max_iter: LM iterations at most.
        rank_tol: Relative tolerance of the structural identifiability test.
        prior: Optional (length [m], angle [rad]) prior std of the placement
            corrections and offsets (a Gaussian prior: ridge regularisation
            towards the nominal URDF); None: no prior.
        fix: Parameter names held at nominal whatever the groups.
        free: Parameter names estimated besides the groups.
    """
    groups = tuple(groups)
    warnings = []
    if not data.known_frame and "frame" not in groups:
        groups += ("frame",)
    if data.known_markers is None and "markers" not in groups:
        groups += ("markers",)
    theta = np.zeros(model.size)
    if data.known_markers is not None:
        theta[model.sl_markers] = data.known_markers.reshape(-1)
    w = 1.0 / (data.sigma if data.sigma is not None else np.full(data.n, sigma))
    before = rms(model, theta, np.eye(4), data)
    F, m = register(model, theta, data, "frame" in groups, "markers" in groups)
    theta[model.sl_markers] = m.reshape(-1)
    registered = rms(model, theta, F, data)
    theta0, F0 = theta.copy(), F.copy()
    full = "full_params" in groups
    mask = model.mask(groups + (("placements",) if full else ()))
    if full:  # FIGAROH's level: only the placements the tip origin determines
        place = np.zeros(model.size, bool)
        place[model.sl_place] = True
        mask &= ~place | np.isin(np.arange(model.size), tip_origin_candidates(model))
    candidates = apply_fix_free(mask, model.names, fix, free)
    cand = np.flatnonzero(candidates)
    J = _jacobian(model, theta, F, data, w, cand)
    Jfull = np.zeros((J.shape[0], model.size))
    Jfull[:, cand] = J
    if full:
        first = [j for j in cand if model.parameters[j].group in ("frame", "markers")]
        rest = [j for j in cand if j not in set(first)]
        kept_l, dependent = sequential_selection(Jfull, first, rest)
        dead = []
    else:
        prefer = [j for j in cand if model.parameters[j].group != "placements"]
        kept_l, dead, dependent, _ = _structural(Jfull, cand, rank_tol, prefer)
    kept = np.array(kept_l, int)
    held = {int(j): "no effect" for j in dead} | {int(j): "dependent" for j in dependent}
    pri = None
    if prior is not None:
        idx = np.array(
            [j for j in kept if model.parameters[j].group in ("placements", "offsets")], int
        )
        size = np.array([prior[0] if model.parameters[j].unit == "m" else prior[1] for j in idx])
        pri = (idx, size)
    lam, it, converged, message = 1e-3, 0, False, ""
    r = _residuals(model, theta, F, data, w, pri)
    cost = float(r @ r)
    while it < max_iter and kept.size:
        it += 1
        J = _jacobian(model, theta, F, data, w, kept, pri)
        g = J.T @ r
        H = J.T @ J
        D = np.diag(H).copy()
        D[D == 0] = 1.0
        accepted = False
        while lam < 1e12:
            step = np.linalg.solve(H + lam * np.diag(D), g)
            trial = theta.copy()
            trial[kept] += step
            trial, F_t = _recentre(model, trial, F)
            r_t = _residuals(model, trial, F_t, data, w, pri)
            cost_t = float(r_t @ r_t)
            if np.isfinite(cost_t) and cost_t < cost:
                accepted = True
                break
            lam *= 10.0
        if not accepted:
            converged, message = True, "at the minimum: no step lowers the cost"
            break
        drop = cost - cost_t
        theta, F, r, cost = trial, F_t, r_t, cost_t
        lam = max(lam / 10.0, 1e-9)
        if drop <= 1e-10 * (1.0 + cost):
            converged, message = True, "the cost no longer decreases"
            break
    else:
        if kept.size:
            message = f"not converged after {max_iter} iterations"
        else:
            converged, message = True, "no identifiable parameter"
    m_eq, p = data.equations, kept.size
    scale2 = cost / (m_eq - p) if m_eq > p else float("nan")
    if kept.size:
        J = _jacobian(model, theta, F, data, w, kept, pri)
        cov = scale2 * np.linalg.pinv(J.T @ J)
    else:
        cov = np.zeros((0, 0))
    noise = float(np.sqrt(scale2)) / float(np.mean(w)) if np.isfinite(scale2) else float("nan")
    return ChainFit(
        model=model,
        theta=theta,
        T_meas_base=F,
        kept=kept,
        held=held,
        covariance=cov,
        rms_before=before,
        rms_registered=registered,
        rms_after=rms(model, theta, F, data),
        noise_sigma=noise,
        sigma=float(np.median(1.0 / w)),
        iterations=it,
        converged=converged,
        message=message,
        groups=groups,
        candidates=candidates,
        equations=m_eq,
        warnings=warnings,
        theta_registered=theta0,
        T_registered=F0,
        Q=data.Q,
    )


def geometry_fit(fit: ChainFit, data: MarkerData, options: dict) -> ChainFit:
    """``fit`` itself, or when it estimated compliances a rigid fit of the same data.

    The geometry a URDF can hold: joint origins and zeros only (the gravity
    deflection cannot be written into a URDF, and the zero-load geometry of
    an elastic fit is not the best rigid approximation). Its groups are
    :func:`~robokin.calibration.chain_select.rigid_groups`: the fit's without
    ``elasticity``, at the ``full_params`` level when the data do not measure
    the tip's orientation (one or two markers, or markers on a line).

    Args:
        fit: A fit of ``data``.
        data: Its fitting data.
        options: The keyword arguments of that :func:`fit_chain` call.
    """
    if not fit.elastic:
        return fit
    markers = fit.model.marker_points(fit.theta)
    seen = orientation_measured(markers, data.observed, fit.sigma)
    return fit_chain(fit.model, data, rigid_groups(fit.groups, seen), **options)
