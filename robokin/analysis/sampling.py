"""Samples of the joint box q_im <= q_i <= q_iM (notes 2.10.1).

Three designs, all seeded and reproducible:

- ``sobol`` (default): scrambled Sobol' points (:class:`scipy.stats.qmc.Sobol`),
  a low-discrepancy sequence; best with a power of two samples.
- ``halton``: scrambled Halton points (:class:`scipy.stats.qmc.Halton`).
- ``random``: independent uniform samples (``numpy.random.default_rng``).
- ``grid``: a full tensor grid with about ``n`` points (``round(n ** (1/nq))``
  per joint, end points included).
"""

from __future__ import annotations

import warnings

import numpy as np

from robokin.errors import RobokinError, SamplingError  # noqa: F401 (re-exported)

METHODS: tuple[str, ...] = ("sobol", "halton", "random", "grid")


def joint_box(robot) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper joint limits (nq,) of a robot, checked finite.

    Raises:
        SamplingError: A limit is infinite or lower > upper.
    """
    lower, upper = np.asarray(robot.lower, float), np.asarray(robot.upper, float)
    if not (np.all(np.isfinite(lower)) and np.all(np.isfinite(upper))):
        raise SamplingError(
            "every joint needs finite limits to sample the joint box",
            source=robot.source,
        )
    if np.any(lower > upper):
        raise SamplingError("a joint has lower limit > upper limit", source=robot.source)
    return lower, upper


def unit_samples(n: int, dim: int, method: str = "sobol", seed: int | None = 0) -> np.ndarray:
    """``n`` points in the unit cube [0, 1]^dim.

    Args:
        n: Number of points (for ``grid``: about n; the exact count is k**dim).
        dim: Dimension.
        method: One of :data:`METHODS`.
        seed: Seed of the scrambling / generator.

    Returns:
        (n, dim) array.
    """
    if method not in METHODS:
        raise SamplingError(f"unknown sampling method {method!r}; valid: {', '.join(METHODS)}")
    n = int(n)
    if n < 1:
        raise SamplingError(f"need at least one sample, got {n}")
    if dim == 0:
        return np.zeros((n, 0))
    if method == "random":
        return np.random.default_rng(seed).random((n, dim))
    if method == "grid":
        k = max(2, int(round(n ** (1.0 / dim))))
        axes = [np.linspace(0.0, 1.0, k)] * dim
        return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, dim)
    from scipy.stats import qmc

    engine = (
        qmc.Sobol(dim, scramble=True, seed=seed)
        if method == "sobol"
        else qmc.Halton(dim, scramble=True, seed=seed)
    )
    with warnings.catch_warnings():  # Sobol' balance warning for n != 2**m
        warnings.simplefilter("ignore", UserWarning)
        return engine.random(n)


def joint_samples(robot, n: int, method: str = "sobol", seed: int | None = 0) -> np.ndarray:
    """Configurations (n, nq) filling the joint box of ``robot`` [rad or m]."""
    lower, upper = joint_box(robot)
    U = unit_samples(n, len(lower), method, seed)
    return lower + U * (upper - lower)


__all__ = ["METHODS", "SamplingError", "joint_box", "joint_samples", "unit_samples"]
