"""Robust losses for calibration: IRLS weights, objective, outlier test.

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

import numpy as np

LOSSES = ("l2", "huber", "cauchy")
#: sqrt of the 0.99 quantile of chi^2 with k = 3 and 6 degrees of freedom
OUTLIER_C = {3: math.sqrt(11.344866730144373), 6: math.sqrt(16.811893829770927)}


def pose_weights(u: np.ndarray, loss: str, c: float) -> np.ndarray:
    """IRLS weight (l,) of each pose with scaled residual norm u (l,), threshold c."""
    if loss == "huber":
        return np.minimum(1.0, c / np.maximum(u, 1e-300))
    if loss == "cauchy":
        return 1.0 / (1.0 + (u / c) ** 2)
    return np.ones_like(u)


def objective(u: np.ndarray, loss: str, c: float) -> float:
    """The robust cost sum rho(u) (l2: sum u^2 / 2) of scaled residual norms u."""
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


def inliers(r: np.ndarray, mask: np.ndarray, p: int) -> np.ndarray:
    """Poses within the outlier threshold, scaled by the inliers' residual scale."""
    k = r.shape[1]
    scale = math.sqrt(float(np.sum(r[mask] ** 2)) / max(int(mask.sum()) * k - p, 1))
    u = np.linalg.norm(r, axis=1) / max(scale, 1e-300)
    return u <= outlier_threshold(len(r), k)


def robust_scale(r: np.ndarray) -> float:
    """1.4826 x the median absolute whitened residual (the noise scale, robustly)."""
    return max(1.4826 * float(np.median(np.abs(r))), 1e-300)
