"""Few poses: calibrate whenever the stacked Jacobian has full rank (equations, not poses)."""

from __future__ import annotations

import numpy as np
import pytest

from robokin.calibration import calibrate, errors, measure, simulate
from robokin.calibration.model import ParamModel
from robokin.calibration.simulate import random_configurations
from robokin.cli.main import main
from robokin.sources import table_from_source

NOISE = 1e-5


@pytest.mark.parametrize("seed", [0, 1])
def test_fifteen_full_puma_poses_calibrate_near_the_noise_floor(seed):
    table = table_from_source("puma560")
    meas, truth = simulate(table, poses=15, noise=NOISE, orientation=True, seed=seed)
    rng = np.random.default_rng(100 + seed)
    held = measure(truth, random_configurations(table, 200, rng), NOISE, rng, orientation=True)
    result = calibrate(table, meas, identify="dh", validate=held)
    true_model = ParamModel(truth)
    floor = errors(true_model, true_model.gamma0, held)["position_rms"]
    assert len(result.identifiable) == 24
    assert result.validate_after["position_rms"] < 2.5 * floor
    assert result.validate_before["position_rms"] > 10 * floor


@pytest.mark.slow
def test_ten_pose_plan_is_accepted(tmp_path, capsys):
    plan, meas, out = tmp_path / "plan.csv", tmp_path / "m.csv", tmp_path / "cal.yaml"
    assert main(["plan-poses", "puma560", "--poses", "10", "--pose", "-o", str(plan)]) == 0
    argv = ["simulate", "puma560", "--poses", "10", "--noise", "1e-5", "--pose"]
    assert main(argv + ["--poses-file", str(plan), "-o", str(meas)]) == 0
    capsys.readouterr()
    assert main(["calibrate", "puma560", str(meas), "-o", str(out)]) == 0
    assert out.exists()


def test_too_few_equations_still_refused():
    table = table_from_source("puma560")
    meas, _ = simulate(table, poses=3, noise=NOISE, seed=0)  # 9 position equations
    from robokin.errors import MeasurementError

    with pytest.raises(MeasurementError, match="equations"):
        calibrate(table, meas, identify="dh")


def test_a_large_real_offset_is_not_held_as_noise():
    """-50 mrad on one joint with the 2 mrad default plausible error: estimated."""
    table = table_from_source("puma560")
    model = ParamModel(table)
    gamma = model.gamma0.copy()
    gamma[model.index("theta", 5)] -= 0.05
    truth = model.table_from_gamma(gamma)
    rng = np.random.default_rng(7)
    meas = measure(truth, random_configurations(table, 20, rng), 1e-2, rng, orientation=True)
    result = calibrate(table, meas, identify="dh")
    assert "theta_5" in result.identifiable
    est = result.table.rows[4].theta - table.rows[4].theta
    assert abs(est + 0.05) < 0.02


@pytest.mark.parametrize(
    "option", [["--sigma-position", "1e-300"], ["--plausible", "1e-300,1e-300"]]
)
def test_tiny_sigma_or_plausible_is_one_line_exit_2(tmp_path, capsys, option):
    meas, out = tmp_path / "m.csv", tmp_path / "cal.yaml"
    assert main(["simulate", "planar_2r", "--poses", "20", "--noise", "1e-5", "-o", str(meas)]) == 0
    capsys.readouterr()
    assert main(["calibrate", "planar_2r", str(meas), "-o", str(out)] + option) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and option[0] in err[0] and "internal error" not in err[0]
    assert not out.exists()


def test_table_fit_far_above_the_noise_exits_1(tmp_path, capsys):
    meas, out = tmp_path / "m.csv", tmp_path / "cal.yaml"
    argv = ["simulate", "puma560", "--poses", "40", "--noise", "5e-3", "-o", str(meas)]
    assert main(argv) == 0
    capsys.readouterr()
    assert main(["calibrate", "puma560", str(meas), "-o", str(out)]) == 1  # sigma 1e-4 m
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "calibration failed: the residual stays at" in err[0]
    assert not out.exists()
    argv = ["calibrate", "puma560", str(meas), "-o", str(out), "--sigma-position", "5e-3"]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "(gain" not in text and "warning: not identifiable" not in text
    assert "measurement noise estimated from the residuals" in text


@pytest.mark.slow
def test_plot_and_html_report(tmp_path, capsys):
    meas, held, out = tmp_path / "m.csv", tmp_path / "h.csv", tmp_path / "cal.yaml"
    png, page = tmp_path / "cal.png", tmp_path / "cal.html"
    for path, seed in ((meas, "1"), (held, "2")):
        argv = ["simulate", "puma560", "--poses", "30", "--noise", "1e-5", "--seed", seed]
        assert main(argv + ["-o", str(path)]) == 0
    argv = ["calibrate", "puma560", str(meas), "--validate", str(held), "-o", str(out)]
    assert main(argv + ["--plot", str(png), "--report-html", str(page)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    text = page.read_text()
    assert "data:image/png;base64," in text and "<table" in text and "a_2" in text


def test_offsets_group_of_a_table_is_the_joint_zeros():
    table = table_from_source("stanford")  # revolute and prismatic rows
    model = ParamModel(table)
    from robokin.calibration.model import parse_identify

    groups = parse_identify("offsets")
    mask = model.candidates(groups)
    names = {model.names[j] for j in np.flatnonzero(mask)}
    expected = {
        f"{'theta' if r.joint == 'revolute' else 'd'}_{i}"
        for i, r in enumerate(table.rows, 1)
        if i in table.active_rows
    }
    assert names == expected and len(names) == table.nq
    assert parse_identify("frame,markers") == ("base", "tool")


def test_validation_poses_outside_the_fitting_ranges_are_warned_for_a_table():
    table = table_from_source("puma560")
    rng = np.random.default_rng(31)
    Q = rng.uniform(-0.6, 0.6, (60, 6))
    meas, truth = simulate(table, poses=60, noise=1e-5, seed=3, Q=Q)
    Qh = rng.uniform(-0.5, 0.5, (20, 6))
    Qh[[1, 4], 2] = 1.5  # q3 beyond the fitted range
    held, _ = simulate(truth, poses=20, noise=1e-5, perturb=0.0, seed=4, Q=Qh)
    result = calibrate(table, meas, identify="dh", validate=held)
    hits = [w for w in result.warnings if "validation poses lie outside" in w]
    assert len(hits) == 1 and hits[0].startswith("2 of 20") and "(q3)" in hits[0]
    inside, _ = simulate(truth, poses=5, noise=1e-5, perturb=0.0, seed=5, Q=Qh[5:10])
    result = calibrate(table, meas, identify="dh", validate=inside)
    assert not any("validation poses lie outside" in w for w in result.warnings)
