"""FIGAROH's ``full_params`` level for URDF chains and ``--markers``."""

from __future__ import annotations

import json

import numpy as np
import pytest
from tiago_fixture import tiago_data, tiago_urdf_and_tree

from robokin.calibration.chain import ChainModel
from robokin.calibration.chain_select import sequential_selection, tip_origin_candidates
from robokin.cli.main import main

DATA = tiago_data()
TRAIN = DATA / "qualisys_2021-11-30_static_postures.csv"
HELD = DATA / "qualisys_2021-11-26_static_postures.csv"
needs_data = pytest.mark.skipif(not TRAIN.exists(), reason="the TIAGo data are not on this machine")


@pytest.fixture(scope="module")
def tiago():
    return tiago_urdf_and_tree()


def _origin_jacobian_pinocchio(path, model, Q, cols, h=1e-6):
    """d(tip origin in base_link)/d(placement correction), through Pinocchio."""
    import pinocchio as pin

    from robokin.description.model_io import model_from_urdf

    pm = model_from_urdf(path.read_text())
    fid, bid = pm.getFrameId("wrist_ft_tool_link"), pm.getFrameId("base_link")
    nominal = [pm.jointPlacements[pm.getJointId(j.name)].copy() for j in model.moving]

    def tip(q_row, col, step):
        k, key = divmod(col - model.sl_place.start, 6)
        jid = pm.getJointId(model.moving[k].name)
        d = np.zeros(6)
        d[key] = step
        # origin @ T(xyz) @ R(rpy), URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll)
        R = pin.rpy.rpyToMatrix(d[3], d[4], d[5])
        pm.jointPlacements[jid] = nominal[k] * pin.SE3(R, d[:3])
        data = pm.createData()
        q = pin.neutral(pm)
        for j, v in zip(model.moving, q_row, strict=True):
            q[pm.joints[pm.getJointId(j.name)].idx_q] = v
        pin.framesForwardKinematics(pm, data, q)
        pm.jointPlacements[jid] = nominal[k]
        return (data.oMf[bid].inverse() * data.oMf[fid]).translation

    J = np.zeros((3 * len(Q), len(cols)))
    for c, col in enumerate(cols):
        for i, q_row in enumerate(Q):
            J[3 * i : 3 * i + 3, c] = (tip(q_row, col, h) - tip(q_row, col, -h)) / (2 * h)
    return J


@pytest.mark.slow
def test_tip_origin_candidates_are_a_basis_of_the_origin_regressor(tiago):
    path, tree = tiago
    model = ChainModel(tree, "base_link", "wrist_ft_tool_link", ("m1",))
    cand = tip_origin_candidates(model)
    place = np.arange(model.sl_place.start, model.sl_place.stop)
    # an independent regressor: Pinocchio FK at other configurations
    rng = np.random.default_rng(7)
    lo = np.array([j.lower for j in model.moving])
    hi = np.array([j.upper for j in model.moving])
    Q = rng.uniform(lo, hi, (40, len(lo)))
    J = _origin_jacobian_pinocchio(path, model, Q, place)
    s_all = np.linalg.svd(J, compute_uv=False)
    rank_all = int(np.sum(s_all > 1e-7 * s_all[0]))
    sub = J[:, np.isin(place, cand)]
    s_sub = np.linalg.svd(sub, compute_uv=False)
    assert len(cand) == rank_all  # as many as the regressor's rank ...
    assert s_sub[-1] > 1e-7 * s_all[0]  # ... and independent: a basis
    # the last axis's tilt moves only a point off the tip origin: not a candidate
    names = {model.names[j] for j in cand}
    assert not {"arm_7_joint.roll", "arm_7_joint.pitch"} & names


def test_sequential_selection_keeps_first_and_drops_near_dependent_columns():
    rng = np.random.default_rng(3)
    a, b = rng.normal(size=(50, 1)), rng.normal(size=(50, 1))
    J = np.hstack([a, b, a + b + 1e-6 * rng.normal(size=(50, 1)), rng.normal(size=(50, 1))])
    kept, held = sequential_selection(J, first=[0, 1], rest=[2, 3])
    assert kept == [0, 1, 3] and held == [2]
    kept, _ = sequential_selection(J, first=[0, 1], rest=[2, 3], tol=1e-9)
    assert kept == [0, 1, 2, 3]


def _run(path, tmp_path, *extra):
    rep = tmp_path / "r.json"
    argv = ["calibrate", str(path), str(TRAIN), "--base", "base_link", "--tip"]
    argv += ["wrist_ft_tool_link", "--validate", str(HELD), "-o", str(tmp_path / "o.urdf")]
    assert main([*argv, "--report", str(rep), *extra]) == 0
    return json.loads(rep.read_text())


@needs_data
def test_tiago_full_params_on_point_1_reaches_figaroh(tiago, tmp_path):
    """FIGAROH full_params on this split: 31 parameters, 1.64 mm fit, 3.07 mm held out."""
    path, _ = tiago
    report = _run(path, tmp_path, "--identify", "full_params", "--markers", "m1")
    assert report["identifiable"] == 31
    assert set(report["markers"]) == {"m1"}
    assert report["rms"]["fit"]["m1"] == pytest.approx(1.64e-3, abs=0.01e-3)
    assert report["rms"]["validate"]["m1"] == pytest.approx(3.07e-3, abs=0.01e-3)
    assert report["rms"]["validate"]["m1"] <= 3.22e-3


@needs_data
@pytest.mark.parametrize(
    "extra, what",
    [
        (["--markers", "m9"], "no marker 'm9'"),
        (["--markers", ","], "at least one marker"),
    ],
)
def test_markers_option_errors_exit_2_one_line(tiago, tmp_path, capsys, extra, what):
    path, _ = tiago
    out = tmp_path / "o.urdf"
    argv = ["calibrate", str(path), str(TRAIN), "--base", "base_link", "--tip"]
    assert main([*argv, "wrist_ft_tool_link", "-o", str(out), *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("robokin: error: --markers") and what in err[-1]
    assert not out.exists()


def test_markers_option_refused_for_a_table_with_tool0_positions(tmp_path, capsys):
    meas = tmp_path / "m.csv"
    meas.write_text("q1,q2,q3,q4,q5,q6,x,y,z\n" + "0,0,0,0,0,0,0.1,0.2,0.3\n" * 30)
    argv = ["calibrate", "puma560", str(meas), "-o", str(tmp_path / "o.yaml"), "--markers", "m1"]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("robokin: error: --markers")
    assert "has no marker columns" in err[0]


def test_analytic_chain_jacobian_equals_central_differences(tiago):
    from robokin.calibration.chain_jacobian import marker_jacobian

    _, tree = tiago
    model = ChainModel(tree, "base_link", "wrist_ft_tool_link", ("m1", "m2"))
    rng = np.random.default_rng(4)
    theta = rng.normal(0.0, 0.05, model.size)  # every parameter away from nominal
    F = np.eye(4)
    F[:3, 3] = [0.2, 0.1, -0.3]
    Q = rng.uniform(-0.5, 0.5, (6, 8))
    Y, D = marker_jacobian(model, theta, F, Q)
    np.testing.assert_allclose(Y, model.predict(theta, F, Q), atol=1e-14)
    h = 1e-6
    for j in range(model.size):
        tp, tm = theta.copy(), theta.copy()
        tp[j] += h
        tm[j] -= h
        fd = (model.predict(tp, F, Q) - model.predict(tm, F, Q)) / (2 * h)
        np.testing.assert_allclose(D[..., j], fd, atol=1e-8, err_msg=model.names[j])


@pytest.mark.slow
def test_chain_fit_std_is_honest_over_noise_draws(tiago):
    """Reported std against the spread of the estimates over 20 noise draws."""
    from robokin.calibration.chain_fit import fit_chain
    from robokin.calibration.marker_file import MarkerData
    from robokin.dh.transforms import T_from_xyz_rpy

    _, tree = tiago
    markers = ("m1", "m2", "m3", "m4")
    model = ChainModel(tree, "base_link", "wrist_ft_tool_link", markers)
    rng = np.random.default_rng(11)
    lo = np.array([j.lower for j in model.moving])
    hi = np.array([j.upper for j in model.moving])
    Q = rng.uniform(lo, hi, (60, len(lo)))
    F = T_from_xyz_rpy([0.3, -0.2, 0.25], [0.01, -0.012, 0.4])
    plate = [[0.05, 0.05, 0.02], [-0.05, 0.05, 0.02], [-0.05, -0.05, 0.03], [0.05, -0.04, 0]]
    noise, groups = 2e-4, ("placements", "offsets")

    def draw(truth):
        Y = model.predict(truth, F, Q) + rng.normal(0.0, noise, (len(Q), 4, 3))
        return fit_chain(model, MarkerData(Q, Y, None, markers), groups, sigma=noise)

    base = np.zeros(model.size)
    base[model.sl_markers] = np.ravel(plate)
    kept = draw(base).kept
    joint = [j for j in kept if model.parameters[j].group in groups]
    truth = base.copy()  # errors on the parameters the fit estimates only
    truth[joint] = rng.normal(0.0, 1e-3, len(joint))
    fits = [draw(truth) for _ in range(20)]
    assert all(np.array_equal(f.kept, kept) and f.converged for f in fits)
    cols = [i for i, j in enumerate(kept) if model.parameters[j].group != "frame"]
    est = np.array([f.theta[kept][cols] for f in fits])
    std = np.array([np.sqrt(np.diag(f.covariance))[cols] for f in fits])
    ratio = std.mean(axis=0) / est.std(axis=0, ddof=1)
    assert 0.8 <= np.median(ratio) <= 1.25, np.median(ratio)
    z = (est - est.mean(axis=0)) / std  # pooled z-scores about the mean estimate
    spread = np.sqrt(np.sum(z**2) / (z.size - len(cols)))
    assert 0.8 <= spread <= 1.25, spread


def test_orientation_measured_needs_three_points_off_one_line_at_most_poses():
    from robokin.calibration.chain_select import orientation_measured, rigid_groups

    plate = np.array([[0.0, 0, 0], [0.1, 0, 0], [0.1, 0.1, 0], [0.0, 0.1, 0]])
    seen = np.ones((10, 4, 3), bool)
    assert orientation_measured(plate, seen, 1e-3)
    assert not orientation_measured(plate[:2], seen[:, :2], 1e-3)  # two points: a line
    line = plate * [1, 0, 0] + [[0, 0, 0], [0, 0, 0], [0.2, 0, 0], [0.3, 0, 0]]
    assert not orientation_measured(line, seen, 1e-3)
    assert not orientation_measured(plate, seen, 0.2)  # lever arms below the noise
    few = seen.copy()
    few[:6, 1:] = False  # 6 of 10 poses see one marker only
    assert not orientation_measured(plate, few, 1e-3)
    few[5, 1:] = True  # 5 of 10: half
    assert orientation_measured(plate, few, 1e-3)
    groups = ("placements", "offsets", "frame", "markers", "elasticity")
    assert rigid_groups(groups, True) == ("placements", "offsets", "frame", "markers")
    assert rigid_groups(groups, False) == ("full_params", "frame", "markers")
    assert rigid_groups(("offsets", "frame", "elasticity"), False) == ("offsets", "frame")
