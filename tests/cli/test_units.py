"""--deg and --mm on the commands, and the warnings for values that look like degrees or mm."""

from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pytest

import robokin
from robokin.cli.main import main
from robokin.dh import table_from_dict
from robokin.dh.plausibility import UnitsWarning, implausible_units

Q_SI = np.array([0.3, -0.5, 0.45, 0.2, 0.7, -1.1])  # stanford: joint 3 prismatic [m]
REVOLUTE = np.array([True, True, False, True, True, True])
Q_USER = np.where(REVOLUTE, np.degrees(Q_SI), Q_SI * 1000)


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def csv(values) -> str:
    return ",".join(repr(float(v)) for v in values)


def test_fk_deg_mm_reads_and_prints_user_units(capsys):
    _, out, _ = run(capsys, "fk", "stanford", "--q", csv(Q_SI), "--json")
    si = json.loads(out)
    code, out, err = run(capsys, "fk", "stanford", "--q", csv(Q_USER), "--deg", "--mm", "--json")
    user = json.loads(out)
    assert code == 0 and "warning" not in err
    T_ref = robokin.load("stanford").fk(Q_SI)
    assert np.allclose(np.array(si["T"]), T_ref, atol=1e-12)
    T = np.array(user["T"])
    assert np.allclose(T[:3, :3], T_ref[:3, :3], atol=1e-12)
    assert np.allclose(T[:3, 3], T_ref[:3, 3] * 1000, atol=1e-9)
    assert np.allclose(user["x"]["rpy"], np.degrees(si["x"]["rpy"]), atol=1e-9)
    assert np.allclose(user["q"], Q_USER, atol=1e-9)
    assert user["units"] == {"length": "mm", "angle": "deg"} and "units" not in si


def test_jacobian_in_user_units_maps_user_dq_to_user_dx(capsys):
    code, out, _ = run(
        capsys, "jacobian", "stanford", "--q", csv(Q_USER), "--deg", "--mm", "--json"
    )
    assert code == 0
    J = np.array(json.loads(out)["J"])
    robot = robokin.load("stanford")
    dq_user = np.array([0.01, -0.02, 0.03, 0.01, 0.02, -0.01])  # deg and mm
    dq_si = np.where(REVOLUTE, np.radians(dq_user), dq_user / 1000)
    p0 = robot.fk(Q_SI)[:3, 3]
    p1 = robot.fk(Q_SI + dq_si)[:3, 3]
    assert np.allclose(J[:3] @ dq_user, (p1 - p0) * 1000, rtol=1e-3, atol=1e-6)


def test_ik_deg_mm_target_and_solution(capsys):
    T = robokin.load("puma560").fk(np.array([0.2, 0.3, -0.8, 0.1, 0.6, 0.4]))
    from robokin.kinematics.opspace import rpy_from_R

    xyz, rpy = T[:3, 3] * 1000, np.degrees(rpy_from_R(T[:3, :3]))
    code, out, err = run(
        capsys, "ik", "puma560", "--xyz", csv(xyz), "--rpy", csv(rpy), "--deg", "--mm", "--json"
    )
    assert code == 0 and "warning" not in err
    res = json.loads(out)
    q_si = np.radians(res["q"])
    assert np.allclose(robokin.load("puma560").fk(q_si), T, atol=1e-6)
    assert res["position_error"] < 1e-3  # mm


def test_show_deg_mm_round_trips(capsys):
    code, out, _ = run(capsys, "show", "puma560", "--deg", "--mm", "--json")
    data = json.loads(out)
    assert data["units"] == {"length": "mm", "angle": "deg"}
    assert data["links"][1]["a"] == pytest.approx(431.8)
    back, ref = table_from_dict(data).rows, robokin.catalog.load_table("puma560").rows
    for key in ("alpha", "a", "d", "theta", "beta", "lower", "upper"):
        assert np.allclose([getattr(r, key) for r in back], [getattr(r, key) for r in ref])
    code, out, _ = run(capsys, "show", "puma560", "--deg")
    assert "alpha [deg]" in out and "[-160, 160]" in out


def test_rpy_that_looks_like_degrees_warns(capsys):
    code, out, err = run(capsys, "ik", "puma560", "--xyz", "0.4,0.1,0.3", "--rpy", "180,0,0")
    assert "--rpy: value 1 (180)" in err and "--deg" in err
    code, out, err = run(
        capsys, "ik", "puma560", "--xyz", "0.4,0.1,0.3", "--rpy", "180,0,0", "--deg"
    )
    assert "looks like degrees" not in err


def test_q_that_looks_like_degrees_warns_only_on_revolute_joints(capsys):
    q = [0, 0, 7.5, 0, 0, 0]  # 7.5 on the prismatic joint: metres, no degree warning
    code, _, err = run(capsys, "fk", "stanford", "--q", csv(q))
    assert code == 0 and "looks like degrees" not in err
    _, _, err = run(capsys, "fk", "stanford", "--q", csv([30, 0, 0.5, 0, 0, 0]))
    assert "--q: value 1 (30)" in err and "looks like degrees" in err


DEG_TABLE = """name: degarm
convention: dh
links:
  - {alpha: 0, a: 0.3, d: 0, theta: 0}
  - {alpha: 90, a: 0, d: 400, theta: 0, limits: [-170, 170]}
"""


def test_table_in_degrees_without_units_warns_naming_the_row(capsys, tmp_path):
    path = tmp_path / "deg.yaml"
    path.write_text(DEG_TABLE)
    code, out, err = run(capsys, "show", str(path))
    assert code == 0
    lines = [line for line in err.splitlines() if line.startswith("robokin: warning:")]
    assert any(
        "row 2: alpha 90 looks like degrees" in x and "units: {angle: deg}" in x for x in lines
    )
    assert any("row 2: d 400 looks like millimetres" in x and "{length: mm}" in x for x in lines)


def test_table_with_units_or_plausible_values_does_not_warn(tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("error", UnitsWarning)
        text = DEG_TABLE.replace("links:", "units: {angle: deg, length: mm}\nlinks:")
        text = text.replace("a: 0.3", "a: 300")
        table_from_dict(__import__("yaml").safe_load(text))
        for name in robokin.catalog.names():
            robokin.catalog.load_table(name)


def test_plausibility_limits():
    base = {"name": "t", "convention": "dh", "links": [{"alpha": 0, "a": 0, "d": 0, "theta": 0}]}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UnitsWarning)
        ok = table_from_dict(
            base | {"links": [{"alpha": 2 * math.pi, "a": 9.9, "d": 0, "theta": 0}]}
        )
        bad = table_from_dict(base | {"links": [{"alpha": 6.3, "a": 0, "d": 10.5, "theta": 0}]})
    assert implausible_units(ok) == []
    assert len(implausible_units(bad)) == 2


@pytest.mark.slow
def test_workspace_mm_prints_lengths_areas_and_bounds_in_mm(capsys):
    argv = ("workspace", "planar_2r", "--samples", "1024", "--json")
    _, out, _ = run(capsys, *argv)
    si = json.loads(out)
    code, out, _ = run(capsys, *argv, "--mm")
    mm = json.loads(out)
    assert code == 0 and si["dimension"] == mm["dimension"] == 2
    assert mm["unit"] == "mm^2" and si["unit"] == "m^2"
    assert mm["measure"] == pytest.approx(si["measure"] * 1e6, rel=1e-12)
    assert np.allclose(mm["bounds_world"], np.array(si["bounds_world"]) * 1000, rtol=1e-12)
    est_si, est_mm = si["estimator"], mm["estimator"]
    assert est_mm["error_estimate"] == pytest.approx(est_si["error_estimate"] * 1e6)
    assert est_mm["resolution"] == pytest.approx(est_si["resolution"] * 1000)
    assert mm["dexterous"]["radius"] == pytest.approx(si["dexterous"]["radius"] * 1000)
    assert mm["dexterous"]["measure"] == pytest.approx(si["dexterous"]["measure"] * 1e6)
    assert mm["units"]["length"] == "mm" and "units" not in si
    code, out, _ = run(capsys, *argv[:-1], "--mm")
    assert f"measure {mm['measure']:.6g} mm^2" in out and "(mm)" in out


@pytest.mark.slow
def test_reachability_mm_reads_the_voxel_and_prints_in_mm(capsys):
    argv = ("reachability", "planar_2r", "--orientations", "2", "--json")
    _, out, _ = run(capsys, *argv, "--voxel", "0.2")
    si = json.loads(out)
    code, out, _ = run(capsys, *argv, "--voxel", "200", "--mm")
    mm = json.loads(out)
    assert code == 0 and mm["voxel"] == pytest.approx(200) and si["voxel"] == 0.2
    assert mm["voxels"] == si["voxels"] and mm["reachable_voxels"] == si["reachable_voxels"]
    assert mm["area_reachable"] == pytest.approx(si["area_reachable"] * 1e6)
    assert mm["volume_reachable"] == pytest.approx(si["volume_reachable"] * 1e9)
    assert np.allclose(mm["origin"], np.array(si["origin"]) * 1000)
    assert mm["units"]["length"] == "mm"
    code, out, err = run(capsys, "reachability", "planar_2r", "--voxel", "2e6", "--mm")
    assert code == 2 and "--voxel" in err and "1e+06] mm, got 2e+06" in err  # 2 km
