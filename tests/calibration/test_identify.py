"""Identification on synthetic data (seeded)."""

from __future__ import annotations

import numpy as np
import pytest

from robokin.calibration import ParamModel, Weights, calibrate, measure, simulate
from robokin.calibration.simulate import random_configurations
from robokin.catalog import load_table
from robokin.errors import ConvergenceError, MeasurementError


def held_out_rms(table, truth, seed=99, n=400, pose=False):
    """RMS position error [m] at fresh configurations, and the worst entry of the
    position (or, with pose, of the whole 4x4 pose) difference."""
    Q = random_configurations(truth, n, np.random.default_rng(seed))
    m, mt = ParamModel(table), ParamModel(truth)
    diff = m.tool_poses(m.gamma0, Q) - mt.tool_poses(mt.gamma0, Q)
    worst = np.abs(diff if pose else diff[:, :3, 3]).max()
    return float(np.sqrt(np.mean(np.sum(diff[:, :3, 3] ** 2, axis=1)))), float(worst)


@pytest.mark.parametrize(
    ("name", "pose", "identify"),
    [
        ("stanford", False, "dh"),
        ("stanford", True, "dh,tool"),
        ("planar_3r_mdh", True, "dh"),
        ("anthropomorphic_6r", False, "dh"),
        ("puma560", True, "dh,base,tool"),
    ],
)
def test_noise_free_data_recover_the_truth(name, pose, identify):
    nominal = load_table(name)
    meas, truth = simulate(
        nominal, 60, 0.0, seed=11, orientation=pose, perturb_frames="base" in identify
    )
    result = calibrate(nominal, meas, identify=identify)
    assert result.converged
    rms, worst = held_out_rms(result.table, truth, pose=pose)
    assert worst < 1e-9, worst
    assert held_out_rms(nominal, truth)[0] > 1e-4  # the nominal model is far off


# Expected error of the fitted model at fresh configurations: sigma * sqrt(p / l)
# (trace of the hat matrix = p, spread over l poses). Band checked: [0.4, 2.0] x that.
@pytest.mark.parametrize(
    ("name", "pose", "seed"),
    [
        ("stanford", False, 1),
        ("stanford", True, 2),
        ("anthropomorphic_6r", False, 3),
        ("planar_3r_mdh", False, 4),
    ],
)
def test_noisy_data_error_near_prediction(name, pose, seed):
    nominal = load_table(name)
    sigma, poses = 2e-5, 150
    meas, truth = simulate(nominal, poses, sigma, seed=seed, orientation=pose)
    result = calibrate(nominal, meas, weights=Weights(sigma, sigma))
    assert result.converged
    p = len(result.identifiable)
    predicted = sigma * np.sqrt(p / poses)
    after = held_out_rms(result.table, truth)[0]
    before = held_out_rms(nominal, truth)[0]
    assert 0.4 * predicted < after < 2.0 * predicted, (after, predicted)
    assert after * 50 < before
    assert result.noise_sigma["position"] == pytest.approx(sigma, rel=0.15)
    if pose:
        assert result.noise_sigma["orientation"] == pytest.approx(sigma, rel=0.15)
    assert result.fit_after["position_rms"] < result.fit_before["position_rms"] / 50


def test_unidentifiable_parameters_are_reported_and_held():
    nominal = load_table("planar_3r")  # planar: every joint axis parallel
    meas, _ = simulate(nominal, 50, 1e-5, seed=5)
    result = calibrate(nominal, meas, identify="dh,base,tool")
    held = set(result.unidentifiable)
    # exact redundancies whatever the perturbation (base and tool of the truth are nominal):
    # position data do not see tool rotations, nor alpha_3 (its axis passes through tool0)
    assert {"alpha_3", "tool.roll", "tool.pitch", "tool.yaw"} <= held
    assert held & {"base.yaw", "theta_1"}  # the same rotation about world z
    assert held & {"base.z", "d_1"}  # the same translation along world z
    assert held & {"tool.x", "a_3"}  # the same translation along x_3
    rep = result.report()
    assert rep["identifiable"] == len(result.identifiable) == rep["rank"]
    assert rep["identifiable"] + len(rep["unidentifiable"]) == rep["candidates"] == 24
    by_name = {p["name"]: p for p in rep["parameters"]}
    for name in held:
        assert not by_name[name]["identifiable"]
        assert by_name[name]["delta"] == 0.0
    # auto parameterisation: beta instead of d on the parallel pairs, reported
    assert rep["parameterization"]["hayati_rows"] == [1, 2]
    assert {"beta_1", "beta_2"} <= set(by_name) and "d_1" not in by_name
    assert not any("parallel" in w for w in result.warnings)
    plain = calibrate(nominal, meas, identify="dh", parameterization="dh")
    assert any("parallel" in w and "rows 1 and 2" in w for w in plain.warnings)
    assert plain.report()["parameterization"]["hayati_rows"] == []


def test_too_few_measurements():
    nominal = load_table("stanford")
    meas, _ = simulate(nominal, 5, 1e-5, seed=5)  # 15 equations: fewer than parameters
    with pytest.raises(MeasurementError, match="5 poses give 15 equations, not enough"):
        calibrate(nominal, meas)


def test_convergence_flag_and_strict():
    nominal = load_table("stanford")
    meas, _ = simulate(nominal, 60, 1e-5, seed=6, perturb=1e-2)
    result = calibrate(nominal, meas, max_iter=1)
    assert not result.converged and result.solution.iterations == 1
    assert any("not converged" in w for w in result.warnings)
    with pytest.raises(ConvergenceError):
        calibrate(nominal, meas, max_iter=1, strict=True)


def test_validation_data():
    nominal = load_table("planar_3r_mdh")
    meas, truth = simulate(nominal, 30, 1e-5, seed=8, orientation=True)
    held = measure(
        truth,
        random_configurations(truth, 30, np.random.default_rng(9)),
        1e-5,
        np.random.default_rng(10),
        orientation=True,
    )
    a = calibrate(nominal, meas, validate=held)
    assert a.validate_after["position_rms"] < a.validate_before["position_rms"] / 50
