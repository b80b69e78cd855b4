"""Calibration cases: PUMA, Hayati misalignment, honest std, robust loss, planned poses."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from robokin.calibration import ParamModel, Weights, calibrate, measure
from robokin.calibration.planning import plan_poses
from robokin.calibration.simulate import random_configurations
from robokin.catalog import load_table

SIGMA = 2e-5


def held_out(table, truth, n=300, seed=99):
    """RMS position error [m] of ``table`` against ``truth`` at fresh configurations."""
    Q = random_configurations(truth, n, np.random.default_rng(seed))
    m, mt = ParamModel(table), ParamModel(truth)
    d = m.tool_poses(m.gamma0, Q)[:, :3, 3] - mt.tool_poses(mt.gamma0, Q)[:, :3, 3]
    return float(np.sqrt(np.mean(np.sum(d**2, axis=1))))


def puma_truth(rng, beta=0.0):
    """The truth: 1 mm on every length, 0.1 deg on every angle (random signs)."""
    nominal = load_table("puma560")
    model = ParamModel(nominal)
    gamma = model.gamma0.copy()
    n = nominal.n_rows
    gamma[:n] += 1e-3 * rng.choice([-1, 1], n)  # a
    gamma[n : 2 * n] += np.radians(0.1) * rng.choice([-1, 1], n)  # alpha
    gamma[2 * n : 3 * n] += 1e-3 * rng.choice([-1, 1], n)  # d
    gamma[3 * n : 4 * n] += np.radians(0.1) * rng.choice([-1, 1], n)  # theta
    gamma[model.index("beta", 2)] = beta  # joints 2 and 3 are parallel: row 2 (dh)
    return nominal, model.table_from_gamma(gamma)


def noise_floor(p, poses):
    """Expected held-out RMS position error (norm) of a fit to l positions: sigma sqrt(p / l).

    The hat matrix's trace p spreads over the 3 l position rows: variance sigma^2 p / (3 l)
    per coordinate, sigma^2 p / l for the error vector's squared norm (full-pose data,
    with more rows, do better).
    """
    return SIGMA * np.sqrt(p / poses)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_puma_case_converges_and_reaches_the_noise_floor(seed):
    rng = np.random.default_rng(seed)
    nominal, truth = puma_truth(rng)
    meas = measure(truth, random_configurations(nominal, 60, rng), SIGMA, rng)
    result = calibrate(nominal, meas, weights=Weights(SIGMA))  # default: auto, l2
    assert result.converged, result.solution.message
    rep = result.report()
    assert rep["parameterization"]["hayati_rows"] == [2]
    p = len(result.identifiable)
    after, before = held_out(result.table, truth), held_out(nominal, truth)
    assert after < 2.0 * noise_floor(p, 60), (after, noise_floor(p, 60))
    assert after * 20 < before
    # nothing estimated with a std above its plausible error; the held ones are named
    for entry in rep["parameters"]:
        if entry["identifiable"]:
            assert entry["std"] <= entry["plausible_error"]
        else:
            assert entry["held_because"] in ("no effect", "dependent", "noise")
            assert entry["name"] in result.unidentifiable


def test_puma_default_weights_also_converge():
    """With the default weights (1e-4 m, five times the noise)."""
    rng = np.random.default_rng(5)
    nominal, truth = puma_truth(rng)
    meas = measure(truth, random_configurations(nominal, 60, rng), SIGMA, rng)
    result = calibrate(nominal, meas)
    assert result.converged, result.solution.message
    assert held_out(result.table, truth) < 2.0 * noise_floor(len(result.identifiable), 60)


@pytest.mark.parametrize("pose", [False, True])
@pytest.mark.slow
def test_parallel_axes_misalignment_needs_hayati_rows(pose):
    """A tilt of joint 3's axis about y_2 (beta_2 = 1 mrad) is not a standard DH table."""
    rng = np.random.default_rng(21)
    nominal, truth = puma_truth(rng, beta=1e-3)
    poses = 120
    meas = measure(truth, random_configurations(nominal, poses, rng), SIGMA, rng, pose)
    w = Weights(SIGMA, SIGMA)
    hay = calibrate(nominal, meas, weights=w, parameterization="hayati")
    auto = calibrate(nominal, meas, weights=w)
    plain = calibrate(nominal, meas, weights=w, parameterization="dh", max_iter=200)
    floor = noise_floor(len(hay.identifiable), poses)
    assert hay.converged and auto.converged
    assert held_out(hay.table, truth) < 2.0 * floor
    assert held_out(auto.table, truth) < 2.0 * floor
    assert hay.table.rows[1].beta == pytest.approx(1e-3, abs=3e-5)
    assert held_out(plain.table, truth) > 4.0 * floor  # standard DH cannot get there


@pytest.mark.parametrize(("pose", "draws"), [(False, 40), (True, 40)])
@pytest.mark.slow
def test_std_is_honest_z_scores_have_unit_spread(pose, draws):
    """Monte Carlo: (estimate - truth) / std over repeated noise draws has spread ~1."""
    rng = np.random.default_rng(31 + pose)
    nominal = load_table("puma560")
    Q = random_configurations(nominal, 50, rng)
    w = Weights(SIGMA, SIGMA)
    model = ParamModel(nominal)
    # the estimated set at this design, and a truth that differs from nominal only there
    probe = calibrate(nominal, measure(nominal, Q, SIGMA, rng, pose), weights=w)
    kept = probe.solution.identifiability.kept
    gamma = model.gamma0.copy()
    gamma[kept] += rng.normal(0.0, 5e-4, kept.size)
    truth = model.table_from_gamma(gamma)
    z = []
    for _ in range(draws):
        res = calibrate(nominal, measure(truth, Q, SIGMA, rng, pose), weights=w)
        assert res.converged
        sol = res.solution
        est = sol.identifiability.kept  # may add parameters that act only off nominal
        if not set(kept.tolist()) <= set(est.tolist()):
            continue  # the truth's support is not estimated: no unbiased z-score
        std = np.sqrt(np.diag(sol.covariance))
        z.extend((sol.gamma[est] - gamma[est]) / std)
    z = np.array(z)
    assert len(z) >= 0.8 * draws * kept.size
    spread = float(np.std(z))
    assert 0.8 <= spread <= 1.25, spread
    assert abs(float(np.mean(z))) < 0.15


@pytest.mark.parametrize("loss", ["huber", "cauchy"])
@pytest.mark.slow
def test_robust_loss_handles_gross_outliers_and_names_them(loss):
    rng = np.random.default_rng(41)
    nominal, truth = puma_truth(rng)
    poses = 100
    meas = measure(truth, random_configurations(nominal, poses, rng), SIGMA, rng)
    bad = np.sort(rng.choice(poses, 5, replace=False))  # 5 % gross outliers, 2-10 mm
    p = meas.p.copy()
    p[bad] += rng.choice([-1, 1], (5, 3)) * rng.uniform(2e-3, 1e-2, (5, 3))
    meas = type(meas)(Q=meas.Q, p=p, source="<outliers>")
    robust = calibrate(nominal, meas, weights=Weights(SIGMA), loss=loss)
    plain = calibrate(nominal, meas, weights=Weights(SIGMA), max_iter=200)
    assert robust.converged
    rep = robust.report()
    assert rep["outliers"] == [int(j) + 1 for j in bad]
    assert any("outlier" in w for w in robust.warnings)
    floor = noise_floor(len(robust.identifiable), poses - 5)
    assert held_out(robust.table, truth) < 2.0 * floor
    assert held_out(plain.table, truth) > 5.0 * floor
    assert rep["noise_sigma"]["position"] == pytest.approx(SIGMA, rel=0.25)


@pytest.mark.slow
def test_planned_poses_beat_random_poses():
    """Planned (O1) vs random poses of the same count: held-out error, median over seeds.

    Each seed: a truth, 30 planned and 30 random configurations, each measured with three
    noise draws; the ratio of the mean held-out errors. (One draw alone scatters the ratio
    by about +-30 %: the planned advantage is about 10-15 % for this arm.)
    """
    nominal = load_table("puma560")
    ratios = []
    for seed in range(5):
        rng = np.random.default_rng(100 + seed)
        _, truth = puma_truth(rng)
        plan = plan_poses(nominal, 30, candidates=600, criterion="O1", seed=seed)
        lo, hi = nominal.lower_limits(), nominal.upper_limits()
        assert np.all(plan["Q"] >= lo) and np.all(plan["Q"] <= hi)
        assert plan["index"] > plan["index_random"]
        errs = []
        for Q in (plan["Q"], random_configurations(nominal, 30, rng)):
            e = []
            for _ in range(3):
                res = calibrate(nominal, measure(truth, Q, SIGMA, rng), weights=Weights(SIGMA))
                assert res.converged
                e.append(held_out(res.table, truth))
            errs.append(np.mean(e))
        ratios.append(errs[0] / errs[1])
    assert float(np.median(ratios)) < 1.0, ratios
    assert sum(r < 1.0 for r in ratios) >= 4, ratios


@pytest.mark.parametrize("criterion", ["O1", "O3", "D"])
@pytest.mark.slow
def test_plan_poses_index_beats_random(criterion):
    plan = plan_poses(load_table("stanford"), 25, candidates=300, criterion=criterion, seed=3)
    assert plan["Q"].shape == (25, 6)
    assert plan["index"] > plan["index_random"] > 0


@pytest.mark.slow
@pytest.mark.parametrize("name", ["puma560", "stanford", "ur5", "panda", "anthropomorphic_6r"])
@pytest.mark.parametrize("pose", [False, True])
@pytest.mark.parametrize("identify", ["dh", "dh,base,tool"])
def test_solver_converges_on_every_case(name, pose, identify):
    """Position-only and full pose, with and without base and tool: converged, at the floor."""
    nominal = load_table(name)
    frames = "base" in identify
    rng = np.random.default_rng(len(name) + 2 * pose + frames)
    from robokin.calibration.simulate import perturb_table

    truth = perturb_table(nominal, 1e-3, rng, frames=frames, beta=True)
    poses = 80
    meas = measure(truth, random_configurations(nominal, poses, rng), SIGMA, rng, pose)
    result = calibrate(nominal, meas, identify=identify, weights=Weights(SIGMA, SIGMA))
    assert result.converged, result.solution.message
    floor = noise_floor(len(result.identifiable), poses)
    assert held_out(result.table, truth) < 2.5 * floor


@pytest.mark.slow
def test_mdh_hayati_rows_recover_a_parallel_misalignment():
    """The same with a modified-DH PUMA (dh-from-urdf of the catalog arm): beta on row 3."""
    from robokin.calibration.model import hayati_rows
    from robokin.calibration.simulate import perturb_table
    from robokin.description import urdf_from_table
    from robokin.extract import table_from_urdf_text

    mdh = table_from_urdf_text(urdf_from_table(load_table("puma560")), convention="mdh")
    assert mdh.convention == "mdh" and hayati_rows(mdh) == (3,)
    rng = np.random.default_rng(8)
    truth = perturb_table(mdh, 1e-3, rng)
    truth = truth.with_rows(
        [replace(r, beta=1e-3) if i == 3 else r for i, r in enumerate(truth.rows, 1)]
    )
    meas = measure(truth, random_configurations(mdh, 120, rng), SIGMA, rng)
    auto = calibrate(mdh, meas, weights=Weights(SIGMA))
    plain = calibrate(mdh, meas, weights=Weights(SIGMA), parameterization="dh", max_iter=200)
    floor = noise_floor(len(auto.identifiable), 120)
    assert auto.converged
    assert held_out(auto.table, truth) < 2.0 * floor
    assert held_out(plain.table, truth) > 4.0 * floor
    assert auto.table.rows[2].beta == pytest.approx(1e-3, abs=3e-5)
