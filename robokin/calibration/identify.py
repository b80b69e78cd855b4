"""Identification: weighted residuals, identifiability, Gauss-Newton / LM.

Residual of pose j (notes eq 88-89, Delta x = x_measured - k(gamma)):
    r_p = p_meas - p_model                       [m]
    r_R = log(R_meas R_model^T)                  [rad], rotation vector in base_link
(the orientation error lives on SO(3) through the log map, never as Euler
angle differences). Each row is divided by its noise sigma (position
``sigma_position`` [m], orientation ``sigma_orientation`` [rad]), so metres and
radians enter the cost as multiples of their own noise and the weighted
least squares solution is the maximum-likelihood one for Gaussian noise.

Identifiability (:func:`select_identifiable`), at the current estimate:
  1. a candidate column of the whitened Phi whose norm is below
     ``1e-10 * max column norm`` does not move the measured quantities at all;
  2. the remaining columns are scaled to unit norm (so metres and radians are
     comparable) and taken in the order of the parameter vector
     ([a, alpha, d, theta] over rows, then base, then tool): a column that lies
     within ``rank_tol`` (relative) of the span of the columns already kept is
     a combination of them and is held at its nominal value. Later
     parameters are the ones held: e.g. for consecutive parallel axes the
     second row's d, and base/tool components redundant with DH parameters.
  The selection is repeated at every iteration (the linearisation point
  moves: a parameter without first-order effect at the nominal geometry, e.g.
  theta_6 while a_6 = 0, can act at the estimate); the columns kept in the
  previous iteration are pivoted first, so a parameter once estimated stays
  estimated, and a held parameter stays at its nominal value. Held
  parameters are reported by name.
  The numerical rank of the scaled matrix (SVD, singular values above
  ``rank_tol * s_max``) is reported next to the count kept.

Solver (:func:`solve`): Gauss-Newton on the kept, column-scaled columns with
Levenberg-Marquardt damping (step = V diag(s / (s^2 + lambda)) U^T r; lambda
divided by 10 after an accepted step, multiplied by 10 and the step retried
after a rejected one). Stopping: converged when an accepted step changes the
whitened predictions by ``||J dz|| <= xtol * (1 + ||r||)`` (xtol = 1e-9), or
lowers the whitened cost F by less than ``ftol * F / (m - p)`` (ftol = 0.01:
a hundredth of the residual variance, i.e. the fit moves by about a tenth of a
standard deviation; with noisy data the estimate is then statistically
converged even if weakly identifiable parameters still creep along a flat
valley; with noise-free data F / (m - p) is tiny and this test only fires at
rounding level), or when no damped step lowers the cost although the undamped Gauss-Newton step
would change the predictions by less than ``1e-6 * (1 + ||r||)`` (the cost is
at its minimum to rounding). Otherwise, after ``max_iter`` iterations or
``lambda > 1e12``, ``converged`` is False.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from robokin.calibration.jacobian import log3_batch, phi_analytic, phi_rebuild
from robokin.calibration.measurements import Measurements
from robokin.calibration.model import ParamModel

COLUMN_ZERO_TOL = 1e-10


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
    r_R = log3_batch(meas.R @ np.transpose(T_tool[:, :3, :3], (0, 2, 1)))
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
    raise ValueError(f"unknown jacobian method {method!r}; valid: analytic, fd")


@dataclass
class Identifiability:
    """Which candidate parameters the data determine, and how well.

    Attributes:
        kept: Indices (into the parameter vector) estimated.
        held: Candidate indices held at their value (not identifiable).
        rank: Numerical rank of the column-scaled candidate matrix (SVD).
        singular_values: Of the column-scaled kept columns, descending.
        condition_number: s_max / s_min of the kept columns.
        min_singular_value: s_min (column-scaled, dimensionless).
        noise_amplification: s_min^2 / s_max (Nahvi and Hollerbach's O4).
        observability: (prod s)^(1/r) / sqrt(l) (Borm and Menq's O1).
    """

    kept: np.ndarray
    held: np.ndarray
    rank: int
    singular_values: np.ndarray = field(repr=False)
    condition_number: float
    min_singular_value: float
    noise_amplification: float
    observability: float


def select_identifiable(
    Phi_w: np.ndarray,
    candidates: np.ndarray,
    n_poses: int,
    rank_tol: float = 1e-8,
    prefer=None,
) -> Identifiability:
    """Split the candidates of a whitened Phi (m, P) into kept and held columns.

    See the module docstring for the rules. Columns in ``prefer`` (those kept
    in the previous iteration) are pivoted first, so that a parameter once
    estimated is not swapped for an equivalent one later.
    """
    cand = np.flatnonzero(candidates)
    norms = np.linalg.norm(Phi_w[:, cand], axis=0)
    top = norms.max() if norms.size else 0.0
    live_mask = norms > COLUMN_ZERO_TOL * top if top > 0 else np.zeros(cand.size, bool)
    live = cand[live_mask]
    # Gram-Schmidt with column pivoting on the unit-norm columns: take the column
    # farthest from the span of those already kept (ties: the earlier one)
    V = Phi_w[:, live] / norms[live_mask]
    kept: list[int] = []
    preferred = set() if prefer is None else {int(j) for j in prefer}
    first = [c for c in range(live.size) if int(live[c]) in preferred]
    for pool in (first, [c for c in range(live.size) if c not in first]):
        remaining = list(pool)
        while remaining:
            res = np.linalg.norm(V[:, remaining], axis=0)
            k = int(np.argmax(res >= res.max() * (1 - 1e-12)))
            if res[k] <= rank_tol:
                break
            col = remaining.pop(k)
            b = V[:, col] / res[k]
            kept.append(int(live[col]))
            rest = [c for c in range(live.size) if int(live[c]) not in kept]
            for _ in range(2):  # re-orthogonalise the rest against b, twice for accuracy
                V[:, rest] -= np.outer(b, b @ V[:, rest])
    kept.sort()
    kept_arr = np.array(kept, dtype=int)
    held = np.array([j for j in cand if j not in set(kept)], dtype=int)
    rank = 0
    if live.size:
        s_all = np.linalg.svd(
            Phi_w[:, live] / np.linalg.norm(Phi_w[:, live], axis=0), compute_uv=False
        )
        rank = int(np.sum(s_all > rank_tol * s_all[0]))
    if kept_arr.size:
        scaled = Phi_w[:, kept_arr] / np.linalg.norm(Phi_w[:, kept_arr], axis=0)
        s = np.linalg.svd(scaled, compute_uv=False)
        smin, smax = float(s[-1]), float(s[0])
        obs = float(np.exp(np.mean(np.log(s))) / np.sqrt(n_poses))
    else:
        s, smin, smax, obs = np.zeros(0), 0.0, 0.0, 0.0
    return Identifiability(
        kept=kept_arr,
        held=held,
        rank=rank,
        singular_values=s,
        condition_number=smax / smin if smin > 0 else float("inf"),
        min_singular_value=smin,
        noise_amplification=smin**2 / smax if smax > 0 else 0.0,
        observability=obs,
    )


@dataclass
class Solution:
    """Output of :func:`solve`.

    Attributes:
        gamma: Estimated parameter vector.
        identifiability: At the estimate.
        iterations: Gauss-Newton iterations taken (Phi evaluations).
        converged: Whether the stopping criterion was met.
        cost_history: Whitened sum of squares after each iteration.
        covariance: Covariance (len(kept), len(kept)) of the kept parameters.
        residual_sigma_scale: sqrt(chi^2 / (m - p)): 1 when the weights match the noise.
        message: How the iteration ended.
    """

    gamma: np.ndarray
    identifiability: Identifiability
    iterations: int
    converged: bool
    cost_history: list[float]
    covariance: np.ndarray
    residual_sigma_scale: float
    message: str


def solve(
    model: ParamModel,
    meas: Measurements,
    candidates: np.ndarray,
    weights: Weights,
    gamma0: np.ndarray | None = None,
    max_iter: int = 50,
    rank_tol: float = 1e-8,
    xtol: float = 1e-9,
    ftol: float = 1e-2,
    method: str = "analytic",
) -> Solution:
    """Weighted Gauss-Newton / Levenberg-Marquardt identification (notes eq 90, iterated)."""
    gamma = model.gamma0.copy() if gamma0 is None else np.array(gamma0, dtype=float)
    w = whitening(meas, weights)

    def evaluate(g):
        r = residuals(model, g, meas) * w
        return r.reshape(-1), float(np.sum(r * r))

    Phi, T_tool = jacobian(model, gamma, meas, method, np.flatnonzero(candidates))
    r = (residuals(model, gamma, meas, T_tool) * w).reshape(-1)
    cost = float(r @ r)
    history = [cost]
    lam, converged, message, iterations, prefer = 1e-4, False, "", 0, None
    while iterations < max_iter:
        iterations += 1
        Phi_w = (Phi * w[None, :, None]).reshape(-1, model.size)
        ident = select_identifiable(Phi_w, candidates, meas.n, rank_tol, prefer)
        prefer = ident.kept
        if ident.kept.size == 0:
            converged, message = True, "no identifiable parameter"
            break
        scale = np.linalg.norm(Phi_w[:, ident.kept], axis=0)
        U, s, Vt = np.linalg.svd(Phi_w[:, ident.kept] / scale, full_matrices=False)
        g = U.T @ r
        accepted = False
        while lam <= 1e12:
            filt = s / (s**2 + lam)
            dz = Vt.T @ (filt * g)
            trial = gamma.copy()
            trial[ident.kept] += dz / scale
            r_new, cost_new = evaluate(trial)
            if np.isfinite(cost_new) and cost_new < cost:
                accepted = True
                break
            lam *= 10.0
        rnorm = float(np.sqrt(cost))
        if not accepted:
            gn_change = float(np.linalg.norm(g))  # ||U U^T r||: undamped GN change
            if gn_change <= 1e-6 * (1.0 + rnorm):
                converged, message = True, "at the minimum: no step lowers the cost"
            else:
                message = "no step lowers the cost (damping exhausted)"
            break
        change = float(np.linalg.norm((s**2 / (s**2 + lam)) * g))  # ||J dz||
        gamma, r, cost = trial, r_new, cost_new
        history.append(cost)
        lam = max(lam / 10.0, 1e-12)
        Phi, _ = jacobian(model, gamma, meas, method, np.flatnonzero(candidates))
        if change <= xtol * (1.0 + rnorm):
            converged, message = True, "step below tolerance"
            break
        dof = max(r.size - ident.kept.size, 1)
        if history[-2] - cost <= ftol * cost / dof:
            converged, message = True, "cost reduction below tolerance"
            break
    else:
        message = f"not converged after {max_iter} iterations"

    Phi_w = (Phi * w[None, :, None]).reshape(-1, model.size)
    ident = select_identifiable(Phi_w, candidates, meas.n, rank_tol, prefer)
    m, p = r.size, ident.kept.size
    scale2 = cost / (m - p) if m > p else float("nan")
    if p:
        Jk = Phi_w[:, ident.kept]
        scale = np.linalg.norm(Jk, axis=0)
        _, s, Vt = np.linalg.svd(Jk / scale, full_matrices=False)
        inv = (Vt.T / s**2) @ Vt
        cov = scale2 * inv / np.outer(scale, scale)
    else:
        cov = np.zeros((0, 0))
    return Solution(
        gamma=gamma,
        identifiability=ident,
        iterations=iterations,
        converged=converged,
        cost_history=history,
        covariance=cov,
        residual_sigma_scale=float(np.sqrt(scale2)),
        message=message,
    )
