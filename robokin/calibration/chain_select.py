"""FIGAROH's ``full_params`` selection of the joint-placement parameters of a chain.

``--identify full_params`` estimates 6D placement corrections of every moving
joint (the joint zeros are the placements' rotation about the joint axis),
but only a set chosen in two steps, as FIGAROH does (figaroh
``calculate_base_kinematics_regressor`` and
``eliminate_absorbed_parameters``):

1. **Model**: the base parameters of the tip link *origin's* position
   regressor, at seeded random configurations inside the joint limits:
   pivoted QR of d(p_tip)/d(placements), columns whose pivot exceeds
   ``QR_TOL`` of the largest. Directions seen only through a marker's lever
   arm about the tip origin (a tilt of the last axis, for instance) are not
   candidates.
2. **Data**: on the whitened Jacobian at the measured poses, the frame and
   marker columns first, then those candidates in chain order; a unit column
   whose part orthogonal to the columns kept before it is below
   ``NEAR_TOL`` is held (a direction these data barely excite).
"""

from __future__ import annotations

import numpy as np

from robokin.calibration.chain import ChainModel
from robokin.calibration.chain_jacobian import marker_jacobian

QR_TOL = 1e-6  # relative pivot of the tip-origin regressor below which a column is dependent
NO_EFFECT = 1e-10  # column norm (relative to the largest) of a parameter with no effect
NEAR_TOL = 1e-4  # orthogonal part of a unit column below which it is held (FIGAROH's default)
POSES = 200


def _random_configurations(model: ChainModel, poses: int, seed: int) -> np.ndarray:
    lo, hi = [], []
    for j in model.moving:
        span = 0.1 if j.kind == "prismatic" else np.pi
        lo.append(-span if j.lower is None else j.lower)
        hi.append(span if j.upper is None else j.upper)
    return np.random.default_rng(seed).uniform(lo, hi, size=(poses, len(lo)))


def tip_origin_candidates(model: ChainModel, poses: int = POSES, seed: int = 0) -> np.ndarray:
    """Placement parameters that the tip link origin's position determines (step 1).

    Returns:
        Sorted parameter indices (into ``model.parameters``).
    """
    import scipy.linalg

    Q = _random_configurations(model, poses, seed)
    cols = np.arange(model.sl_place.start, model.sl_place.stop)
    # with every parameter at nominal the markers sit at the tip origin
    _, D = marker_jacobian(model, np.zeros(model.size), np.eye(4), Q)
    J = D[:, 0][..., cols].reshape(-1, cols.size)
    R, piv = scipy.linalg.qr(J, mode="r", pivoting=True)
    d = np.abs(np.diag(R))
    rank = int(np.sum(d > QR_TOL * d[0])) if d.size and d[0] > 0 else 0
    return np.sort(cols[piv[:rank]])


def sequential_selection(J: np.ndarray, first, rest, tol: float = NEAR_TOL):
    """Step 2: ``first`` always kept, then each of ``rest`` kept when it adds a direction.

    Args:
        J: Whitened Jacobian (m, P) over every parameter.
        first: Indices kept unconditionally and taken first (frame, markers).
        rest: Candidate indices, in the order they are tried.
        tol: Orthogonal part of a unit column below which it is held.

    Returns:
        (kept, held) index lists.
    """
    basis = np.zeros((J.shape[0], 0))
    kept, held = [], []
    order = list(first) + list(rest)
    largest = max((float(np.linalg.norm(J[:, j])) for j in order), default=0.0)
    for j in order:
        col = J[:, j]
        norm = np.linalg.norm(col)
        res, r = 0.0, col
        if norm > NO_EFFECT * largest:
            r = col / norm
            for _ in range(2):  # re-orthogonalise for accuracy
                r = r - basis @ (basis.T @ r)
            res = float(np.linalg.norm(r))
        if res > tol:
            basis = np.column_stack([basis, r / res])
        if j in first or res > tol:
            kept.append(int(j))
        else:
            held.append(int(j))
    return sorted(kept), held


def orientation_measured(markers: np.ndarray, observed: np.ndarray, sigma: float) -> bool:
    """Whether the data measure the tip link's orientation about every axis at most poses.

    A pose does when three or more of its markers are seen (all three
    coordinates) and their points in the tip link are not on one line: the
    second singular value of the centred points [m] exceeds the noise
    ``sigma`` [m] (a lever arm shorter than the noise resolves no rotation).
    Without that, the directions only a marker's lever arm about the tip
    origin sees are judged from one or two points.

    Args:
        markers: Marker positions (K, 3) in the tip link [m].
        observed: Mask (l, K, 3) of the measured coordinates.
        sigma: Position noise std of a coordinate [m].
    """
    full = observed.all(axis=2)
    poses = 0
    for seen in full:
        pts = markers[seen]
        if len(pts) >= 3 and np.linalg.svd(pts - pts.mean(axis=0), compute_uv=False)[1] > sigma:
            poses += 1
    return 2 * poses >= len(full) > 0


def rigid_groups(groups: tuple[str, ...], orientation: bool) -> tuple[str, ...]:
    """The groups of the rigid fit a URDF is written from, after an elastic fit of ``groups``.

    ``groups`` without ``elasticity``; when the data do not measure the tip's
    orientation (:func:`orientation_measured`), every placement level becomes
    ``full_params`` (the placements the tip origin determines; joint zeros
    are their rotations about the axes): the lever-arm directions the full
    level adds are then seen through one or two points only.
    """
    rigid = tuple(g for g in groups if g != "elasticity")
    if orientation or "placements" not in rigid and "full_params" not in rigid:
        return rigid
    return ("full_params",) + tuple(
        g for g in rigid if g not in ("placements", "offsets", "full_params")
    )
