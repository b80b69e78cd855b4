"""A DH table calibrated from a marker file (contract 5.1): ``robokin calibrate puma560 M.csv``.

The data: a perturbed puma560 (every a, alpha, d, theta off by ~1 mm / 1 mrad,
seeded) whose tool0 poses come from Pinocchio (``robokin.load``), a marker
rigid with tool0, measured in a frame metres away and rotated from base_link,
with normal noise. The references are written out here: with an unknown frame
and marker, d_1 and theta_1 cannot be told from the frame, and the last row's
theta_6, d_6, a_6, alpha_6 not from the marker, so they stay nominal and the
frame (marker) to recover is the true one carrying the true-minus-nominal
difference of those parameters, composed by hand with the DH row transform.
"""

from __future__ import annotations

import csv
import json
from dataclasses import replace

import numpy as np
import pytest

import robokin
from robokin.cli.main import main
from robokin.dh.parse import yaml_from_table
from robokin.dh.transforms import T_from_xyz_rpy, rpy_from_R
from robokin.sources import table_from_source

NOISE = 1e-4  # [m]
FRAME = T_from_xyz_rpy([2.0, -1.5, 0.4], [0.3, -0.2, 2.5])  # base_link in the measurement frame
# base_link's z along the measurement frame's x: link_0's pitch there is -pi/2 (rpy singular)
FRAME_UPRIGHT = T_from_xyz_rpy([1.0, 0.5, -0.3], [0.0, -np.pi / 2, 0.0])
MARKER = np.array([0.03, -0.02, 0.05])  # m1 in tool0 [m]


def rz(t):
    T = np.eye(4)
    T[:2, :2] = [[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]]
    return T


def rx(t):
    T = np.eye(4)
    T[1:3, 1:3] = [[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]]
    return T


def trans(x=0.0, y=0.0, z=0.0):
    T = np.eye(4)
    T[:3, 3] = x, y, z
    return T


def dh_row(r, q=0.0):
    """Standard DH: Rz(theta + q) Tz(d) Tx(a) Rx(alpha)."""
    return rz(r.theta + q) @ trans(z=r.d) @ trans(x=r.a) @ rx(r.alpha)


@pytest.fixture(scope="module")
def truth(tmp_path_factory):
    rng = np.random.default_rng(11)
    nominal = table_from_source("puma560")
    rows = tuple(
        replace(r, **{k: getattr(r, k) + rng.normal(0, 1e-3) for k in ("a", "alpha", "d", "theta")})
        for r in nominal.rows
    )
    table = replace(nominal, rows=rows)
    path = tmp_path_factory.mktemp("truth") / "truth.yaml"
    path.write_text(yaml_from_table(table))
    return nominal, table, robokin.load(str(path))


def points(robot, Q, rng, marker=MARKER, frame=FRAME):
    """Measured marker positions (l, 3): frame @ tool0(q) @ marker, plus noise."""
    T = frame @ robot.fk_batch(Q, frame="tool0")
    return T[:, :3, :3] @ marker + T[:, :3, 3] + rng.normal(0, NOISE, (len(Q), 3))


def write(path, Q, Y, joint_names=None, extra=None):
    names = joint_names or [f"q{k}" for k in range(1, Q.shape[1] + 1)]
    cols = names + ["m1.x", "m1.y", "m1.z"] + (list(extra) if extra else [])
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for q, y in zip(Q, Y, strict=True):
            w.writerow([repr(float(v)) for v in (*q, *y)] + (list(extra.values()) if extra else []))
    return path


def marker_csv(path, truth, seed, n):
    """A marker file of ``n`` random poses of the true robot (q1..q6, m1.x,m1.y,m1.z)."""
    nominal, _, robot = truth
    rng = np.random.default_rng(seed)
    Q = rng.uniform(nominal.lower_limits(), nominal.upper_limits(), (n, 6))
    return write(path, Q, points(robot, Q, rng))


@pytest.fixture(scope="module", params=["turned", "upright"])
def calibrated(truth, tmp_path_factory, request):
    nominal, table, robot = truth
    frame = {"turned": FRAME, "upright": FRAME_UPRIGHT}[request.param]
    rng = np.random.default_rng(5)
    tmp = tmp_path_factory.mktemp("cal")
    lo, hi = nominal.lower_limits(), nominal.upper_limits()
    Q, Qh = rng.uniform(lo, hi, (300, 6)), rng.uniform(lo, hi, (60, 6))
    # joint columns by name, in another order; a constant sigma column; one unknown column
    order = [3, 0, 5, 1, 4, 2]
    names = [f"joint_{k + 1}" for k in order]
    extra = {"sigma": repr(NOISE), "temperature": "21.5"}
    fit = write(tmp / "fit.csv", Q[:, order], points(robot, Q, rng, frame=frame), names, extra)
    held = write(tmp / "held.csv", Qh, points(robot, Qh, rng, frame=frame))
    out, rep = tmp / "cal.yaml", tmp / "rep.json"
    argv = ["calibrate", "puma560", str(fit), "--identify", "dh,frame,markers", "-o", str(out)]
    return (argv + ["--validate", str(held), "--report", str(rep)]), out, rep, Q, fit, frame


def test_recovers_frame_and_marker_within_their_std(truth, calibrated, capsys):
    nominal, table, _ = truth
    argv, out, rep_path, _, fit, frame = calibrated
    assert main(argv) == 0
    err = [e for e in capsys.readouterr().err.strip().splitlines() if e.startswith("robokin")]
    assert err == [
        f"robokin: warning: {fit}: ignored 1 column(s) the format does not name: temperature"
    ]
    rep = json.loads(rep_path.read_text())
    held = {"d_1", "theta_1", "theta_6", "d_6", "a_6", "alpha_6"}
    assert held <= set(rep["fixed_by_construction"])
    assert not {"base.x", "base.yaw", "tool.x", "tool.z"} & set(rep["fixed_by_construction"])
    n, t = nominal.rows, table.rows
    # link_0 in the measurement frame: the true one, d_1 and theta_1 moved into it
    B = nominal.base.matrix()
    # (only Rz(theta) Tz(d) of row 1 goes into the frame; its a, alpha are estimated)
    link0_ref = frame @ B @ rz(t[0].theta) @ trans(z=t[0].d)
    link0_ref = link0_ref @ np.linalg.inv(rz(n[0].theta) @ trans(z=n[0].d))
    # the std are of link_0's pose in the registered frame: compare there
    R = np.array(rep["frame"]["registered"])
    T0 = np.array(rep["frame"]["T_registered_link_0"])
    np.testing.assert_allclose(R @ T0, rep["frame"]["T_meas_link_0"], atol=1e-12)
    std0 = np.array(rep["frame"]["link_0_std"])
    ref_r = np.linalg.inv(R) @ link0_ref
    got = np.r_[T0[:3, 3], rpy_from_R(T0[:3, :3])]
    ref = np.r_[ref_r[:3, 3], rpy_from_R(ref_r[:3, :3])]
    assert np.all(np.abs(got - ref) <= 4 * std0), (got - ref) / std0
    assert std0.max() < 1e-4
    T_meas_link_0 = np.array(rep["frame"]["T_meas_link_0"])
    np.testing.assert_allclose(T_meas_link_0, link0_ref, atol=1e-4)
    np.testing.assert_allclose(np.array(rep["frame"]["T_meas_base"]) @ B, T_meas_link_0, atol=1e-12)
    # the marker in tool0: the true one seen through the nominal last row
    tool = nominal.tool.matrix()
    m_ref = np.linalg.inv(dh_row(n[5]) @ tool) @ dh_row(t[5]) @ tool @ np.append(MARKER, 1)
    m, std = np.array(rep["markers"]["m1"]), np.array(rep["markers_std"]["m1"])
    assert np.all(np.abs(m - m_ref[:3]) <= 4 * std), (m - m_ref[:3]) / std
    assert 0 < std.max() < 1e-4
    # errors near the noise: per-pose error norm RMS is sqrt(3) sigma for pure noise
    noise_norm = np.sqrt(3) * NOISE
    assert 0.9 * noise_norm < rep["rms"]["fit"]["m1"] < 1.1 * noise_norm
    assert rep["rms"]["validate"]["overall"] < 1.3 * noise_norm
    assert rep["residuals"]["validate"]["before"]["position_rms"] > 5 * noise_norm


def test_written_table_loads_and_its_fk_is_the_fitted_model(calibrated, capsys):
    argv, out, rep_path, Q, fit, _ = calibrated
    if not out.exists():
        assert main(argv) == 0
    rep = json.loads(rep_path.read_text())
    robot = robokin.load(str(out))  # the written table, through Pinocchio
    written = table_from_source(str(out))
    nominal = table_from_source("puma560")
    assert (written.name, written.convention, written.n_rows) == ("puma560", "dh", 6)
    assert written.base == nominal.base and written.tool == nominal.tool
    F, m = np.array(rep["frame"]["T_meas_base"]), np.array(rep["markers"]["m1"])
    T = F @ robot.fk_batch(Q, frame="tool0")
    pred = T[:, :3, :3] @ m + T[:, :3, 3]
    with open(fit) as f:
        rows = list(csv.DictReader(f))
    Y = np.array([[float(r[f"m1.{a}"]) for a in "xyz"] for r in rows])
    rms = np.sqrt(np.mean(np.sum((Y - pred) ** 2, axis=1)))
    assert rms == pytest.approx(rep["rms"]["fit"]["overall"], rel=1e-6)
    assert main(["fk", str(out), "--q", "0,0,0,0,0,0", "--json"]) == 0
    fk = json.loads(capsys.readouterr().out)
    np.testing.assert_allclose(fk["T"], robot.fk(np.zeros(6), frame="tool0"), atol=1e-9)


def test_fit_far_above_the_noise_exits_1(truth, tmp_path, capsys):
    path = marker_csv(tmp_path / "m.csv", truth, 2, 80)
    out = tmp_path / "o.yaml"
    argv = ["calibrate", "puma560", str(path), "-o", str(out), "--sigma-position", "1e-6"]
    assert main(argv) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "residual" in err[0] and "calibration failed" in err[0]
    assert not out.exists()


def test_rows_without_the_marker_are_left_out_with_a_warning(truth, tmp_path, capsys):
    nominal, _, robot = truth
    rng = np.random.default_rng(4)
    Q = rng.uniform(nominal.lower_limits(), nominal.upper_limits(), (80, 6))
    Y = points(robot, Q, rng)
    Y[[3, 17], 1] = np.nan
    path = write(tmp_path / "m.csv", Q, Y)
    path.write_text(path.read_text().replace("nan", ""))
    rep = tmp_path / "r.json"
    argv = ["calibrate", "puma560", str(path), "-o", str(tmp_path / "o.yaml"), "--report", str(rep)]
    assert main(argv) == 0
    note = f"{path}: 2 of 80 rows do not have all of m1.x,y,z: left out"
    assert f"warning: {note}" in capsys.readouterr().out
    r = json.loads(rep.read_text())
    assert r["measurements"] == 78 and note in r["warnings"]


def _two_markers(robot, Q, rng):
    a = points(robot, Q, rng)
    b = points(robot, Q, rng, marker=np.array([-0.03, 0.04, 0.06]))
    return a, b


def test_one_of_two_markers_chosen_with_markers(truth, tmp_path, capsys):
    nominal, table, robot = truth
    rng = np.random.default_rng(6)
    Q = rng.uniform(nominal.lower_limits(), nominal.upper_limits(), (150, 6))
    a, b = _two_markers(robot, Q, rng)
    path = tmp_path / "m2.csv"
    head = [f"q{k}" for k in range(1, 7)] + ["m2.x", "m2.y", "m2.z", "m1.x", "m1.y", "m1.z"]
    lines = [",".join(head)] + [
        ",".join(repr(float(v)) for v in (*q, *y2, *y1)) for q, y1, y2 in zip(Q, a, b, strict=True)
    ]
    path.write_text("\n".join(lines) + "\n")
    rep = tmp_path / "r.json"
    argv = ["calibrate", "puma560", str(path), "-o", str(tmp_path / "o.yaml"), "--markers", "m2"]
    assert main([*argv, "--report", str(rep)]) == 0
    m = json.loads(rep.read_text())["markers"]
    assert list(m) == ["m2"]
    n, t = nominal.rows, table.rows
    ref = np.linalg.inv(dh_row(n[5])) @ dh_row(t[5]) @ np.array([-0.03, 0.04, 0.06, 1])
    np.testing.assert_allclose(m["m2"], ref[:3], atol=1e-4)
    capsys.readouterr()
    # without --markers: refused, one line saying what to do instead
    out = tmp_path / "x.yaml"
    assert main(["calibrate", "puma560", str(path), "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"robokin: error: {path}: 2 markers (m1,m2)")
    assert "--markers m1" in err[0] and "robokin convert" in err[0] and "--tip tool0" in err[0]
    assert not out.exists()


HEAD = "q1,q2,q3,q4,q5,q6,m1.x,m1.y,m1.z"
ROW = "0.1,0.2,0.3,0.4,0.5,0.6,1.0,2.0,3.0"


@pytest.mark.parametrize(
    ("text", "extra", "where", "what"),
    [
        (
            f"{HEAD}\n{ROW}\n0.1,0.2,0.3,0.4,0.5,0.6,1.0,oops,3.0\n",
            [],
            "line 3, column m1.y",
            "not a number",
        ),
        ("q1,q2,q3,q4,q5,m1.x,m1.y,m1.z\n0,0,0,0,0,1,2,3\n", [], "line 1", "joint_6"),
        (f"{HEAD}\n{ROW}\n", ["--markers", "m3"], "--markers", "no marker 'm3'"),
        (f"{HEAD},sigma\n{ROW},0.001\n{ROW},0.002\n" * 1, [], "column sigma", "varies"),
        (f"{HEAD}\n" + f"{ROW}\n" * 12, [], "", "do not determine the measurement frame"),
        (
            "q1,q2,q3,q4,q5,q6,x,y,z\n0,0,0,0,0,0,1,2,3\n",
            ["--markers", "m1"],
            "--markers",
            "no marker columns",
        ),
    ],
)
def test_bad_marker_files_exit_2_with_one_line(tmp_path, capsys, text, extra, where, what):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    out = tmp_path / "o.yaml"
    assert main(["calibrate", "puma560", str(path), "-o", str(out), *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("robokin: error: "), err
    assert where in err[0] and what in err[0], err[0]
    assert not out.exists()


def test_held_out_data_must_be_marker_data_too(truth, tmp_path, capsys):
    path = marker_csv(tmp_path / "m.csv", truth, 8, 60)
    held = tmp_path / "h.csv"
    held.write_text("q1,q2,q3,q4,q5,q6,x,y,z\n" + "0,0,0,0,0,0,1,2,3\n" * 5)
    out = tmp_path / "o.yaml"
    argv = ["calibrate", "puma560", str(path), "-o", str(out), "--validate", str(held)]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"robokin: error: {held}") and "same way" in err[0]
    assert not out.exists()


def test_planar_arm_needs_the_marker_offset_from_its_plane_held(tmp_path, capsys):
    nominal = table_from_source("planar_3r")
    robot = robokin.load("planar_3r")
    rng = np.random.default_rng(9)
    Q = rng.uniform(nominal.lower_limits(), nominal.upper_limits(), (60, nominal.nq))
    path = write(tmp_path / "p.csv", Q, points(robot, Q, rng))
    out, rep = tmp_path / "o.yaml", tmp_path / "r.json"
    argv = ["calibrate", "planar_3r", str(path), "-o", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no poses of planar_3r can separate tool.z" in err[0]
    assert "--fix tool.z" in err[0] and not out.exists()
    # held at 0: the frame takes the marker's offset from the plane (the z of the tool0 frame)
    assert main([*argv, "--fix", "tool.z", "--report", str(rep)]) == 0
    r = json.loads(rep.read_text())
    m = np.array(r["markers"]["m1"])
    # the nominal arm: the marker's in-plane offset is recovered
    np.testing.assert_allclose(m[:2], MARKER[:2], atol=5 * max(r["markers_std"]["m1"][:2]))
    assert abs(m[2]) < 1e-12
    T = np.array(r["frame"]["T_meas_base"])
    np.testing.assert_allclose(T[:3, :3], FRAME[:3, :3], atol=1e-4)
    # the frame's translation differs from the true one by the marker's z along the plane normal
    shift = T[:3, 3] - FRAME[:3, 3]
    np.testing.assert_allclose(shift, FRAME[:3, 2] * MARKER[2], atol=1e-4)


def test_python_api_gives_the_same_frame_marker_and_table_as_the_command(calibrated, truth):
    from robokin.calibration import Weights, calibrate_markers, read_for_table

    argv, out, rep_path, _, fit, _ = calibrated
    if not out.exists():
        assert main(argv) == 0
    nominal = truth[0]
    data = read_for_table(str(fit), [f"joint_{k}" for k in range(1, 7)], 6)
    cal = calibrate_markers(nominal, data, identify="dh,frame,markers", weights=Weights(NOISE))
    rep = json.loads(rep_path.read_text())
    np.testing.assert_allclose(cal.T_meas_base, rep["frame"]["T_meas_base"], atol=1e-12)
    np.testing.assert_allclose(cal.marker, rep["markers"]["m1"], atol=1e-12)
    np.testing.assert_allclose(cal.marker_std, rep["markers_std"]["m1"], rtol=1e-9)
    Q = np.random.default_rng(1).uniform(-1, 1, (5, 6))
    np.testing.assert_allclose(
        robokin.load(cal.table).fk_batch(Q), robokin.load(str(out)).fk_batch(Q), atol=1e-9
    )
