"""Synthetic calibration data: a perturbed "true" robot measured with noise.

* Truth: every DH parameter of the nominal table (a, alpha, d, theta of every
  row) plus an independent normal error of standard deviation ``perturb``,
  read as metres for lengths and radians for angles (``perturb=1e-3``: 1 mm
  and 1 mrad). With ``perturb_frames`` the base and tool xyz/rpy are
  perturbed the same way; with ``perturb_beta`` the rows with (nearly)
  parallel consecutive axes (:func:`~robokin.calibration.model.hayati_rows`)
  also get a Hayati misalignment beta (a truth standard DH cannot represent).
* Configurations: uniform within the joint limits (seeded).
* Noise: each position coordinate gets normal noise of sigma ``noise`` [m];
  full-pose data also get a rotation exp([w]) R with w normal, sigma
  ``noise_angle`` [rad] per component (default: the same number as ``noise``).
"""

from __future__ import annotations

import numpy as np

from robokin.calibration.measurements import Measurements
from robokin.calibration.model import ParamModel
from robokin.dh.table import DHTable
from robokin.spatial import exp3


def perturb_table(
    table: DHTable,
    perturb: float,
    rng: np.random.Generator,
    frames: bool = False,
    beta: bool = False,
) -> DHTable:
    """The nominal table with normal errors (sigma ``perturb`` m / rad) on its parameters.

    a, alpha, d, theta of every row; with ``frames`` base and tool; with
    ``beta`` the beta of the rows :func:`hayati_rows` (auto) names.
    """
    from robokin.calibration.model import hayati_rows

    model = ParamModel(table)
    gamma = model.gamma0.copy()
    n = table.n_rows
    gamma[: 4 * n] += rng.normal(0.0, perturb, 4 * n)
    if frames:
        gamma[5 * n :] += rng.normal(0.0, perturb, 12)
    if beta:
        for i in hayati_rows(table, "auto"):
            gamma[model.index("beta", i)] += rng.normal(0.0, perturb)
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
        R = exp3(rng.normal(0.0, sigma, (len(Q), 3))) @ T[:, :3, :3]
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
    perturb_beta: bool = False,
    Q: np.ndarray | None = None,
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
        perturb_beta: Also give (nearly) parallel pairs a Hayati misalignment.
        Q: Configurations to measure at (L, nq), e.g. planned poses
            (default ``poses`` uniform in the limits).

    Returns:
        (measurements, truth table).
    """
    rng = np.random.default_rng(seed)
    truth = perturb_table(table, perturb, rng, frames=perturb_frames, beta=perturb_beta)
    Q = random_configurations(table, poses, rng) if Q is None else np.asarray(Q, dtype=float)
    return measure(truth, Q, noise, rng, orientation, noise_angle), truth
