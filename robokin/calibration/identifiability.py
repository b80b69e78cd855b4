"""Which parameters the data determine: structural and noise-aware tests.

Identifiability (:func:`select_identifiable`), on the whitened Phi:
  1. structure: a candidate column whose norm is below ``1e-10 * max column
     norm`` has no effect; the others are scaled to unit norm and chosen by
     Gram-Schmidt with column pivoting (columns kept before first); a column
     within ``rank_tol`` of the span of those kept is dependent;
  2. noise: with the noise scale s (the fitted residual scale), the
     kept parameters' standard deviations are s sqrt(diag (J^T J)^-1); while
     one of them exceeds its plausible error (:class:`Plausible`), the worst
     is held at nominal, unless its estimate is significant against the
     data (at least ``SIGNIFICANT_T`` standard deviations from nominal) and
     at most ``SIGNIFICANT_MAX`` plausible errors in size: a real -50 mrad
     offset is kept with a 2 mrad plausible error, while d_2 = -107 m,
     d_3 = +107 m (standard DH imitating a tilt of parallel axes) is not. A
     parameter (or combination) the data cannot determine better than its
     own plausible error, and that does not stand out of the noise, is not estimated; the
     report names it with the std it would have had next to the kept set,
     s / ||(I - P_kept) J_j||.
  The kept set is fixed during a solve (:func:`robokin.calibration.identify.solve`); after it, the
  selection is repeated at the estimate with the fitted noise scale, and the
  solve is repeated (held parameters back at nominal) until the set is stable
  (at most ``identify.MAX_ROUNDS`` solves).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from robokin.calibration.model import ParamModel

COLUMN_ZERO_TOL = 1e-10
SIGNIFICANT_T = 3.0  # |estimate| / std at which a parameter is significant against the data
SIGNIFICANT_MAX = 100.0  # ... unless its estimate exceeds this many plausible errors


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


def compact(Phi_w: np.ndarray, r_w: np.ndarray | None = None):
    """A small (P+1, P) matrix and (P+1,) vector with the Gram products of ``Phi_w``, ``r_w``.

    The R factor of the QR of [Phi_w r_w]: S^T S = Phi_w^T Phi_w, S^T c =
    Phi_w^T r_w and |S x - c| = |Phi_w x - r_w| for every x, so every column
    norm, projection, singular value and least-squares fit below is the same
    on (S, c) as on the tall (m, P) data, at a cost independent of m after one
    QR. A matrix that is not tall is returned as it is.
    """
    m, P = Phi_w.shape
    if m <= P + 1:
        return Phi_w, r_w
    A = np.column_stack([Phi_w, np.zeros(m) if r_w is None else r_w])
    R = r_factor(A)
    return R[:, :P], (None if r_w is None else R[:, P])


def r_factor(A: np.ndarray) -> np.ndarray:
    """The R factor of a QR of a tall A (m, n), by blocks of rows (TSQR).

    Each block of ``max(512, 4 n)`` rows is factored while it sits in the
    cache, then the stacked small factors once more: the same R (up to the
    signs of its rows, which no Gram product sees) as one Householder QR, in
    about half the time and with far less memory traffic.
    """
    m, n = A.shape
    block = max(512, 4 * n)
    if m <= 2 * block:
        return np.linalg.qr(A, "r")
    parts = [np.linalg.qr(A[i : i + block], "r") for i in range(0, m, block)]
    return np.linalg.qr(np.vstack(parts), "r")


def _structural(Phi_w, cand, rank_tol, prefer):
    """(kept, no-effect, dependent) candidate indices by pivoted Gram-Schmidt."""
    Phi_w = compact(Phi_w)[0]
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


def _t_values(Phi_w, kept, r_w, delta, rows):
    """|estimate - nominal| / std of the kept parameters, and the estimate (one linearised step).

    ``rows``: the number of equations (``Phi_w`` may be :func:`compact`'s).
    """
    J = Phi_w[:, kept]
    D = np.linalg.norm(J, axis=0)
    step, *_ = np.linalg.lstsq(J / D, r_w, rcond=None)
    est = (0.0 if delta is None else delta[kept]) + step / D
    m = max(rows - len(kept), 1)
    scale = np.sqrt(max(float(np.sum((r_w - (J / D) @ step) ** 2)) / m, 1e-300))
    _, s, Vt = np.linalg.svd(np.linalg.qr(J / D, "r"))
    std = scale * np.sqrt(np.sum((Vt / s[:, None]) ** 2, axis=0)) / D
    return np.abs(est) / np.maximum(std, 1e-300), est


def structural_count(Phi_w: np.ndarray, candidates: np.ndarray, rank_tol: float = 1e-8) -> int:
    """Number of structurally identifiable candidates (step 1 of the selection only)."""
    return len(_structural(Phi_w, np.flatnonzero(candidates), rank_tol, None)[0])


def structural_set(Phi_w: np.ndarray, candidates: np.ndarray, rank_tol: float = 1e-8, prefer=None):
    """Indices of the structurally identifiable candidates (``prefer``: kept first)."""
    return np.array(_structural(Phi_w, np.flatnonzero(candidates), rank_tol, prefer)[0], int)


def select_identifiable(
    Phi_w: np.ndarray,
    candidates: np.ndarray,
    n_poses: int,
    rank_tol: float = 1e-8,
    prefer=None,
    prior: np.ndarray | None = None,
    noise_scale: float = 1.0,
    r_w: np.ndarray | None = None,
    delta: np.ndarray | None = None,
    rows: int | None = None,
) -> Identifiability:
    """Split the candidates of a whitened Phi (m, P) into kept and held columns.

    See the module docstring. ``prior`` (P,) are the plausible errors; without
    it only the structural test is made. ``noise_scale`` multiplies the
    whitened noise (1: the weights are the noise sigmas). With the whitened
    residuals ``r_w`` (m,) and the parameters' distance from nominal ``delta``
    (P,), a parameter whose linearised estimate is at least ``SIGNIFICANT_T``
    of its std from nominal is significant and kept even when its std exceeds
    its plausible error. ``rows``: the number of equations when ``Phi_w`` and
    ``r_w`` are already :func:`compact`'s (default ``Phi_w``'s row count).
    """
    cand = np.flatnonzero(candidates)
    rows = Phi_w.shape[0] if rows is None else rows
    Phi_w, r_w = compact(Phi_w, r_w)
    kept, dead, dependent, live = _structural(Phi_w, cand, rank_tol, prefer)
    reasons = {j: "no effect" for j in dead} | {j: "dependent" for j in dependent}
    if prior is not None and kept:
        while kept:
            ratio = _std_ratio(Phi_w, kept, prior, noise_scale)
            if r_w is not None:  # significant against the data, and of a plausible size
                t, est = _t_values(Phi_w, kept, r_w, delta, rows)
                sane = np.abs(est) <= SIGNIFICANT_MAX * prior[kept]
                ratio[(t >= SIGNIFICANT_T) & sane] = 0.0
            worst = int(np.argmax(ratio))
            if ratio[worst] <= 1.0:
                break
            reasons[kept.pop(worst)] = "noise"
    return describe(Phi_w, candidates, kept, n_poses, rank_tol, noise_scale, reasons, live)


def describe(
    Phi_w, candidates, kept, n_poses, rank_tol=1e-8, noise_scale=1.0, reasons=None, live=None
) -> Identifiability:
    """Identifiability indices of a chosen kept set (see :class:`Identifiability`)."""
    Phi_w = compact(Phi_w)[0]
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
