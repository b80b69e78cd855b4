"""Applying a URDF-chain calibration: CalibratedChain and ``robokin fk --calibration``.

The reference is a planar two-link arm whose gravity torques, deflection and
tip pose are written out by hand: joints about y, point masses on the links,
so tau_1 = g (m1 c1 cos q1 + m2 (l1 cos q1 + c2 cos(q1 + q2))),
tau_2 = g m2 c2 cos(q1 + q2) (the torque gravity exerts: -dV/dq).
"""

from __future__ import annotations

import hashlib
import json

import numpy as np
import pytest

from robokin.calibration import CalibratedChain
from robokin.cli.main import main
from robokin.errors import RobokinError

G = 9.81
L1, C1, M1 = 0.5, 0.3, 4.0  # link 1: length [m], centre of mass [m], mass [kg]
L2, C2, M2 = 0.4, 0.25, 2.5
TINY = 'ixx="1e-9" ixy="0" ixz="0" iyy="1e-9" iyz="0" izz="1e-9"'
URDF = f"""<robot name="planar2">
  <link name="base_link"/>
  <link name="link1"><inertial><origin xyz="{C1} 0 0"/><mass value="{M1}"/>
    <inertia {TINY}/></inertial></link>
  <link name="link2"><inertial><origin xyz="{C2} 0 0"/><mass value="{M2}"/>
    <inertia {TINY}/></inertial></link>
  <link name="tool"/>
  <joint name="j1" type="revolute"><parent link="base_link"/><child link="link1"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="link1"/><child link="link2"/>
    <origin xyz="{L1} 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="tip" type="fixed"><parent link="link2"/><child link="tool"/>
    <origin xyz="{L2} 0 0"/></joint>
</robot>
"""
COMPLIANCE = (0.004, 0.02)  # [rad/(N m)]
OFFSET = (0.01, -0.02)  # [rad]


def hand_torques(q):
    q1, q2 = q
    return np.array(
        [
            G * (M1 * C1 * np.cos(q1) + M2 * (L1 * np.cos(q1) + C2 * np.cos(q1 + q2))),
            G * M2 * C2 * np.cos(q1 + q2),
        ]
    )


def hand_tip(a):
    """Tip pose of the planar arm at joint angles a (rotation about y: x -> (c, 0, -s))."""
    s = a[0] + a[1]
    T = np.eye(4)
    T[:3, :3] = [[np.cos(s), 0, np.sin(s)], [0, 1, 0], [-np.sin(s), 0, np.cos(s)]]
    T[:3, 3] = [
        L1 * np.cos(a[0]) + L2 * np.cos(s),
        0.0,
        -(L1 * np.sin(a[0]) + L2 * np.sin(s)),
    ]
    return T


def report_dict(text=URDF):
    params = [{"name": f"j{k + 1}.offset", "estimated": OFFSET[k]} for k in range(2)]
    params += [{"name": f"j{k + 1}.compliance", "estimated": COMPLIANCE[k]} for k in range(2)]
    F = np.eye(4)
    F[:3, 3] = [1.0, 2.0, 0.5]  # the measurement frame
    return {
        "source": "planar2.urdf",
        "source_sha256": hashlib.sha256(text.encode()).hexdigest(),
        "base": "base_link",
        "tip": "tool",
        "joints": ["j1", "j2"],
        "parameters": params,
        "markers": {"m1": [0.05, 0.0, 0.02]},
        "frame": {"T_meas_base": F.tolist()},
    }


def test_deflection_and_tip_pose_match_the_hand_computation():
    cal = CalibratedChain.from_report(report_dict(), URDF)
    rng = np.random.default_rng(3)
    Q = rng.uniform(-1.5, 1.5, size=(5, 2))
    for q, bend, stand, T in zip(
        Q, cal.deflection(Q), cal.joint_values(Q), cal.tip_poses(Q), strict=True
    ):
        tau = hand_torques(q)
        assert bend == pytest.approx(np.array(COMPLIANCE) * tau, abs=1e-12)
        a = q + np.array(OFFSET) + np.array(COMPLIANCE) * tau
        assert stand == pytest.approx(a, abs=1e-12)
        np.testing.assert_allclose(T, hand_tip(a), atol=1e-12)
    # the markers in the measurement frame: F T_tip m
    m = np.array([0.05, 0.0, 0.02, 1.0])
    pred = cal.markers(Q[:1])[0, 0]
    F = np.asarray(report_dict()["frame"]["T_meas_base"])
    a = Q[0] + np.array(OFFSET) + np.array(COMPLIANCE) * hand_torques(Q[0])
    assert pred == pytest.approx((F @ hand_tip(a) @ m)[:3], abs=1e-12)
    assert cal.compliances == {"j1": COMPLIANCE[0], "j2": COMPLIANCE[1]}


def test_fk_with_calibration_applies_the_deflection(tmp_path, capsys):
    urdf, rep = tmp_path / "planar2.urdf", tmp_path / "r.json"
    urdf.write_text(URDF)
    rep.write_text(json.dumps(report_dict()))
    q = np.array([0.3, -0.7])
    argv = ["fk", str(urdf), "--q", "0.3,-0.7", "--calibration", str(rep), "--json"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    bend = np.array(COMPLIANCE) * hand_torques(q)
    a = q + np.array(OFFSET) + bend
    np.testing.assert_allclose(out["T"], hand_tip(a), atol=1e-12)
    assert out["q"] == pytest.approx(q)
    assert out["calibration"]["deflection"] == pytest.approx(bend, abs=1e-12)
    # without the calibration: the nominal arm at the readings
    assert main(["fk", str(urdf), "--q", "0.3,-0.7", "--json"]) == 0
    np.testing.assert_allclose(json.loads(capsys.readouterr().out)["T"], hand_tip(q), atol=1e-12)


def test_a_urdf_other_than_the_calibrated_one_is_refused(tmp_path, capsys):
    other = URDF.replace(f'xyz="{L2} 0 0"', 'xyz="0.41 0 0"')
    with pytest.raises(RobokinError, match="not the URDF the report calibrated"):
        CalibratedChain.from_report(report_dict(), other)
    urdf, rep = tmp_path / "other.urdf", tmp_path / "r.json"
    urdf.write_text(other)
    rep.write_text(json.dumps(report_dict()))
    assert main(["fk", str(urdf), "--q", "0,0", "--calibration", str(rep)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not the URDF the report calibrated" in err[0]
    rep.write_text(json.dumps({"robot": "x"}))
    with pytest.raises(RobokinError, match="not the report of a URDF-chain calibration"):
        CalibratedChain.from_report(rep, URDF)
    bad = report_dict()
    bad["parameters"][0]["estimated"] = "NaN"
    with pytest.raises(RobokinError, match="malformed report"):
        CalibratedChain.from_report(bad, URDF)
    bad["parameters"][0] = {"name": "j9.offset", "estimated": 0.0}
    with pytest.raises(RobokinError, match="malformed report.*j9.offset"):
        CalibratedChain.from_report(bad, URDF)


def _tiago_written_urdf_held_out(out_urdf, markers, train, held):
    """Held-out RMS of a written URDF: reloaded, only frame and markers fitted on ``train``."""
    from robokin.calibration.chain import ChainModel
    from robokin.calibration.chain_fit import fit_chain
    from robokin.calibration.chain_report import validation
    from robokin.calibration.marker_file import read_marker_file
    from robokin.extract.urdf_chain import tree_from_urdf_file

    tree = tree_from_urdf_file(out_urdf)
    names = ChainModel(tree, "base_link", "wrist_ft_tool_link", ()).joint_names
    tr, he = read_marker_file(train, names), read_marker_file(held, names)
    if markers:
        tr, he = tr.only(markers), he.only(markers)
    model = ChainModel(tree, "base_link", "wrist_ft_tool_link", tr.markers)
    fit = fit_chain(model, tr, ("frame", "markers"))
    return validation(fit, he)["rms"]


@pytest.fixture(scope="module")
def tiago_files():
    from tiago_fixture import tiago_data, tiago_urdf_and_tree

    data = tiago_data()
    train = data / "qualisys_2021-11-30_static_postures.csv"
    if not train.exists():
        pytest.skip("the TIAGo data are not on this machine")
    return tiago_urdf_and_tree()[0], train, data / "qualisys_2021-11-26_static_postures.csv"


def _calibrate(path, train, held, tmp_path, *extra):
    out, rep = tmp_path / "cal.urdf", tmp_path / "r.json"
    argv = ["calibrate", str(path), str(train), "--base", "base_link", "--tip"]
    argv += ["wrist_ft_tool_link", "--validate", str(held), "-o", str(out), "--report", str(rep)]
    assert main(argv + list(extra)) == 0
    return out, json.loads(rep.read_text())


def test_tiago_report_read_back_predicts_the_held_out_day_as_scored(tiago_files, tmp_path, capsys):
    from robokin.calibration.marker_file import read_marker_file

    path, train, held = tiago_files
    out, report = _calibrate(path, train, held, tmp_path)
    cal = CalibratedChain.from_report(report, path)
    assert any(c != 0 for c in cal.compliances.values())  # the elastic fit
    data = read_marker_file(held, cal.joint_names)
    err = np.sum((data.Y - cal.markers(data.Q)) ** 2, axis=2)  # (l, K)
    assert np.sqrt(err.mean()) == pytest.approx(report["rms"]["validate"]["overall"], rel=1e-9)
    assert np.sqrt(err[:, 0].mean()) == pytest.approx(report["rms"]["validate"]["m1"], rel=1e-9)
    # robokin fk --calibration: Pinocchio's FK of the calibrated URDF at the deflected q
    rep = tmp_path / "r.json"
    q = data.Q[7]
    capsys.readouterr()
    argv = ["fk", str(path), "--calibration", str(rep), "--q", ",".join(repr(float(v)) for v in q)]
    assert main(argv + ["--json"]) == 0
    fk = json.loads(capsys.readouterr().out)
    np.testing.assert_allclose(fk["T"], cal.tip_poses(q)[0], atol=1e-9)
    assert fk["calibration"]["joint_values"] == pytest.approx(q + cal.deflection(q)[0], abs=1e-12)
    # FIGAROH's 3.90 mm on point 1, trained on 4 markers: the written (rigid) URDF on its own
    assert "placements" in report["urdf"]["identify"]  # 4 markers measure the orientation
    written = _tiago_written_urdf_held_out(out, None, train, held)
    assert written["m1"] == pytest.approx(report["urdf"]["rms"]["validate"]["m1"], rel=1e-6)
    assert written["m1"] <= 3.90e-3


def test_tiago_one_marker_urdf_is_written_at_the_tip_origin_level(tiago_files, tmp_path):
    path, train, held = tiago_files
    out, report = _calibrate(path, train, held, tmp_path, "--markers", "m1")
    assert report["urdf"]["identify"][0] == "full_params"  # one point: no orientation
    written = _tiago_written_urdf_held_out(out, ["m1"], train, held)
    assert written["m1"] <= 3.22e-3  # FIGAROH's figure with its placements, trained on point 1
