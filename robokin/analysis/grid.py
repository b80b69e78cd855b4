"""Occupancy grids: the area/volume of a set known only through sample points.

A cell of side ``h`` is *occupied* when at least one sample falls in it. With
dense sampling the occupied cells are the cells meeting the set S, so (Steiner
formula for the Minkowski sum with a cell)

    m(h) = sum over occupied cells of w(centre) h^d = |S| + c h + O(h^2),

c > 0 proportional to the boundary size. Richardson extrapolation over the
resolutions h and 2h (same grid origin) cancels the first-order term:

    R(h) = 2 m(h) - m(2h) = |S| + O(h^2).

Sampling too sparsely leaves interior cells empty (m too small); the
resolution is therefore tied to the sample density (``cells_per_sample``).
``w`` is 1 for areas and volumes, or 2 pi rho for a solid of revolution
described by its (rho, z) section (Pappus).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Occupancy:
    """A boolean occupancy grid over a chart (2-D or 3-D coordinates).

    Attributes:
        origin: Corner of cell (0, ..., 0) in chart coordinates.
        h: Cell side [m].
        occupied: Boolean array, one entry per cell.
        radial: True when chart coordinate 0 is a radius rho and cells weigh
            2 pi rho (solid of revolution).
    """

    origin: np.ndarray
    h: float
    occupied: np.ndarray
    radial: bool = False

    @classmethod
    def from_points(
        cls,
        X: np.ndarray,
        h: float,
        origin: np.ndarray,
        radial: bool = False,
        shape: tuple[int, ...] | None = None,
    ) -> Occupancy:
        """Mark the cells that hold at least one of the points X (n, d)."""
        idx = np.floor((X - origin) / h).astype(np.int64)
        if shape is None:
            shape = tuple(int(v) for v in (idx.max(axis=0) + 1)) if len(idx) else (1,) * X.shape[1]
        keep = np.all((idx >= 0) & (idx < np.array(shape)), axis=1)
        occ = np.zeros(shape, dtype=bool)
        occ[tuple(idx[keep].T)] = True
        return cls(np.asarray(origin, float), float(h), occ, radial)

    def centres(self, mask: np.ndarray | None = None) -> np.ndarray:
        """Chart coordinates (k, d) of the centres of the cells where ``mask`` is set."""
        idx = np.argwhere(self.occupied if mask is None else mask)
        return self.origin + (idx + 0.5) * self.h

    def weights(self, mask: np.ndarray | None = None) -> np.ndarray:
        """Measure of each selected cell [m^d or m^3 for a radial chart]."""
        mask = self.occupied if mask is None else mask
        cell = self.h**self.occupied.ndim
        if not self.radial:
            return np.full(int(mask.sum()), cell)
        rho = self.centres(mask)[:, 0]
        return 2.0 * np.pi * np.abs(rho) * cell

    def measure(self, mask: np.ndarray | None = None) -> float:
        """Area, volume, or (radial) volume of revolution of the selected cells."""
        return float(self.weights(mask).sum())

    def contains(self, X: np.ndarray) -> np.ndarray:
        """Whether each chart point of X (n, d) lies in an occupied cell."""
        X = np.atleast_2d(X)
        idx = np.floor((X - self.origin) / self.h).astype(np.int64)
        shape = np.array(self.occupied.shape)
        inside = np.all((idx >= 0) & (idx < shape), axis=1)
        out = np.zeros(len(X), dtype=bool)
        out[inside] = self.occupied[tuple(idx[inside].T)]
        return out


def grid_origin(X: np.ndarray, h: float, radial: bool = False) -> np.ndarray:
    """A grid origin below every point, offset by irrational fractions of ``h``.

    For a radial chart coordinate 0 starts at rho = 0 exactly (the axis is not a
    boundary of the section, so no cell straddles it).
    """
    frac = np.array([0.3819660112501051, 0.6180339887498949, 0.2360679774997897])[: X.shape[1]]
    origin = X.min(axis=0) - (1.0 + frac) * 2.0 * h
    if radial:
        origin[0] = 0.0
    return origin


def distinct_points(X: np.ndarray, rel: float = 1e-9) -> int:
    """How many of the points X (n, d) differ by more than ``rel`` of their span.

    A tensor grid of joint values repeats chart points wherever a joint does
    not move them (joint 1 in the (rho, z) chart, a last wrist joint turning
    about the tool point): the repeats add no samples to a cell.
    """
    if len(X) < 2:
        return len(X)
    span = float(np.max(X.max(axis=0) - X.min(axis=0))) or 1.0
    K = np.round((X - X.min(axis=0)) / (span * rel)).astype(np.int64)
    K = K[np.lexsort(K.T[::-1])]
    return 1 + int(np.count_nonzero(np.any(K[1:] != K[:-1], axis=1)))


def resolution_for(X: np.ndarray, samples_per_cell: float, radial: bool = False) -> float:
    """Cell side h giving about ``samples_per_cell`` samples per occupied cell.

    A coarse pilot grid (64 cells along the longest side) estimates the
    occupied (chart) measure M0; then h = (samples_per_cell * M0 / n) ** (1/d)
    with n the number of distinct points (:func:`distinct_points`).
    """
    n, d = X.shape
    span = float(np.max(X.max(axis=0) - X.min(axis=0)))
    if n < 2 or span <= 0.0:
        return max(span, 1e-9)
    n = distinct_points(X)
    h0 = span / 64.0
    pilot = Occupancy.from_points(X, h0, grid_origin(X, h0, radial))
    m0 = pilot.occupied.sum() * h0**d
    return float((samples_per_cell * m0 / n) ** (1.0 / d))


def richardson(
    X: np.ndarray, h: float, radial: bool = False, coarse_points: np.ndarray | None = None
) -> tuple[float, float, Occupancy]:
    """(R(h), m(h), occupancy at h): the extrapolated and the raw measure.

    Args:
        X: Chart points (n, d).
        h: Fine cell side [m].
        radial: Coordinate 0 is a radius (cells weigh 2 pi rho).
        coarse_points: The points that measure m(2h) (default X). A prefix
            of n / 2**d of a low-discrepancy X keeps the samples per occupied
            cell equal at h and 2h, so the boundary cells the samples miss
            scale with h too and cancel (:func:`space_measure`).
    """
    origin = grid_origin(X, 2.0 * h, radial)
    fine = Occupancy.from_points(X, h, origin, radial)
    coarse = Occupancy.from_points(
        X if coarse_points is None else coarse_points, 2.0 * h, origin, radial
    )
    m1, m2 = fine.measure(), coarse.measure()
    # a set of measure zero (a 1-DOF arm's arc: m(h) ~ L h) extrapolates to
    # 0 +- noise; a measure is never negative
    return max(2.0 * m1 - m2, 0.0), m1, fine


def _rotation(r: np.ndarray) -> np.ndarray:
    """Rodrigues: the rotation matrix of rotation vector r [rad]."""
    angle = float(np.linalg.norm(r))
    k = r / angle
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * K @ K


#: A rotation that puts no face of an axis-aligned box along a grid axis
#: (rotation vector of irrational components, 1.3 rad): 3-D sets are measured
#: in a grid turned by it (:func:`space_measure`).
GENERIC_ROTATION = _rotation(
    1.7 * np.array([0.3819660112501051, 0.6180339887498949, 0.2360679774997897])
)


def space_measure(X: np.ndarray, h: float, prefix_sampled: bool) -> float:
    """R(h) of a 3-D set of points X (n, 3) in a generic rotated grid.

    A grid whose axes meet a flat face of the set at a fixed angle (a
    Cartesian arm's box, faces along x, y, z) gives a boundary layer that
    jumps with the face's position in the cell, not c h: Richardson then
    errs by up to a cell per face (4.5 % for a 0.3 x 0.4 x 0.5 m box at the
    default). In a generic rotation every face crosses the cells at all
    offsets. With ``prefix_sampled`` (a Sobol', Halton or random sequence,
    whose first n/8 points sample the set as evenly as all n at 8 times the
    cell volume) m(2h) is measured on that prefix: both grids then hold ~16
    samples per cell and miss the same fraction of their boundary cells.
    """
    Xr = X @ GENERIC_ROTATION.T
    coarse = Xr[: max(1, len(Xr) // 8)] if prefix_sampled else None
    return richardson(Xr, h, coarse_points=coarse)[0]


__all__ = [
    "GENERIC_ROTATION",
    "Occupancy",
    "distinct_points",
    "grid_origin",
    "resolution_for",
    "richardson",
    "space_measure",
]
