"""Vectorised subproblems of the closed forms (Paden-Kahan and trigonometric equations).

All functions broadcast over leading dimensions (many targets, many branches)
and never return NaN: where a subproblem has no solution its ``ok`` flag is
False and the angle a finite placeholder; where its solution is a continuum
(the point lies on the axis) its ``free`` flag is True and the angle 0.
"""

from __future__ import annotations

import numpy as np

ROOT_TOL = 1e-12  # relative slack of |cos| <= 1 at a stretched/folded configuration
ZERO_TOL = 1e-10  # [m] or [-]: a radius this small is a point on the axis
#: |cos| this close to 1 is the double root itself (the stretched or folded elbow):
#: rounding of a few ulps there splits it into two roots sqrt(2 * 4e-16) = 3e-8 rad
#: apart, whose other joints then differ by more than DUPLICATE_TOL. 64 ulps: 1.7e-7 rad.
STRETCH_TOL = 64 * np.finfo(float).eps
TRIG_ROOT_TOL = 1e-6  # how far from the unit circle a root of trig_poly_roots may lie


def angle_to(w: np.ndarray, u: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Subproblem 1: the angle about the unit axis w that turns u (..., 3) onto v.

    Only the components perpendicular to w count. Returns (angle, free): free
    where u or v has no perpendicular component (any angle does).
    """
    au = u[..., 0] * w[0] + u[..., 1] * w[1] + u[..., 2] * w[2]
    av = v[..., 0] * w[0] + v[..., 1] * w[1] + v[..., 2] * w[2]
    ux, uy, uz = (u[..., k] - au * w[k] for k in range(3))  # perpendicular parts
    vx, vy, vz = (v[..., k] - av * w[k] for k in range(3))
    cross = w[0] * (uy * vz - uz * vy) + w[1] * (uz * vx - ux * vz) + w[2] * (ux * vy - uy * vx)
    dot = ux * vx + uy * vy + uz * vz
    tol2 = ZERO_TOL * ZERO_TOL
    free = (ux * ux + uy * uy + uz * uz < tol2) | (vx * vx + vy * vy + vz * vz < tol2)
    return np.where(free, 0.0, np.arctan2(cross, dot)), free


def solve_cos_sin(A, B, C) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Both angles x with A cos x + B sin x = C.

    Returns (x (..., 2), ok (..., 2), free (...)): ``ok`` is False where no
    real angle exists; ``free`` where A = B = C = 0 (every angle; x = 0 then).
    A |C| above hypot(A, B) by rounding (the stretched elbow) gives the double root.
    """
    A, B, C = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (A, B, C)))
    h = np.hypot(A, B)
    scale = np.maximum(np.maximum(h, np.abs(C)), 1e-300)
    degenerate = h < ZERO_TOL * np.maximum(scale, 1.0)
    free = degenerate & (np.abs(C) < ZERO_TOL)
    ratio = np.where(degenerate, 0.0, C / np.where(degenerate, 1.0, h))
    reachable = (np.abs(ratio) <= 1.0 + ROOT_TOL) & ~degenerate
    base = np.arctan2(B, A)
    ratio = np.where(np.abs(ratio) > 1.0 - STRETCH_TOL, np.sign(ratio), ratio)
    half = np.arccos(ratio)
    x = np.stack([base + half, base - half], axis=-1)
    ok = np.stack([reachable | free, reachable], axis=-1)
    x = np.where(free[..., None], 0.0, x)
    return x, ok, free


def trig_poly_roots(coef: np.ndarray, tol: float = TRIG_ROOT_TOL) -> tuple[np.ndarray, np.ndarray]:
    """Real roots of f(x) = a0 + a1 cos x + b1 sin x + a2 cos 2x + b2 sin 2x.

    Args:
        coef: (..., 5) coefficients [a0, a1, b1, a2, b2] (a2, b2 not both 0).
        tol: How far from the unit circle a root of z^2 f (z = e^{ix}) may lie
            before it is polished by Newton's method on f and kept.

    Returns:
        (x (..., 4), ok (..., 4)): roots, polished.

    """
    a0, a1, b1, a2, b2 = np.moveaxis(coef, -1, 0)
    # z^2 f(z) = c4 z^4 + c3 z^3 + c2 z^2 + c1 z + c0
    c4 = 0.5 * (a2 - 1j * b2)
    c3 = 0.5 * (a1 - 1j * b1)
    c2 = a0 + 0j
    c1 = 0.5 * (a1 + 1j * b1)
    c0 = 0.5 * (a2 + 1j * b2)
    lead = coef.shape[:-1]
    comp = np.zeros(lead + (4, 4), dtype=complex)
    comp[..., 0, 0] = -c3 / c4
    comp[..., 0, 1] = -c2 / c4
    comp[..., 0, 2] = -c1 / c4
    comp[..., 0, 3] = -c0 / c4
    comp[..., 1, 0] = comp[..., 2, 1] = comp[..., 3, 2] = 1.0
    z = np.linalg.eigvals(comp)
    ok = np.abs(np.abs(z) - 1.0) < tol
    x = np.angle(z)
    a0, a1, b1, a2, b2 = (v[..., None] for v in (a0, a1, b1, a2, b2))
    for _ in range(4):
        c, s, c2x, s2x = np.cos(x), np.sin(x), np.cos(2 * x), np.sin(2 * x)
        f = a0 + a1 * c + b1 * s + a2 * c2x + b2 * s2x
        df = -a1 * s + b1 * c - 2 * a2 * s2x + 2 * b2 * c2x
        step = np.where(np.abs(df) > 1e-300, f / np.where(df == 0, 1.0, df), 0.0)
        x = x - np.clip(step, -0.1, 0.1)
    return x, ok


def poly_roots(coef: np.ndarray, tol: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    """Real roots of c_0 + c_1 t + ... + c_k t^k (k >= 1, c_k != 0), polished.

    Args:
        coef: (..., k + 1) coefficients, lowest degree first.
        tol: Imaginary part (relative to 1 + |root|) below which a root counts as real.

    Returns:
        (t (..., k), ok (..., k)).

    """
    k = coef.shape[-1] - 1
    lead = coef.shape[:-1]
    comp = np.zeros(lead + (k, k))
    comp[..., 0, :] = -coef[..., k - 1 :: -1] / coef[..., k : k + 1]
    for i in range(1, k):
        comp[..., i, i - 1] = 1.0
    r = np.linalg.eigvals(comp) if k > 1 else comp[..., 0, :].astype(complex)
    ok = np.abs(r.imag) < tol * (1.0 + np.abs(r.real))
    t = r.real
    for _ in range(4):
        f = np.zeros_like(t)
        df = np.zeros_like(t)
        for j in range(k, -1, -1):
            df = df * t + f
            f = f * t + coef[..., j : j + 1]
        step = np.where(np.abs(df) > 1e-300, f / np.where(df == 0, 1.0, df), 0.0)
        t = t - step
    return t, ok


def fit_basis(func, prismatic: bool, degree: int) -> np.ndarray:
    """Coefficients of a function of one joint value in its natural basis.

    A revolute joint's functions are trigonometric polynomials (basis 1, cos x,
    sin x, cos 2x, sin 2x, truncated to ``degree``), a prismatic joint's ordinary
    polynomials (1, t, ..., t^(2 degree)). ``func`` maps (K,) values to (K, m);
    the result is (m, number of basis functions), exact for functions in the span.
    """
    if prismatic:
        x = np.linspace(-1.5, 1.5, 4 * degree + 3)
        basis = np.stack([x**j for j in range(2 * degree + 1)], axis=-1)
    else:
        x = np.linspace(-np.pi, np.pi, 4 * degree + 3, endpoint=False)
        cols = [np.ones_like(x)]
        for j in range(1, degree + 1):
            cols += [np.cos(j * x), np.sin(j * x)]
        basis = np.stack(cols, axis=-1)
    values = np.asarray(func(x), dtype=float).reshape(len(x), -1)
    coef, *_ = np.linalg.lstsq(basis, values, rcond=None)
    return coef.T
