"""Accuracy vs repeatability (notes 2.10.1: "dokladnosc", "powtarzalnosc").

- Repeatability: joint encoder noise dq ~ N(0, Sigma_q) scatters the tool
  position around its mean; to first order cov_p = J_p Sigma_q J_p^T
  (J_p: position rows of the LOCAL_WORLD_ALIGNED Jacobian).
- Accuracy: DH parameter errors dgamma (a, alpha, d, theta per row) move the
  *mean* pose away from the commanded one: dp ~= Phi dgamma, Phi = dp/dgamma by
  central finite differences of the DH table's FK with its numbers varied
  (:class:`robokin.kinematics.dh_chain.DHChain`, the FK calibration uses).
  For dgamma ~ N(0, Sigma_g): E|dp|^2 = trace(Phi Sigma_g Phi^T).

Both predictions are checked against Monte Carlo. The Monte-Carlo samples run
as chunks on an executor (:mod:`robokin.parallel`): chunk k draws from
``SeedSequence(seed).spawn(n)[k]``, the chunks come from the sample count only,
and their moments are merged in order (:class:`~robokin.parallel.moments.Moments`),
so the result is the same in-process, on local processes and on Dask, and only
a bounded subsample of the raw points is kept.
"""

from __future__ import annotations

import numpy as np

from robokin.kinematics.dh_chain import DHChain, DHParams
from robokin.parallel import LocalExecutor, chunk_seeds, chunk_slices, run_job
from robokin.parallel.moments import Moments
from robokin.parallel.robots import robot_from_spec, spec_from_robot

#: The row parameters of the accuracy study, in this order per row (no Hayati beta).
ROW_KINDS = ("a", "alpha", "d", "theta")
KEEP = 2000  # raw points / offsets returned (the first ones, for plots)
FK_PER_CHUNK = 1.0e5  # repeatability: joint samples per chunk (batched FK, ~0.05 s)
TABLES_PER_CHUNK = 100  # accuracy: perturbed tables per chunk (~1 ms each)


def _shifted(params: DHParams, dgamma: np.ndarray) -> DHParams:
    """``params`` with (a, alpha, d, theta) of row 1, row 2, ... shifted by dgamma (4 N,)."""
    dg = np.asarray(dgamma, float).reshape(-1, len(ROW_KINDS))
    return params.shifted(**{k: dg[:, j] for j, k in enumerate(ROW_KINDS)})


def _tool_p(chain: DHChain, params: DHParams, q) -> np.ndarray:
    return chain.tool_poses(params, np.asarray(q, float)[None, :])[0, :3, 3]


def perturbed(table, dgamma: np.ndarray):
    """A copy of ``table`` with row parameters shifted by dgamma (4 per row: a, alpha, d, theta)."""
    DHChain(table)  # refuses a closed chain
    return _shifted(DHParams.from_table(table), dgamma).table(table)


def dh_jacobian(table, q, eps: float = 1e-7) -> np.ndarray:
    """Phi (3, 4N): d tool position / d (a, alpha, d, theta) of every row, central differences."""
    chain, params = DHChain(table), DHParams.from_table(table)
    n = 4 * table.n_rows
    Phi = np.empty((3, n))
    for k in range(n):
        e = np.zeros(n)
        e[k] = eps
        plus, minus = _shifted(params, e), _shifted(params, -e)
        Phi[:, k] = (_tool_p(chain, plus, q) - _tool_p(chain, minus, q)) / (2 * eps)
    return Phi


def _run(executor, fn, tasks, label, progress, d):
    """Fold (Moments, kept rows, extra) over the tasks; the executor is closed if it is ours."""
    own = executor is None
    executor = LocalExecutor(1) if own else executor

    def fold(state, part):
        moments, kept, extra = part
        state[0] = state[0].merge(moments)
        have = sum(len(k) for k in state[1])  # rows kept so far (<= KEEP)
        if have < KEEP:
            state[1].append(kept[: KEEP - have])
        state[2] = max(state[2], extra)
        return state

    try:
        init = [Moments.empty(d), [], 0.0]
        mom, kept, extra = run_job(executor, fn, tasks, fold, init, label, progress)
    finally:
        if own:
            executor.close()
    kept = np.concatenate(kept) if kept else np.zeros((0, d))
    return mom, kept[:KEEP], extra


def _repeatability_chunk(task):
    """Worker side: (moments of p - p(q), the first points, 0) of one chunk of joint noise."""
    spec, q, sigma_q, n, seedseq = task
    robot = robot_from_spec(spec)
    Q = q + sigma_q * np.random.default_rng(seedseq).standard_normal((n, robot.nq))
    P = robot.fk_batch(Q)[:, :3, 3]
    return Moments.of(P - robot.fk(q)[:3, 3]), P[:KEEP], 0.0


def repeatability(
    robot,
    q,
    sigma_q: float,
    samples: int = 20000,
    seed: int = 0,
    executor=None,
    progress: bool | None = None,
) -> dict:
    """Tool-position scatter from joint noise: first-order prediction vs Monte Carlo.

    Args:
        robot: The robot.
        q: (nq,) configuration [rad or m].
        sigma_q: Joint noise standard deviation [rad or m], every joint.
        samples: Monte-Carlo joint samples.
        seed: Seed of the samples (one child seed per chunk).
        executor: A :class:`robokin.parallel.Executor` (default: in-process).
        progress: Progress bar on stderr (default: when a terminal).

    Returns:
        ``sigma_q``, ``cov_pred`` and ``cov_mc`` (3, 3) [m^2], ``rms_pred`` and
        ``rms_mc`` [m], ``mean_offset_mc`` [m] (|mean p - p(q)|), ``points``
        (the first <= 2000 sampled tool positions, (n, 3) [m]).
    """
    q = np.asarray(q, float)
    J = robot.jacobian(q, None, "local_world_aligned")[:3]
    cov = sigma_q**2 * J @ J.T
    slices = chunk_slices(int(samples), 1.0, FK_PER_CHUNK)
    seeds = chunk_seeds(seed, len(slices))
    spec = spec_from_robot(robot)
    tasks = [(spec, q, sigma_q, s.stop - s.start, ss) for s, ss in zip(slices, seeds, strict=True)]
    mom, points, _ = _run(executor, _repeatability_chunk, tasks, "repeatability", progress, 3)
    return {
        "sigma_q": sigma_q,
        "cov_pred": cov,
        "cov_mc": mom.cov,
        "rms_pred": float(np.sqrt(np.trace(cov))),
        "rms_mc": float(np.sqrt(np.trace(mom.cov))),
        "mean_offset_mc": float(np.linalg.norm(mom.mean)),
        "points": points,
    }


def _accuracy_chunk(task):
    """Worker side: (moments of the offsets, the first offsets, max |MC - linear|) of a chunk."""
    table, q, sig, Phi, n, seedseq = task
    chain, params = DHChain(table), DHParams.from_table(table)
    rng = np.random.default_rng(seedseq)
    p0 = _tool_p(chain, params, q)
    dG = sig * rng.standard_normal((n, len(sig)))
    off = np.array([_tool_p(chain, _shifted(params, dg), q) - p0 for dg in dG]).reshape(n, 3)
    lin = dG @ Phi.T
    err = float(np.max(np.linalg.norm(off - lin, axis=1))) if n else 0.0
    return Moments.of(off), off[:KEEP], err


def accuracy(
    table,
    q,
    sigma_len: float,
    sigma_ang: float,
    samples: int = 300,
    seed: int = 0,
    executor=None,
    progress: bool | None = None,
) -> dict:
    """Systematic tool offset from random DH errors: first order vs Monte Carlo.

    Args:
        table: The nominal DH table.
        q: (nq,) configuration [rad or m].
        sigma_len: Standard deviation of the a and d errors [m].
        sigma_ang: Standard deviation of the alpha and theta errors [rad].
        samples: Monte-Carlo tables.
        seed: Seed of the errors (one child seed per chunk).
        executor: A :class:`robokin.parallel.Executor` (default: in-process).
        progress: Progress bar on stderr (default: when a terminal).

    Returns:
        ``sigma_len``, ``sigma_ang``, ``rms_pred`` and ``rms_mc`` [m] (rms tool
        offset), ``max_linearisation_error`` [m] (max |offset - Phi dgamma|),
        ``offsets`` (the first <= 2000 Monte-Carlo offsets, (n, 3) [m]).
    """
    q = np.asarray(q, float)
    Phi = dh_jacobian(table, q)
    sig = np.tile([sigma_len, sigma_ang, sigma_len, sigma_ang], table.n_rows)
    slices = chunk_slices(int(samples), 1.0, TABLES_PER_CHUNK)
    seeds = chunk_seeds(seed, len(slices))
    tasks = [
        (table, q, sig, Phi, s.stop - s.start, ss) for s, ss in zip(slices, seeds, strict=True)
    ]
    mom, offsets, lin_err = _run(executor, _accuracy_chunk, tasks, "accuracy", progress, 3)
    return {
        "sigma_len": sigma_len,
        "sigma_ang": sigma_ang,
        "rms_pred": float(np.sqrt(np.trace(Phi @ np.diag(sig**2) @ Phi.T))),
        "rms_mc": mom.rms,
        "max_linearisation_error": lin_err,
        "offsets": offsets,
    }


__all__ = ["accuracy", "dh_jacobian", "perturbed", "repeatability"]
