"""Monte-Carlo calibration study: how well does calibration recover a perturbed robot?

One trial (seeded by its own child of ``SeedSequence(seed)``, drawn in this order):

1. a truth: the nominal table with normal errors of sigma ``perturb`` on every
   DH parameter (and on the base and tool frames when those are identified),
   :func:`~robokin.calibration.simulate.perturb_table`;
2. ``poses`` configurations uniform inside the limits (or the given ones, e.g.
   planned by :func:`~robokin.calibration.planning.plan_poses`);
3. measurements of the truth with noise sigma ``noise`` (full pose with
   ``orientation``), :func:`~robokin.calibration.simulate.measure`;
4. :func:`~robokin.calibration.calibrate` with weights at the true noise;
5. the held-out error: RMS over ``validation`` fresh configurations of
   |p_model(q) - p_truth(q)| (noise free) for the nominal table (*before*) and
   the calibrated one (*after*) [m].

Trials run in chunks on an executor (:mod:`robokin.parallel`): the chunks come
from the trial count only and each chunk returns the moments of its
(before, after) pairs, merged in trial order, so the study is the same on
every engine and never holds the trials' measurements.
"""

from __future__ import annotations

import numpy as np

from robokin.errors import RobokinError
from robokin.parallel import LocalExecutor, chunk_seeds, chunk_slices, run_job
from robokin.parallel.moments import Moments

CALIBRATION_POSES_PER_CHUNK = 2000.0  # measured poses per chunk (a 6R fit of 50 poses: ~0.1 s)


def _held_out(model, gamma_a, gamma_b, V) -> float:
    """RMS over configurations V of the tool-position difference of two models [m]."""
    d = model.tool_poses(gamma_a, V)[:, :3, 3] - model.tool_poses(gamma_b, V)[:, :3, 3]
    return float(np.sqrt(np.mean(np.sum(d**2, axis=1))))


def one_trial(table, spec: dict, seedseq) -> tuple[float, float, bool, int]:
    """(held-out before [m], after [m], converged, iterations) of one trial (module docstring)."""
    from robokin.calibration.api import calibrate
    from robokin.calibration.identify import Weights
    from robokin.calibration.model import ParamModel, parse_identify
    from robokin.calibration.simulate import measure, perturb_table, random_configurations

    rng = np.random.default_rng(seedseq)
    groups = parse_identify(spec["identify"])
    frames = "base" in groups or "tool" in groups
    truth = perturb_table(table, spec["perturb"], rng, frames=frames)
    Q = spec["Q"] if spec["Q"] is not None else random_configurations(table, spec["poses"], rng)
    meas = measure(truth, Q, spec["noise"], rng, spec["orientation"])
    weights = Weights(spec["noise"], spec["noise"])
    res = calibrate(table, meas, identify=spec["identify"], weights=weights)
    V = random_configurations(table, spec["validation"], rng)
    model = ParamModel(table)
    g_truth = model.gamma_from_table(truth)
    before = _held_out(model, model.gamma0, g_truth, V)
    after = _held_out(model, res.solution.gamma, g_truth, V)
    return before, after, bool(res.converged), int(res.solution.iterations)


def _trials_chunk(task):
    """Worker side: (moments of (before, after), max after, converged, iterations) of a chunk."""
    table, spec, seeds = task
    rows = [one_trial(table, spec, ss) for ss in seeds]
    X = np.array([[b, a] for b, a, _, _ in rows]).reshape(-1, 2)
    return (
        Moments.of(X),
        float(X[:, 1].max()) if len(X) else 0.0,
        sum(c for _, _, c, _ in rows),
        sum(i for _, _, _, i in rows),
    )


def calibration_study(
    table,
    trials: int = 20,
    poses: int = 50,
    noise: float = 2e-5,
    perturb: float = 1e-3,
    seed: int = 0,
    identify="dh",
    orientation: bool = False,
    Q: np.ndarray | None = None,
    validation: int = 200,
    executor=None,
    progress: bool | None = None,
) -> dict:
    """Run ``trials`` simulated calibrations of ``table`` (module docstring).

    Args:
        table: Nominal DH table.
        trials: Number of trials (each a new truth, configurations and noise).
        poses: Measured configurations per trial (ignored when ``Q`` is given).
        noise: Measurement noise sigma [m] (and [rad] for full-pose data).
        perturb: Sigma of the truth's parameter errors [m for lengths, rad for angles].
        seed: Seed of the study (trial k uses child k of ``SeedSequence(seed)``).
        identify: Parameter groups calibrated (``dh``, ``dh,base,tool``...).
        orientation: Full-pose measurements (default position only).
        Q: Fixed configurations (L, nq) measured in every trial (e.g. planned).
        validation: Held-out configurations per trial.
        executor: A :class:`robokin.parallel.Executor` (default: in-process).
        progress: Progress bar on stderr (default: when a terminal).

    Returns:
        ``trials``, ``poses``, ``noise``, ``perturb``, ``converged`` (trials whose
        solver converged), ``iterations`` (mean), ``held_out_before`` and
        ``held_out_after`` (``mean``, ``std``, and for after ``max``) [m], and
        ``improvement`` (mean before / mean after).

    Raises:
        RobokinError: A trial count below 1.
    """
    if int(trials) < 1:
        raise RobokinError(f"need at least one trial, got {trials}", where="--trials")
    spec = {
        "poses": int(poses) if Q is None else len(Q),
        "noise": float(noise),
        "perturb": float(perturb),
        "identify": identify,
        "orientation": bool(orientation),
        "Q": None if Q is None else np.asarray(Q, float),
        "validation": int(validation),
    }
    seeds = chunk_seeds(seed, int(trials))
    slices = chunk_slices(int(trials), spec["poses"], CALIBRATION_POSES_PER_CHUNK)
    tasks = [(table, spec, seeds[s]) for s in slices]

    def fold(state, part):
        mom, worst, conv, iters = part
        return [state[0].merge(mom), max(state[1], worst), state[2] + conv, state[3] + iters]

    own = executor is None
    executor = LocalExecutor(1) if own else executor
    try:
        init = [Moments.empty(2), 0.0, 0, 0]
        mom, worst, conv, iters = run_job(
            executor, _trials_chunk, tasks, fold, init, "trials", progress
        )
    finally:
        if own:
            executor.close()
    std = np.sqrt(np.diag(mom.cov)) if mom.n > 1 else np.zeros(2)
    return {
        "trials": mom.n,
        "poses": spec["poses"],
        "noise": spec["noise"],
        "perturb": spec["perturb"],
        "converged": conv,
        "iterations": iters / mom.n,
        "held_out_before": {"mean": float(mom.mean[0]), "std": float(std[0])},
        "held_out_after": {"mean": float(mom.mean[1]), "std": float(std[1]), "max": worst},
        "improvement": float(mom.mean[0] / mom.mean[1]) if mom.mean[1] > 0 else None,
    }


__all__ = ["calibration_study", "one_trial"]
