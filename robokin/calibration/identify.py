"""Identification: weighted residuals, noise-aware identifiability, robust LM.

Residual of pose j (notes eq 88-89, Delta x = x_measured - k(gamma)):
    r_p = p_meas - p_model                       [m]
    r_R = log(R_meas R_model^T)                  [rad], rotation vector in base_link
(the orientation error lives on SO(3) through the log map, never as Euler
angle differences). Each row is divided by its noise sigma (position
``sigma_position`` [m], orientation ``sigma_orientation`` [rad]), so metres and
radians enter the cost as multiples of their own noise.

Solver: Gauss-Newton on the kept, column-scaled parameters with
Levenberg-Marquardt damping (step = V diag(s / (s^2 + lambda)) U^T r).
Converged when an accepted step moves the whitened predictions by at most
``STAT_TOL`` times the residual scale (a hundredth of a standard deviation of
the estimate in any direction) or ``xtol * (1 + ||r||)`` (noise-free data), or
when no damped step lowers the cost and the undamped step is as small.

Identifiability: :mod:`robokin.calibration.identifiability`; robust losses:
:mod:`robokin.calibration.robust`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from robokin.calibration.identifiability import (  # noqa: F401 - re-exported
    COLUMN_ZERO_TOL,
    Identifiability,
    Plausible,
    compact,
    describe,
    select_identifiable,
    structural_count,
    structural_set,
)
from robokin.calibration.jacobian import phi_analytic, phi_rebuild
from robokin.calibration.measurements import Measurements
from robokin.calibration.model import ParamModel
from robokin.calibration.robust import (
    LOSSES,
    OUTLIER_C,
    inliers,
    objective,
    pose_weights,
    robust_scale,
)
from robokin.errors import ChoiceError
from robokin.spatial import log3

STAT_TOL = 1e-2  # converged: a step below this fraction of one standard deviation
MAX_ROUNDS = 4  # solves with re-selection of the identifiable set


@dataclass
class Weights:
    """Measurement noise used as weights.

    Attributes:
        position: Position noise sigma [m] (per coordinate).
        orientation: Orientation noise sigma [rad] (per rotation-vector component).
    """

    position: float = 1e-4
    orientation: float = 1e-4


def residuals(
    model: ParamModel, gamma: np.ndarray, meas: Measurements, T_tool: np.ndarray | None = None
) -> np.ndarray:
    """Unweighted residuals (l, k): [p_meas - p; log(R_meas R^T)] per pose."""
    if T_tool is None:
        T_tool = model.tool_poses(gamma, meas.Q)
    r_p = meas.p - T_tool[:, :3, 3]
    if not meas.has_orientation:
        return r_p
    r_R = log3(meas.R @ np.transpose(T_tool[:, :3, :3], (0, 2, 1)))
    return np.hstack([r_p, r_R])


def whitening(meas: Measurements, weights: Weights) -> np.ndarray:
    """Per-row factors (k,) that divide each residual row by its sigma."""
    w = [1.0 / weights.position] * 3
    if meas.has_orientation:
        w += [1.0 / weights.orientation] * 3
    return np.array(w)


def jacobian(
    model: ParamModel, gamma: np.ndarray, meas: Measurements, method: str = "analytic", columns=None
):
    """Phi (l, k, P) and the tool poses at ``gamma`` (``analytic`` or ``fd``).

    ``columns`` limits the (slow) ``fd`` method to those parameters.
    """
    if method == "analytic":
        return phi_analytic(model, gamma, meas.Q, meas.has_orientation)
    if method == "fd":
        return (
            phi_rebuild(model, gamma, meas.Q, meas.has_orientation, columns),
            model.tool_poses(gamma, meas.Q),
        )
    raise ChoiceError(f"unknown jacobian method {method!r}; valid: analytic, fd")


@dataclass
class Solution:
    """Output of :func:`solve`.

    Attributes:
        gamma: Estimated parameter vector.
        identifiability: At the estimate.
        iterations: Gauss-Newton iterations taken (Phi evaluations), all solves.
        converged: Whether the stopping criterion was met.
        cost_history: Whitened sum of squares after each iteration.
        covariance: Covariance (len(kept), len(kept)) of the kept parameters.
        residual_sigma_scale: sqrt(chi^2 / (m - p)): 1 when the weights match the noise.
        message: How the iteration ended.
        loss: ``l2``, ``huber`` or ``cauchy``.
        outliers: Indices (0-based) of the poses the robust loss rejected.
        inliers: Boolean mask (l,) of the poses used for the covariance.
    """

    gamma: np.ndarray
    identifiability: Identifiability
    iterations: int
    converged: bool
    cost_history: list[float]
    covariance: np.ndarray
    residual_sigma_scale: float
    message: str
    loss: str = "l2"
    outliers: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    inliers: np.ndarray | None = None


@dataclass
class _Fit:
    gamma: np.ndarray
    iterations: int
    converged: bool
    message: str
    history: list[float]
    scale: float  # robust scale of the whitened residuals at the end


def _lm(model, meas, gamma, kept, w, loss, mask, max_iter, xtol, ftol, jac, lam=1e-4) -> _Fit:
    """Damped Gauss-Newton on the ``kept`` parameters, reweighted for a robust loss."""
    c = OUTLIER_C[meas.rows_per_pose]
    m_in = max(int(mask.sum()) * meas.rows_per_pose - len(kept), 1)

    def whitened(g):
        return residuals(model, g, meas) * w

    gamma = gamma.copy()
    r = whitened(gamma)
    history, message, converged, it = [], "", False, 0
    scale = robust_scale(r[mask]) if loss != "l2" else 1.0
    while it < max_iter:
        it += 1
        Phi, _ = jac(gamma)
        u = np.linalg.norm(r, axis=1) / scale
        sq = np.sqrt(pose_weights(u, loss, c) * mask)
        J = (Phi[:, :, kept] * w[None, :, None] * sq[:, None, None]).reshape(-1, len(kept))
        rr = (r * sq[:, None]).reshape(-1)
        obj = objective(u[mask], loss, c)
        history.append(float(np.sum(r[mask] ** 2)))
        colscale = np.linalg.norm(J, axis=0)
        colscale[colscale == 0] = 1.0
        S, c_small = compact(J / colscale, rr)  # SVD of the small R factor of [J rr]
        Ur, s, Vt = np.linalg.svd(S, full_matrices=False)
        g = Ur.T @ c_small
        sigma = float(np.sqrt(np.sum(rr**2) / m_in))  # residual scale (whitened)
        small = max(xtol * (1.0 + float(np.linalg.norm(rr))), STAT_TOL * sigma)
        accepted = False
        while lam <= 1e12:
            dz = Vt.T @ ((s / (s**2 + lam)) * g)
            trial = gamma.copy()
            trial[kept] += dz / colscale
            r_new = whitened(trial)
            obj_new = objective(np.linalg.norm(r_new, axis=1)[mask] / scale, loss, c)
            if np.isfinite(obj_new) and obj_new < obj:
                accepted = True
                break
            lam *= 10.0
        if not accepted:
            if float(np.linalg.norm(g)) <= max(small, 1e-6 * (1.0 + np.linalg.norm(rr))):
                converged, message = True, "at the minimum: no step lowers the cost"
            else:
                message = (
                    "no step lowers the cost although the linear model predicts one "
                    "(damping exhausted): the residuals are not smooth in the parameters"
                )
            break
        change = float(np.linalg.norm((s**2 / (s**2 + lam)) * g))  # ||J dz||
        drop = obj - obj_new
        gamma, r = trial, r_new
        lam = max(lam / 10.0, 1e-12)
        if loss != "l2":
            scale = robust_scale(r[mask])
        if change <= small:
            converged, message = True, "step below a hundredth of a standard deviation"
            break
        if loss == "l2" and drop <= ftol * sigma**2:
            converged, message = True, "cost reduction below tolerance"
            break
    else:
        message = (
            f"not converged after {max_iter} iterations: the last step still moved the "
            f"predictions by {change / max(sigma, 1e-300):.3g} standard deviations "
            f"(residual scale {sigma:.3g} x the weights)"
        )
    history.append(float(np.sum(r[mask] ** 2)))
    return _Fit(gamma, it, converged, message, history, scale)


def solve(
    model: ParamModel,
    meas: Measurements,
    candidates: np.ndarray,
    weights: Weights,
    gamma0: np.ndarray | None = None,
    max_iter: int = 100,
    rank_tol: float = 1e-8,
    xtol: float = 1e-9,
    ftol: float = 1e-4,
    method: str = "analytic",
    prior: np.ndarray | None = None,
    loss: str = "l2",
    prefer=None,
) -> Solution:
    """Weighted, noise-aware Gauss-Newton / LM identification (notes eq 90, iterated).

    Args:
        model: The parameterised model.
        meas: Fitting data.
        candidates: Mask of the parameters that may be estimated.
        weights: Noise sigmas used as weights.
        gamma0: Start (default the nominal parameters); held parameters stay there.
        max_iter: Gauss-Newton iterations per solve at most.
        rank_tol: Structural identifiability tolerance (relative).
        xtol: Step tolerance for noise-free data (relative to 1 + ||r||).
        ftol: Cost-reduction tolerance in units of the residual variance.
        method: Phi by ``analytic`` or ``fd``.
        prior: Plausible parameter errors (P,) for the noise test, or None
            for the structural test only.
        loss: ``l2``, ``huber`` or ``cauchy``.
        prefer: Parameter indices kept before the others where candidates
            depend on each other (the first selection; later ones keep the
            previous set first).
    """
    if loss not in LOSSES:
        from robokin.errors import RobokinError

        raise RobokinError(f"unknown loss {loss!r}; valid: {', '.join(LOSSES)}", source="--loss")
    cache: dict = {}

    def jac(g):  # the last Phi, reused while gamma has not moved
        key = g.tobytes()
        if key not in cache:
            cache.clear()
            cache[key] = jacobian(model, g, meas, method, np.flatnonzero(candidates))
        return cache[key]

    start = model.gamma0.copy() if gamma0 is None else np.array(gamma0, dtype=float)
    gamma = start.copy()
    w = whitening(meas, weights)
    k = meas.rows_per_pose
    mask = np.ones(meas.n, bool)
    noise_scale, kept_prev, seen = 1.0, None, []
    iterations, history, fit = 0, [], None
    for _ in range(MAX_ROUNDS):
        Phi, _ = jac(gamma)
        Phi_w = (Phi * w[None, :, None])[mask].reshape(-1, model.size)
        r_w = (residuals(model, gamma, meas) * w)[mask].reshape(-1)
        S, c_small = compact(Phi_w, r_w)  # one QR serves the selection (and the end)
        selected_at = (gamma.copy(), mask.copy(), S)
        ident = select_identifiable(
            S,
            candidates,
            int(mask.sum()),
            rank_tol,
            prefer if kept_prev is None else kept_prev,
            prior,
            noise_scale,
            r_w=c_small,
            delta=gamma - start,
            rows=Phi_w.shape[0],
        )
        kept = ident.kept
        if fit is not None and set(kept.tolist()) == set(kept_prev.tolist()):
            break
        if any(set(kept.tolist()) == s for s in seen):  # a cycle: keep the last solve
            kept = kept_prev
            break
        seen.append(set(kept.tolist()))
        gamma[ident.held] = start[ident.held]
        if kept.size == 0:
            fit = _Fit(gamma, 0, True, "no identifiable parameter", [], 1.0)
            kept_prev = kept
            break
        fit = _lm(  # a later round starts near the minimum: hardly any damping
            model,
            meas,
            gamma,
            kept,
            w,
            loss,
            np.ones(meas.n, bool),
            max_iter,
            xtol,
            ftol,
            jac,
            1e-4 if fit is None else 1e-10,
        )
        iterations += fit.iterations
        history += fit.history
        gamma = fit.gamma
        if loss != "l2":  # outliers, then least squares on the other poses
            r = residuals(model, gamma, meas) * w
            mask = np.linalg.norm(r, axis=1) / fit.scale <= OUTLIER_C[k]
            for _ in range(3):
                polish = _lm(
                    model, meas, gamma, kept, w, "l2", mask, max_iter, xtol, ftol, jac, 1e-10
                )
                iterations += polish.iterations
                history += polish.history
                gamma = polish.gamma
                new_mask = inliers(residuals(model, gamma, meas) * w, mask, kept.size)
                if np.array_equal(new_mask, mask):
                    break
                mask = new_mask
            fit = _Fit(
                gamma,
                fit.iterations,
                fit.converged and polish.converged,
                fit.message if not fit.converged else polish.message,
                [],
                fit.scale,
            )
        r = residuals(model, gamma, meas) * w
        dof = max(int(mask.sum()) * k - kept.size, 1)
        noise_scale = float(np.sqrt(np.sum(r[mask] ** 2) / dof))
        kept_prev = kept
        if not fit.converged:  # re-selecting around an unconverged estimate means nothing
            break

    if np.array_equal(selected_at[0], gamma) and np.array_equal(selected_at[1], mask):
        S = selected_at[2]  # Phi has not moved since the last selection
    else:
        Phi, _ = jac(gamma)
        S = compact((Phi * w[None, :, None])[mask].reshape(-1, model.size))[0]
    r = residuals(model, gamma, meas) * w
    m, p = int(mask.sum()) * k, kept_prev.size
    scale2 = float(np.sum(r[mask] ** 2)) / (m - p) if m > p else float("nan")
    ident = describe(
        S,
        candidates,
        kept_prev.tolist(),
        int(mask.sum()),
        rank_tol,
        math.sqrt(scale2) if math.isfinite(scale2) else 1.0,
        ident.reasons,
    )
    if p:
        Jk = S[:, ident.kept]
        colscale = np.linalg.norm(Jk, axis=0)
        _, s, Vt = np.linalg.svd(Jk / colscale, full_matrices=False)
        cov = scale2 * ((Vt.T / s**2) @ Vt) / np.outer(colscale, colscale)
    else:
        cov = np.zeros((0, 0))
    return Solution(
        gamma=gamma,
        identifiability=ident,
        iterations=iterations,
        converged=fit.converged,
        cost_history=history,
        covariance=cov,
        residual_sigma_scale=float(np.sqrt(scale2)),
        message=fit.message,
        loss=loss,
        outliers=np.flatnonzero(~mask),
        inliers=mask,
    )
