"""URDF sub-chain calibration from marker files (contract section 5.1)."""

from __future__ import annotations

import difflib
import json

import numpy as np
import pytest
from tiago_fixture import tiago_data, tiago_urdf_and_tree

from robokin.calibration.chain import ChainModel
from robokin.calibration.chain_fit import fit_chain, rms
from robokin.calibration.marker_file import marker_data_from_text, read_marker_file
from robokin.calibration.registration import kabsch
from robokin.calibration.urdf_write import calibrated_origins, urdf_with_origins
from robokin.cli.main import main
from robokin.dh.transforms import T_from_xyz_rpy
from robokin.extract.urdf_chain import tree_from_urdf_file, tree_from_urdf_text

DATA = tiago_data()
TRAIN = DATA / "qualisys_2021-11-30_static_postures.csv"
HELD = DATA / "qualisys_2021-11-26_static_postures.csv"
JOINTS = ["torso_lift_joint"] + [f"arm_{k}_joint" for k in range(1, 8)]


@pytest.fixture(scope="module")
def tiago():
    return tiago_urdf_and_tree()


def _model(tree, markers=("m1", "m2", "m3", "m4")):
    return ChainModel(tree, "base_link", "wrist_ft_tool_link", markers)


def _simulate(model, theta, F, n, noise, rng):
    tree_joints = model.moving
    lo = np.array([j.lower for j in tree_joints])
    hi = np.array([j.upper for j in tree_joints])
    Q = rng.uniform(lo, hi, (n, len(lo)))
    Y = model.predict(theta, F, Q) + rng.normal(0, noise, (n, len(model.markers), 3))
    return Q, Y


def _csv(names, Q, Y, extra=None):
    cols = list(names) + [f"m{k + 1}.{a}" for k in range(Y.shape[1]) for a in "xyz"]
    rows = [list(q) + list(y.reshape(-1)) for q, y in zip(Q, Y, strict=True)]
    if extra:
        cols.append(extra)
        rows = [r + [7.0] for r in rows]
    return ",".join(cols) + "\n" + "\n".join(",".join(repr(float(v)) for v in r) for r in rows)


def test_marker_file_columns_by_name_any_order_extra_ignored_once():
    rng = np.random.default_rng(1)
    Q, Y = rng.normal(size=(3, 2)), rng.normal(size=(3, 2, 3))
    text = _csv(["b", "a"], Q[:, ::-1], Y, extra="note")
    data = marker_data_from_text(text, ["a", "b"])
    np.testing.assert_array_equal(data.Q, Q)
    np.testing.assert_array_equal(data.Y, Y)
    assert data.markers == ("m1", "m2")
    assert len(data.warnings) == 1 and "note" in data.warnings[0]
    # a subset of coordinates, an empty cell, a sigma column, the raw x<k> names
    text = "a,b,m2.z,m1.x,sigma\n1,2,,0.5,0.001\n3,4,0.25,,0.002\n"
    data = marker_data_from_text(text, ["a", "b"])
    assert data.equations == 2 and data.sigma.tolist() == [0.001, 0.002]
    assert np.isnan(data.Y[0, 1, 2]) and data.Y[1, 1, 2] == 0.25
    raw = marker_data_from_text("x1,y1,z1,q2,q1\n1,2,3,5,4\n", ["a", "b"])
    assert raw.Q.tolist() == [[4.0, 5.0]] and raw.Y[0, 0].tolist() == [1.0, 2.0, 3.0]


@pytest.mark.parametrize(
    "text, what",
    [
        ("a,m1.x\n1,2\n", "no column for joint\\(s\\) b"),
        ("a,b\n1,2\n", "no marker columns"),
        ("a,b,m1.x\n1,nan,2\n", "must be finite"),
        ("a,b,m1.x,sigma\n1,2,3,0\n", "sigma must be positive"),
        ("a,b,m1.x\n1,,3\n", "column b: not a number"),
    ],
)
def test_marker_file_errors(text, what):
    from robokin.errors import MeasurementError

    with pytest.raises(MeasurementError, match=what):
        marker_data_from_text(text, ["a", "b"])


def test_chain_fk_matches_pinocchio(tiago):
    import pinocchio as pin

    from robokin.description.model_io import model_from_urdf

    path, tree = tiago
    model = _model(tree)
    pm = model_from_urdf(path.read_text())
    data = pm.createData()
    rng = np.random.default_rng(2)
    Q = rng.uniform(-1, 1, (5, 8)) * 0.3
    T = model.tip_poses(np.zeros(model.size), Q)
    fid, bid = pm.getFrameId("wrist_ft_tool_link"), pm.getFrameId("base_link")
    for k in range(5):
        q = pin.neutral(pm)
        for name, v in zip(JOINTS, Q[k], strict=True):
            q[pm.joints[pm.getJointId(name)].idx_q] = v
        pin.framesForwardKinematics(pm, data, q)
        ref = data.oMf[bid].inverse() * data.oMf[fid]
        np.testing.assert_allclose(T[k], ref.homogeneous, atol=1e-12)


def test_four_markers_unknown_frame_and_markers_recovered_to_their_std(tiago):
    _, tree = tiago
    model = _model(tree)
    rng = np.random.default_rng(3)
    truth = np.zeros(model.size)
    plate = np.array(
        [[0.05, 0.05, 0.02], [-0.05, 0.05, 0.02], [-0.05, -0.05, 0.03], [0.05, -0.04, 0]]
    )
    truth[model.sl_markers] = plate.reshape(-1)
    F = T_from_xyz_rpy([0.3, -0.2, 0.25], [0.01, -0.012, 0.4])
    Q, Y = _simulate(model, truth, F, 60, 2e-4, rng)
    data = marker_data_from_text(_csv(JOINTS, Q, Y), JOINTS)
    fit = fit_chain(model, data, (), sigma=2e-4)  # the frame and markers: always
    assert not fit.failed and fit.converged and fit.kept.size == 18
    assert fit.rms_before["overall"] > 0.1  # the frame is far from base_link
    sd = np.sqrt(np.diag(fit.covariance))
    est = dict(zip(fit.kept.tolist(), zip(fit.theta[fit.kept], sd, strict=True), strict=True))
    markers = range(model.sl_markers.start, model.sl_markers.stop)
    for j in markers:
        if j in est:
            assert abs(est[j][0] - truth[j]) < 4 * est[j][1] + 1e-9, model.names[j]
    # the frame: the pose of the base link in the measurement frame
    dF = np.linalg.inv(F) @ fit.T_meas_base
    assert np.linalg.norm(dF[:3, 3]) < 5e-3 and np.linalg.norm(dF[:3, :3] - np.eye(3)) < 5e-3
    assert fit.rms_after["overall"] < 1.5 * 2e-4 * np.sqrt(3)
    # with joint offsets as well: the fit reaches the noise (one gauge direction held)
    truth[model.sl_offset] = rng.normal(0, 0.01, 8) * np.array([0.1] + [1.0] * 7)
    Q, Y = _simulate(model, truth, F, 60, 2e-4, rng)
    data = marker_data_from_text(_csv(JOINTS, Q, Y), JOINTS)
    fit = fit_chain(model, data, ("offsets",), sigma=2e-4)
    assert not fit.failed and fit.converged and fit.held
    assert fit.rms_after["overall"] < 1.5 * 2e-4 * np.sqrt(3)


def test_kabsch_recovers_a_rigid_motion():
    rng = np.random.default_rng(4)
    P = rng.normal(size=(10, 3))
    T = T_from_xyz_rpy([1, 2, 3], [0.3, -0.2, 2.0])
    np.testing.assert_allclose(kabsch(P, P @ T[:3, :3].T + T[:3, 3]), T, atol=1e-12)


def test_written_urdf_changes_only_calibrated_origins_and_its_fk_is_the_models(tiago, tmp_path):
    path, tree = tiago
    model = _model(tree)
    rng = np.random.default_rng(5)
    theta = np.zeros(model.size)
    theta[model.sl_place] = rng.normal(0, 1e-3, 6 * len(model.moving))
    theta[model.sl_offset] = rng.normal(0, 1e-2, len(model.moving))
    text = path.read_text()
    out = urdf_with_origins(text, calibrated_origins(model, theta), str(path))
    changed = [
        line
        for line in difflib.unified_diff(text.splitlines(), out.splitlines(), n=0, lineterm="")
        if line[:1] in "+-" and not line.startswith(("+++", "---"))
    ]
    assert len(changed) == 2 * len(model.moving)
    assert all("<origin " in line for line in changed)
    new = _model(tree_from_urdf_text(out, "out"))
    Q = rng.uniform(-1, 1, (6, 8)) * 0.3
    np.testing.assert_allclose(
        new.tip_poses(np.zeros(new.size), Q), model.tip_poses(theta, Q), atol=1e-12
    )


def test_cli_fit_far_above_noise_exits_1_and_writes_nothing(tiago, tmp_path, capsys):
    path, tree = tiago
    rng = np.random.default_rng(6)
    Q = rng.uniform(-0.5, 0.5, (30, 8))
    Y = rng.uniform(-1, 1, (30, 2, 3))  # not this robot's markers
    meas = tmp_path / "m.csv"
    meas.write_text(_csv(JOINTS, Q, Y))
    out = tmp_path / "out.urdf"
    argv = ["calibrate", str(path), str(meas), "--base", "base_link"]
    assert main(argv + ["--tip", "wrist_ft_tool_link", "-o", str(out)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "calibration failed: the residual stays at" in err[0]
    assert not out.exists()


def test_cli_a_urdf_fit_refuses_a_table_name_for_its_urdf(tiago, tmp_path, capsys):
    path, _ = tiago
    meas, out = tmp_path / "m.csv", tmp_path / "cal.yaml"
    meas.write_text(_csv(JOINTS, np.zeros((3, 8)), np.zeros((3, 2, 3))))
    argv = ["calibrate", str(path), str(meas), "--base", "base_link", "--tip"]
    assert main(argv + ["wrist_ft_tool_link", "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "-o" in err[0] and ".urdf" in err[0]
    assert not out.exists()


@pytest.mark.skipif(not TRAIN.exists(), reason="the TIAGo data are not on this machine")
def test_tiago_real_data_plain_command(tiago, tmp_path, capsys):
    path, _ = tiago
    out, rep = tmp_path / "tiago_cal.urdf", tmp_path / "r.json"
    argv = ["calibrate", str(path), str(TRAIN), "--base", "base_link", "--tip"]
    argv += ["wrist_ft_tool_link", "--validate", str(HELD), "-o", str(out), "--report", str(rep)]
    assert main(argv) == 0
    report = json.loads(rep.read_text())
    assert report["rms"]["fit"]["overall"] < 3e-3
    # the held-out day at or below FIGAROH's on this split: 3.22 mm on point 1 (its 30
    # placement parameters, trained on point 1), 3.90 mm with 4 markers and offsets
    assert report["rms"]["validate"]["m1"] <= 3.22e-3
    assert report["rms"]["validate"]["overall"] <= 3.90e-3
    assert report["residuals"]["fit"]["nominal_unregistered"]["overall"] > 0.3
    assert set(report["markers"]) == {"m1", "m2", "m3", "m4"}
    assert np.asarray(report["frame"]["T_meas_base"]).shape == (4, 4)
    compliance = {p["name"]: p for p in report["parameters"] if p["group"] == "elasticity"}
    wrist = compliance["arm_6_joint.compliance"]  # the wrist's deflection under its load
    assert wrist["identifiable"] and wrist["estimated"] > 5 * wrist["std"]  # it gives way
    assert not compliance["arm_1_joint.compliance"]["identifiable"]  # vertical axis: no torque
    # the written URDF reproduces the rigid fit (a URDF cannot hold the compliances):
    # the same residual through its own FK
    urdf = report["urdf"]
    assert "elasticity" not in urdf["identify"]
    tree = tree_from_urdf_file(out)
    model = _model(tree)
    theta = np.zeros(model.size)
    theta[model.sl_markers] = np.array([urdf["markers"][f"m{k}"] for k in range(1, 5)]).ravel()
    data = read_marker_file(TRAIN, JOINTS)
    F = np.asarray(urdf["frame"]["T_meas_base"])
    assert rms(model, theta, F, data)["overall"] == pytest.approx(
        urdf["rms"]["fit"]["overall"], rel=1e-9
    )
    assert urdf["rms"]["fit"]["overall"] > report["rms"]["fit"]["overall"]


def test_gravity_torques_are_minus_the_gradient_of_the_potential_energy(tiago):
    import pinocchio as pin

    from robokin.calibration.chain import gravity_torques

    path, _ = tiago
    text = path.read_text()
    pm = pin.buildModelFromXML(text)
    data = pm.createData()
    rng = np.random.default_rng(11)
    Q = rng.uniform(-1, 1, (4, 8)) * np.array([0.1] + [1.0] * 7)
    tau = gravity_torques(text, JOINTS, Q)
    idx = [pm.joints[pm.getJointId(n)].idx_q for n in JOINTS]
    h = 1e-6
    for k, q in enumerate(Q):
        for i, j in enumerate(idx):
            qp, qm = pin.neutral(pm), pin.neutral(pm)
            qp[idx], qm[idx] = q, q
            qp[j] += h
            qm[j] -= h
            dU = pin.computePotentialEnergy(pm, data, qp) - pin.computePotentialEnergy(pm, data, qm)
            assert tau[k, i] == pytest.approx(-dU / (2 * h), abs=1e-5), JOINTS[i]
    assert np.abs(tau[:, 3]).max() > 1.0 and np.abs(tau[:, 1]).max() < 1e-9  # arm_1 vertical


def test_compliances_jacobian_and_recovery(tiago):
    """The compliance columns equal central differences; a simulated deflection is recovered."""
    from robokin.calibration.chain_jacobian import marker_jacobian

    path, tree = tiago
    model = ChainModel(tree, "base_link", "wrist_ft_tool_link", ("m1", "m2"), path.read_text())
    rng = np.random.default_rng(12)
    theta = rng.normal(0.0, 0.01, model.size)
    theta[model.sl_elastic] = rng.normal(0.0, 1e-3, len(model.moving))
    F = T_from_xyz_rpy([0.2, 0.1, -0.3], [0.0, 0.0, 0.1])
    Q = rng.uniform(-0.5, 0.5, (6, 8))
    _, D = marker_jacobian(model, theta, F, Q)
    h = 1e-7
    for j in range(model.sl_offset.start, model.size):
        tp, tm = theta.copy(), theta.copy()
        tp[j] += h
        tm[j] -= h
        fd = (model.predict(tp, F, Q) - model.predict(tm, F, Q)) / (2 * h)
        np.testing.assert_allclose(D[..., j], fd, atol=1e-7, err_msg=model.names[j])
    # a truth that deflects under gravity (arm_2 and arm_6), 4 markers, frame unknown
    markers = ("m1", "m2", "m3", "m4")
    model = ChainModel(tree, "base_link", "wrist_ft_tool_link", markers, path.read_text())
    truth = np.zeros(model.size)
    truth[model.sl_markers] = rng.normal(0, 0.05, 12)
    truth[model.sl_offset] = rng.normal(0, 0.005, 8) * np.array([0.1] + [1.0] * 7)
    c2, c6 = (model.names.index(f"arm_{k}_joint.compliance") for k in (2, 6))
    truth[[c2, c6]] = 4e-4, 2e-2
    Q, Y = _simulate(model, truth, F, 60, 2e-4, rng)
    data = marker_data_from_text(_csv(JOINTS, Q, Y), JOINTS)
    fit = fit_chain(model, data, ("offsets", "elasticity"), sigma=2e-4)
    assert fit.converged and not fit.failed and fit.elastic
    sd = dict(zip(fit.kept.tolist(), np.sqrt(np.diag(fit.covariance)), strict=True))
    for j in (c2, c6):
        assert abs(fit.theta[j] - truth[j]) < 4 * sd[j], model.names[j]
    assert fit.rms_after["overall"] < 1.5 * 2e-4 * np.sqrt(3)
    rigid = fit_chain(model, data, ("offsets",), sigma=2e-4)
    assert rigid.rms_after["overall"] > 3 * fit.rms_after["overall"]


def test_fix_and_free_single_parameters_by_name(tiago):
    from robokin.calibration import calibrate, simulate
    from robokin.errors import RobokinError
    from robokin.sources import table_from_source

    _, tree = tiago
    model = _model(tree)
    rng = np.random.default_rng(8)
    j5 = model.names.index("arm_5_joint.offset")
    truth = np.zeros(model.size)
    truth[model.sl_markers] = rng.normal(0, 0.05, 12)
    truth[j5] = -0.05
    Q, Y = _simulate(model, truth, np.eye(4), 30, 1e-4, rng)
    data = marker_data_from_text(_csv(JOINTS, Q, Y), JOINTS)
    free = fit_chain(model, data, (), free=["arm_5_joint.offset"], sigma=1e-4)
    assert j5 in free.kept and abs(free.theta[j5] - truth[j5]) < 1e-3
    assert free.rms_after["overall"] < 3e-4
    fixed = fit_chain(model, data, ("offsets",), fix=["arm_5_joint.offset"], sigma=1e-4)
    assert j5 not in fixed.kept and fixed.theta[j5] == 0.0
    assert fixed.rms_after["overall"] > 3 * free.rms_after["overall"]
    with pytest.raises(RobokinError, match="did you mean arm_5_joint.offset"):
        fit_chain(model, data, (), fix=["arm_5_joint.ofset"])
    table = table_from_source("puma560")
    meas, _ = simulate(table, poses=30, noise=1e-5, seed=1)
    result = calibrate(table, meas, identify="dh", fix=["d_1"])
    assert "d_1" not in result.identifiable and result.table.rows[0].d == table.rows[0].d


@pytest.mark.skipif(not TRAIN.exists(), reason="the TIAGo data are not on this machine")
def test_tiago_contract_format_with_sigma_column(tiago, tmp_path, capsys):
    """The training file in the contract's names, joints shuffled, sigma from marker_std_mm."""
    import csv

    path, _ = tiago
    with open(TRAIN) as f:
        rows = list(csv.DictReader(f))
    cols = JOINTS[::-1] + [f"m{k}.{a}" for k in range(1, 5) for a in "xyz"] + ["sigma"]
    lines = [",".join(cols)]
    for r in rows:
        values = [r[j] for j in JOINTS[::-1]]
        values += [r[f"{a}{k}"] for k in range(1, 5) for a in "xyz"]
        values.append(repr(float(r["marker_std_mm"]) / 1000))
        lines.append(",".join(values))
    meas = tmp_path / "train.csv"
    meas.write_text("\n".join(lines) + "\n")
    out, rep = tmp_path / "cal.urdf", tmp_path / "r.json"
    argv = ["calibrate", str(path), str(meas), "--base", "base_link"]
    argv += ["--tip", "wrist_ft_tool_link", "-o", str(out), "--report", str(rep)]
    assert main(argv) == 0
    assert "ignored" not in capsys.readouterr().err
    report = json.loads(rep.read_text())
    assert report["rms"]["fit"]["overall"] < 3e-3


@pytest.mark.skipif(not TRAIN.exists(), reason="the TIAGo data are not on this machine")
def test_example_robot_data_urdf_by_name(tmp_path, capsys):
    out = tmp_path / "cal.urdf"
    argv = ["calibrate", "tiago", str(TRAIN), "--base", "base_link", "--tip"]
    assert main(argv + ["wrist_ft_tool_link", "--identify", "offsets", "-o", str(out)]) == 0
    assert "<robot" in out.read_text()


def test_validation_postures_outside_the_training_ranges_are_counted_and_warned(tiago):
    from robokin.calibration.chain_report import chain_report, validation

    _, tree = tiago
    model = _model(tree, ("m1",))
    rng = np.random.default_rng(13)
    truth = np.zeros(model.size)
    truth[model.sl_markers] = [0.05, 0.0, 0.07]
    Q = rng.uniform(-0.4, 0.4, (30, 8)) * np.array([0.1] + [1.0] * 7)
    Y = model.predict(truth, np.eye(4), Q)[:, :, :] + rng.normal(0, 1e-4, (30, 1, 3))
    fit = fit_chain(model, marker_data_from_text(_csv(JOINTS, Q, Y), JOINTS), (), sigma=1e-4)
    Qh = rng.uniform(-0.3, 0.3, (12, 8)) * np.array([0.1] + [1.0] * 7)
    Qh[[2, 5, 7], 3] = 0.9  # arm_3 beyond anything fitted
    Qh[7, 6] = -0.8  # and arm_6 once
    Yh = model.predict(truth, np.eye(4), Qh)
    held = validation(fit, marker_data_from_text(_csv(JOINTS, Qh, Yh), JOINTS))
    assert held["outside"]["postures"] == 3 and held["outside"]["of"] == 12
    assert held["outside"]["joints"] == ["arm_3_joint", "arm_6_joint"]
    rep = chain_report(fit, "x", 30, held)
    assert any("3 of 12 validation postures lie outside" in w for w in rep["warnings"])
    inside = validation(fit, marker_data_from_text(_csv(JOINTS, Qh[:2], Yh[:2]), JOINTS))
    assert inside["outside"]["postures"] == 0
    assert not chain_report(fit, "x", 30, inside)["warnings"]


def test_without_inertias_the_compliances_have_no_effect_and_the_fit_is_rigid(tiago):
    import re

    path, tree = tiago
    text = re.sub(r"<inertial>.*?</inertial>", "", path.read_text(), flags=re.S)
    model = ChainModel(tree, "base_link", "wrist_ft_tool_link", ("m1", "m2"), text)
    rng = np.random.default_rng(14)
    truth = np.zeros(model.size)
    truth[model.sl_markers] = rng.normal(0, 0.05, 6)
    Q, Y = _simulate(model, truth, np.eye(4), 30, 1e-4, rng)
    assert not model.torques(Q).any()
    data = marker_data_from_text(_csv(JOINTS, Q, Y), JOINTS)
    fit = fit_chain(model, data, ("offsets", "elasticity"), sigma=1e-4)
    assert not fit.elastic and fit.converged
    assert all(fit.held[j] == "no effect" for j in range(model.sl_elastic.start, model.size))


def test_section5_file_with_joint_names_any_order_and_sigma():
    # contract 5.1 also for x,y,z files: joints by name in any order, sigma,
    # other columns ignored once; the same data as the q1..qn file
    rng = np.random.default_rng(5)
    Q, p = rng.normal(size=(4, 2)), rng.normal(size=(4, 3))
    plain = "q1,q2,x,y,z\n" + "\n".join(
        ",".join(repr(float(v)) for v in [*q, *y]) for q, y in zip(Q, p, strict=True)
    )
    sigma = rng.uniform(1e-4, 1e-3, 4)
    rows = zip(Q, p, sigma, strict=True)
    named = "z,b,note,x,a,y,sigma\n" + "\n".join(
        ",".join(repr(float(v)) for v in [y[2], q[1], 7.0, y[0], q[0], y[1], s]) for q, y, s in rows
    )
    ref = marker_data_from_text(plain + "\n", ["a", "b"])
    data = marker_data_from_text(named + "\n", ["a", "b"])
    np.testing.assert_array_equal(data.Q, Q)
    np.testing.assert_array_equal(data.Y, ref.Y)
    np.testing.assert_array_equal(data.sigma, sigma)
    np.testing.assert_array_equal(data.known_markers, ref.known_markers)
    assert data.known_frame and len(data.warnings) == 1 and "note" in data.warnings[0]


def test_report_parameters_keep_name_nominal_estimated_std_identifiable(tmp_path, capsys):
    # contract 7: every report's parameter entries keep name, nominal,
    # estimated, std, identifiable -- a URDF chain's too. A held parameter
    # stays at its nominal; a correction to the URDF starts from 0.
    from robokin.description.urdf import urdf_from_table
    from robokin.sources import table_from_source

    urdf = tmp_path / "arm.urdf"
    urdf.write_text(urdf_from_table(table_from_source("anthropomorphic_3r")))
    meas, rep = tmp_path / "m.csv", tmp_path / "r.json"
    argv = ["simulate", "anthropomorphic_3r", "--poses", "30", "--noise", "2e-5", "--seed", "3"]
    assert main(argv + ["-o", str(meas)]) == 0
    assert (
        main(
            ["calibrate", str(urdf), str(meas), "-o", str(tmp_path / "c.urdf")]
            + ["--identify", "dh", "--report", str(rep)]
        )
        == 0
    )
    params = json.loads(rep.read_text())["parameters"]
    assert params and any(p["identifiable"] for p in params)
    for p in params:
        assert {"name", "nominal", "estimated", "std", "identifiable"} <= set(p)
        if p["group"] in ("placements", "offsets"):
            assert p["nominal"] == 0.0
        if not p["identifiable"]:
            assert p["estimated"] == p["nominal"] and p["std"] is None
