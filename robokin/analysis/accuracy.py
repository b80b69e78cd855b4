"""Accuracy vs repeatability (notes 2.10.1: "dokladnosc", "powtarzalnosc").

- Repeatability: joint encoder noise dq ~ N(0, Sigma_q) scatters the tool
  position around its mean; to first order cov_p = J_p Sigma_q J_p^T
  (J_p: position rows of the LOCAL_WORLD_ALIGNED Jacobian).
- Accuracy: DH parameter errors dgamma (a, alpha, d, theta per row) move the
  *mean* pose away from the commanded one: dp ~= Phi dgamma, Phi = dp/dgamma by
  central finite differences of the calibration parameter model's FK
  (:class:`robokin.calibration.model.ParamModel`).
  For dgamma ~ N(0, Sigma_g): E|dp|^2 = trace(Phi Sigma_g Phi^T).

Both predictions are checked against Monte Carlo.
"""

from __future__ import annotations

import numpy as np

from robokin.calibration.model import ParamModel

#: The row parameters of the accuracy study, in this order per row (no Hayati beta).
ROW_KINDS = ("a", "alpha", "d", "theta")


def _row_major(model: ParamModel) -> np.ndarray:
    """Indices into the model's parameter vector of (a, alpha, d, theta) of row 1, row 2, ..."""
    rows = range(1, model.n_rows + 1)
    return np.array([model.index(kind, row) for row in rows for kind in ROW_KINDS], dtype=int)


def _tool_p(model: ParamModel, gamma: np.ndarray, q) -> np.ndarray:
    return model.tool_poses(gamma, np.asarray(q, float)[None, :])[0, :3, 3]


def _gamma(model: ParamModel, dgamma: np.ndarray) -> np.ndarray:
    gamma = model.gamma0.copy()
    gamma[_row_major(model)] += dgamma
    return gamma


def perturbed(table, dgamma: np.ndarray):
    """A copy of ``table`` with row parameters shifted by dgamma (4 per row: a, alpha, d, theta)."""
    model = ParamModel(table)
    return model.table_from_gamma(_gamma(model, np.asarray(dgamma, float)))


def dh_jacobian(table, q, eps: float = 1e-7) -> np.ndarray:
    """Phi (3, 4N): d tool position / d (a, alpha, d, theta) of every row, central differences."""
    model = ParamModel(table)
    n = 4 * table.n_rows
    Phi = np.empty((3, n))
    for k in range(n):
        e = np.zeros(n)
        e[k] = eps
        Phi[:, k] = (_tool_p(model, _gamma(model, e), q) - _tool_p(model, _gamma(model, -e), q)) / (
            2 * eps
        )
    return Phi


def repeatability(robot, q, sigma_q: float, samples: int = 20000, seed: int = 0) -> dict:
    """Tool-position scatter from joint noise: first-order prediction vs Monte Carlo."""
    J = robot.jacobian(q, None, "local_world_aligned")[:3]
    cov = sigma_q**2 * J @ J.T
    rng = np.random.default_rng(seed)
    Q = q + sigma_q * rng.standard_normal((samples, robot.nq))
    P = robot.fk_batch(Q)[:, :3, 3]
    cov_mc = np.cov(P.T)
    return {
        "sigma_q": sigma_q,
        "cov_pred": cov,
        "cov_mc": cov_mc,
        "rms_pred": float(np.sqrt(np.trace(cov))),
        "rms_mc": float(np.sqrt(np.trace(cov_mc))),
        "mean_offset_mc": float(np.linalg.norm(P.mean(0) - robot.fk(q)[:3, 3])),
        "points": P[:2000],
    }


def accuracy(
    table, q, sigma_len: float, sigma_ang: float, samples: int = 300, seed: int = 0
) -> dict:
    """Systematic tool offset from random DH errors: first order vs Monte Carlo."""
    q = np.asarray(q, float)
    model = ParamModel(table)
    Phi = dh_jacobian(table, q)
    sig = np.tile([sigma_len, sigma_ang, sigma_len, sigma_ang], table.n_rows)
    rng = np.random.default_rng(seed)
    p0 = _tool_p(model, model.gamma0, q)
    off_mc, off_lin = [], []
    for _ in range(samples):
        dg = sig * rng.standard_normal(len(sig))
        off_mc.append(_tool_p(model, _gamma(model, dg), q) - p0)
        off_lin.append(Phi @ dg)
    off_mc, off_lin = np.array(off_mc), np.array(off_lin)
    return {
        "sigma_len": sigma_len,
        "sigma_ang": sigma_ang,
        "rms_pred": float(np.sqrt(np.trace(Phi @ np.diag(sig**2) @ Phi.T))),
        "rms_mc": float(np.sqrt(np.mean(np.sum(off_mc**2, 1)))),
        "max_linearisation_error": float(np.max(np.linalg.norm(off_mc - off_lin, axis=1))),
        "offsets": off_mc,
    }


__all__ = ["accuracy", "dh_jacobian", "perturbed", "repeatability"]
