"""Identification: weighted residuals, noise-aware identifiability, robust LM.

Residual of pose j (notes eq 88-89, Delta x = x_measured - k(gamma)):
    r_p = p_meas - p_model                       [m]
    r_R = log(R_meas R_model^T)                  [rad], rotation vector in base_link
(the orientation error lives on SO(3) through the log map, never as Euler
angle differences). Each row is divided by its noise sigma (position
``sigma_position`` [m], orientation ``sigma_orientation`` [rad]), so metres and
radians enter the cost as multiples of their own noise.

Identifiability (:func:`select_identifiable`), on the whitened Phi:
  1. structure: a candidate column whose norm is below ``1e-10 * max column
     norm`` has no effect; the others are scaled to unit norm and chosen by
     Gram-Schmidt with column pivoting (columns kept before first); a column
     within ``rank_tol`` of the span of those kept is dependent;
  2. noise (issue 13): with the noise scale s (the fitted residual scale), the
     kept parameters' standard deviations are s sqrt(diag (J^T J)^-1); while
     one of them exceeds its plausible error (:class:`Plausible`), the worst
     is held at nominal. A parameter (or combination) the data cannot
     determine better than its own plausible error is thus not estimated; the
     report names it with the std it would have had next to the kept set,
     s / ||(I - P_kept) J_j||.
  The kept set is fixed during a solve (:func:`solve`); after it, the
  selection is repeated at the estimate with the fitted noise scale, and the
  solve is repeated (held parameters back at nominal) until the set is stable
  (at most ``MAX_ROUNDS`` solves).

Solver: Gauss-Newton on the kept, column-scaled parameters with
Levenberg-Marquardt damping (step = V diag(s / (s^2 + lambda)) U^T r).
Converged when an accepted step moves the whitened predictions by at most
``STAT_TOL`` times the residual scale (a hundredth of a standard deviation of
the estimate in any direction) or ``xtol * (1 + ||r||)`` (noise-free data), or
when no damped step lowers the cost and the undamped step is as small.

Robust losses (``loss``): per pose u_j = ||r_j|| / s_rob with s_rob = 1.4826
median |r| (whitened components); ``huber`` weights min(1, c / u), ``cauchy``
1 / (1 + (u / c)^2), c = sqrt(chi2_0.99(k)) for k residual rows per pose
(iteratively reweighted least squares). At convergence the poses with u > c
are set aside and the estimate is polished by least squares on the others;
then a pose is an outlier when its residual, scaled by the inliers' residual
scale, has P(chi^2_k > u^2) < 0.01 / l (Bonferroni: about a 1 % chance of
naming any good pose), and the polish is repeated until that set is stable.
The inliers' residual scale gives the covariance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from robokin.calibration.jacobian import log3_batch, phi_analytic, phi_rebuild
from robokin.calibration.measurements import Measurements
from robokin.calibration.model import ParamModel

COLUMN_ZERO_TOL = 1e-10
STAT_TOL = 1e-2  # converged: a step below this fraction of one standard deviation
MAX_ROUNDS = 4  # solves with re-selection of the identifiable set
LOSSES = ("l2", "huber", "cauchy")
#: sqrt of the 0.99 quantile of chi^2 with k = 3 and 6 degrees of freedom
OUTLIER_C = {3: math.sqrt(11.344866730144373), 6: math.sqrt(16.811893829770927)}


@dataclass
class Plausible:
    """Plausible size of each parameter's error: the scale for identifiability.

    Attributes:
        length: DH lengths a, d [m].
        angle: DH angles alpha, theta, beta [rad].
        frame_length: Base and tool x, y, z [m].
        frame_angle: Base and tool roll, pitch, yaw [rad].
    """

    length: float = 1e-3
    angle: float = 2e-3
    frame_length: float = 1e-2
    frame_angle: float = 1e-2

    def vector(self, model: ParamModel) -> np.ndarray:
        """Plausible error per parameter of ``model`` (its vector's order)."""
        out = []
        for p in model.parameters:
            frame = p.group != "dh"
            if p.unit == "m":
                out.append(self.frame_length if frame else self.length)
            else:
                out.append(self.frame_angle if frame else self.angle)
        return np.array(out)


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
        reasons: Held index -> ``no effect`` | ``dependent`` | ``noise``.
        predicted_std: Held index -> the std it would have had estimated next
            to the kept set [m or rad] (inf for a dependent one).
    """

    kept: np.ndarray
    held: np.ndarray
    rank: int
    singular_values: np.ndarray = field(repr=False)
    condition_number: float
    min_singular_value: float
    noise_amplification: float
    observability: float
    reasons: dict = field(default_factory=dict)
    predicted_std: dict = field(default_factory=dict)


def _structural(Phi_w, cand, rank_tol, prefer):
    """(kept, no-effect, dependent) candidate indices by pivoted Gram-Schmidt."""
    norms = np.linalg.norm(Phi_w[:, cand], axis=0)
    top = norms.max() if norms.size else 0.0
    live_mask = norms > COLUMN_ZERO_TOL * top if top > 0 else np.zeros(cand.size, bool)
    live = cand[live_mask]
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
    dead = [int(j) for j in cand[~live_mask]]
    dependent = [int(j) for j in live if int(j) not in set(kept)]
    return sorted(kept), dead, dependent, live


def _std_ratio(Phi_w, kept, prior, noise_scale):
    """The std / plausible error of each kept parameter (noise scale ``noise_scale``)."""
    J = Phi_w[:, kept] * prior[kept]
    D = np.linalg.norm(J, axis=0)
    _, s, Vt = np.linalg.svd(np.linalg.qr(J / D, "r"))
    var = np.sum((Vt / s[:, None]) ** 2, axis=0) / D**2
    return noise_scale * np.sqrt(var)


def structural_count(Phi_w: np.ndarray, candidates: np.ndarray, rank_tol: float = 1e-8) -> int:
    """Number of structurally identifiable candidates (step 1 of the selection only)."""
    return len(_structural(Phi_w, np.flatnonzero(candidates), rank_tol, None)[0])


def structural_set(Phi_w: np.ndarray, candidates: np.ndarray, rank_tol: float = 1e-8):
    """Indices of the structurally identifiable candidates."""
    return np.array(_structural(Phi_w, np.flatnonzero(candidates), rank_tol, None)[0], int)


def select_identifiable(
    Phi_w: np.ndarray,
    candidates: np.ndarray,
    n_poses: int,
    rank_tol: float = 1e-8,
    prefer=None,
    prior: np.ndarray | None = None,
    noise_scale: float = 1.0,
) -> Identifiability:
    """Split the candidates of a whitened Phi (m, P) into kept and held columns.

    See the module docstring. ``prior`` (P,) are the plausible errors; without
    it only the structural test is made. ``noise_scale`` multiplies the
    whitened noise (1: the weights are the noise sigmas).
    """
    cand = np.flatnonzero(candidates)
    kept, dead, dependent, live = _structural(Phi_w, cand, rank_tol, prefer)
    reasons = {j: "no effect" for j in dead} | {j: "dependent" for j in dependent}
    if prior is not None and kept:
        while kept:
            ratio = _std_ratio(Phi_w, kept, prior, noise_scale)
            worst = int(np.argmax(ratio))
            if ratio[worst] <= 1.0:
                break
            reasons[kept.pop(worst)] = "noise"
    return describe(Phi_w, candidates, kept, n_poses, rank_tol, noise_scale, reasons, live)


def describe(
    Phi_w, candidates, kept, n_poses, rank_tol=1e-8, noise_scale=1.0, reasons=None, live=None
) -> Identifiability:
    """Identifiability indices of a chosen kept set (see :class:`Identifiability`)."""
    cand = np.flatnonzero(candidates)
    kept_arr = np.array(sorted(int(j) for j in kept), dtype=int)
    held = np.array([j for j in cand if j not in set(kept_arr.tolist())], dtype=int)
    if live is None:
        norms = np.linalg.norm(Phi_w[:, cand], axis=0)
        live = cand[norms > COLUMN_ZERO_TOL * norms.max()] if norms.size else cand
    reasons = dict(reasons or {})
    rank = 0
    if live.size:  # singular values from the small R factor of a QR (cheap for tall Phi)
        R_live = np.linalg.qr(Phi_w[:, live] / np.linalg.norm(Phi_w[:, live], axis=0), "r")
        s_all = np.linalg.svd(R_live, compute_uv=False)
        rank = int(np.sum(s_all > rank_tol * s_all[0]))
    predicted = {}
    if kept_arr.size:
        scaled = Phi_w[:, kept_arr] / np.linalg.norm(Phi_w[:, kept_arr], axis=0)
        Uk, R_kept = np.linalg.qr(scaled)
        s = np.linalg.svd(R_kept, compute_uv=False)
        smin, smax = float(s[-1]), float(s[0])
        obs = float(np.exp(np.mean(np.log(s))) / np.sqrt(n_poses))
    else:
        s, smin, smax, obs = np.zeros(0), 0.0, 0.0, 0.0
        Uk = np.zeros((Phi_w.shape[0], 0))
    for j in held.tolist():
        col = Phi_w[:, j]
        res = float(np.linalg.norm(col - Uk @ (Uk.T @ col)))
        tiny = res <= rank_tol * max(float(np.linalg.norm(col)), 1e-300)
        predicted[j] = float("inf") if tiny else noise_scale / res
        reasons.setdefault(j, "dependent" if tiny else "noise")
    return Identifiability(
        kept=kept_arr,
        held=held,
        rank=rank,
        singular_values=s,
        condition_number=smax / smin if smin > 0 else float("inf"),
        min_singular_value=smin,
        noise_amplification=smin**2 / smax if smax > 0 else 0.0,
        observability=obs,
        reasons={j: reasons[j] for j in held.tolist()},
        predicted_std=predicted,
    )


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


def _pose_weights(u: np.ndarray, loss: str, c: float) -> np.ndarray:
    if loss == "huber":
        return np.minimum(1.0, c / np.maximum(u, 1e-300))
    if loss == "cauchy":
        return 1.0 / (1.0 + (u / c) ** 2)
    return np.ones_like(u)


def _objective(u: np.ndarray, loss: str, c: float) -> float:
    if loss == "huber":
        return float(np.sum(np.where(u <= c, 0.5 * u**2, c * u - 0.5 * c**2)))
    if loss == "cauchy":
        return float(np.sum(0.5 * c**2 * np.log1p((u / c) ** 2)))
    return float(0.5 * np.sum(u**2))


def chi2_sf(x: float, k: int) -> float:
    """P(chi^2_k > x) for k = 3 or 6 (closed forms)."""
    if k == 6:
        return math.exp(-x / 2) * (1 + x / 2 + x * x / 8)
    return math.erfc(math.sqrt(x / 2)) + math.sqrt(2 * x / math.pi) * math.exp(-x / 2)


def outlier_threshold(n_poses: int, k: int, alpha: float = 0.01) -> float:
    """U above which a pose is an outlier: P(chi^2_k > u^2) < alpha / n (Bonferroni)."""
    lo, hi, target = 0.0, 1e4, alpha / max(n_poses, 1)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if chi2_sf(mid, k) > target else (lo, mid)
    return math.sqrt(hi)


def _inliers(r: np.ndarray, mask: np.ndarray, p: int) -> np.ndarray:
    """Poses within the outlier threshold, scaled by the inliers' residual scale."""
    k = r.shape[1]
    scale = math.sqrt(float(np.sum(r[mask] ** 2)) / max(int(mask.sum()) * k - p, 1))
    u = np.linalg.norm(r, axis=1) / max(scale, 1e-300)
    return u <= outlier_threshold(len(r), k)


def _robust_scale(r: np.ndarray) -> float:
    return max(1.4826 * float(np.median(np.abs(r))), 1e-300)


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
    scale = _robust_scale(r[mask]) if loss != "l2" else 1.0
    while it < max_iter:
        it += 1
        Phi, _ = jac(gamma)
        u = np.linalg.norm(r, axis=1) / scale
        sq = np.sqrt(_pose_weights(u, loss, c) * mask)
        J = (Phi[:, :, kept] * w[None, :, None] * sq[:, None, None]).reshape(-1, len(kept))
        rr = (r * sq[:, None]).reshape(-1)
        obj = _objective(u[mask], loss, c)
        history.append(float(np.sum(r[mask] ** 2)))
        colscale = np.linalg.norm(J, axis=0)
        colscale[colscale == 0] = 1.0
        Qf, Rf = np.linalg.qr(J / colscale)  # SVD of the small R factor: U = Qf Ur
        Ur, s, Vt = np.linalg.svd(Rf)
        g = Ur.T @ (Qf.T @ rr)
        sigma = float(np.sqrt(np.sum(rr**2) / m_in))  # residual scale (whitened)
        small = max(xtol * (1.0 + float(np.linalg.norm(rr))), STAT_TOL * sigma)
        accepted = False
        while lam <= 1e12:
            dz = Vt.T @ ((s / (s**2 + lam)) * g)
            trial = gamma.copy()
            trial[kept] += dz / colscale
            r_new = whitened(trial)
            obj_new = _objective(np.linalg.norm(r_new, axis=1)[mask] / scale, loss, c)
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
            scale = _robust_scale(r[mask])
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
        ident = select_identifiable(
            Phi_w, candidates, int(mask.sum()), rank_tol, kept_prev, prior, noise_scale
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
                new_mask = _inliers(residuals(model, gamma, meas) * w, mask, kept.size)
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

    Phi, _ = jac(gamma)
    Phi_w = (Phi * w[None, :, None])[mask].reshape(-1, model.size)
    r = residuals(model, gamma, meas) * w
    m, p = int(mask.sum()) * k, kept_prev.size
    scale2 = float(np.sum(r[mask] ** 2)) / (m - p) if m > p else float("nan")
    ident = describe(
        Phi_w,
        candidates,
        kept_prev.tolist(),
        int(mask.sum()),
        rank_tol,
        math.sqrt(scale2) if math.isfinite(scale2) else 1.0,
        ident.reasons,
    )
    if p:
        Jk = Phi_w[:, ident.kept]
        colscale = np.linalg.norm(Jk, axis=0)
        _, s, Vt = np.linalg.svd(np.linalg.qr(Jk / colscale, "r"))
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
