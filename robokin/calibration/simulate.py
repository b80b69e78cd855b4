"""Synthetic calibration data: a perturbed "true" robot measured with noise.

* Truth: every DH parameter of the nominal table (a, alpha, d, theta of every
  row) plus an independent normal error of standard deviation ``perturb``,
  read as metres for lengths and radians for angles (``perturb=1e-3``: 1 mm
  and 1 mrad). With ``perturb_frames`` the base and tool xyz/rpy are
  perturbed the same way.
* Configurations: uniform within the joint limits (seeded).
* Noise: each position coordinate gets normal noise of sigma ``noise`` [m];
  full-pose data also get a rotation exp([w]) R with w normal, sigma
  ``noise_angle`` [rad] per component (default: the same number as ``noise``).
"""

from __future__ import annotations

import numpy as np

from robokin.calibration.jacobian import exp3_batch
from robokin.calibration.measurements import Measurements
from robokin.calibration.model import ParamModel
from robokin.dh.table import DHTable


def perturb_table(
    table: DHTable, perturb: float, rng: np.random.Generator, frames: bool = False
) -> DHTable:
    """The nominal table with normal errors (sigma ``perturb`` m / rad) on its parameters."""
    model = ParamModel(table)
    gamma = model.gamma0.copy()
    n_dh = 4 * table.n_rows
    gamma[:n_dh] += rng.normal(0.0, perturb, n_dh)
    if frames:
        gamma[n_dh:] += rng.normal(0.0, perturb, 12)
    return model.table_from_gamma(gamma)


def random_configurations(table: DHTable, n: int, rng: np.random.Generator) -> np.ndarray:
    """(n, nq) joint values uniform within the table's limits."""
    return rng.uniform(table.lower_limits(), table.upper_limits(), (n, table.nq))


def measure(
    truth: DHTable,
    Q: np.ndarray,
    noise: float,
    rng: np.random.Generator,
    orientation: bool = False,
    noise_angle: float | None = None,
    source: str = "<simulated>",
) -> Measurements:
    """Noisy measurements of ``truth`` at configurations Q (see the module docstring)."""
    model = ParamModel(truth)
    T = model.tool_poses(model.gamma0, Q)
    p = T[:, :3, 3] + rng.normal(0.0, noise, (len(Q), 3))
    R = None
    if orientation:
        sigma = noise if noise_angle is None else noise_angle
        R = exp3_batch(rng.normal(0.0, sigma, (len(Q), 3))) @ T[:, :3, :3]
    return Measurements(Q=np.array(Q, dtype=float), p=p, R=R, source=source)


def simulate(
    table: DHTable,
    poses: int,
    noise: float,
    perturb: float = 1e-3,
    seed: int = 0,
    orientation: bool = False,
    noise_angle: float | None = None,
    perturb_frames: bool = False,
) -> tuple[Measurements, DHTable]:
    """Simulated measurements of a perturbed copy of ``table``.

    Args:
        table: Nominal table.
        poses: Number of measured configurations l.
        noise: Position noise sigma [m].
        perturb: Sigma of the parameter errors [m for lengths, rad for angles].
        seed: Seed of ``numpy.random.default_rng``.
        orientation: Also measure orientation (full-pose data).
        noise_angle: Orientation noise sigma [rad] (default ``noise``).
        perturb_frames: Also perturb the base and tool frames.

    Returns:
        (measurements, truth table).
    """
    rng = np.random.default_rng(seed)
    truth = perturb_table(table, perturb, rng, frames=perturb_frames)
    Q = random_configurations(table, poses, rng)
    return measure(truth, Q, noise, rng, orientation, noise_angle), truth
