"""Numerically invalid inputs are rejected at load; no command prints invalid JSON."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import robokin
import robokin.catalog
from robokin.cli.common import json_text
from robokin.cli.main import main
from robokin.errors import DescriptionError, RobokinError

JOINT = (
    '<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
    '<origin xyz="{xyz}" rpy="0 0 0"/><axis xyz="{axis}"/>'
    '<limit lower="{lower}" upper="{upper}" effort="1" velocity="1"/></joint>'
)


def urdf(tmp_path, xyz="0 0 0.1", axis="0 0 1", kind="revolute", lower="-1", upper="1"):
    body = JOINT.format(
        name="j1", kind=kind, parent="a", child="b", xyz=xyz, axis=axis, lower=lower, upper=upper
    )
    body += JOINT.format(
        name="j2",
        kind="revolute",
        parent="b",
        child="c",
        xyz="0.3 0 0",
        axis="0 1 0",
        lower="-1",
        upper="1",
    )
    f = tmp_path / "arm.urdf"
    f.write_text(
        f'<robot name="arm"><link name="a"/><link name="b"/><link name="c"/>{body}</robot>'
    )
    return f


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def strict_json(text: str):
    def refuse(name):
        raise ValueError(f"not JSON: {name}")

    return json.loads(text, parse_constant=refuse)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"axis": "0 0 0"}, "joint 'j1': zero joint axis"),
        ({"axis": "0 0 0", "kind": "prismatic"}, "joint 'j1': zero joint axis"),
        ({"axis": "0 0 0", "kind": "continuous"}, "joint 'j1': zero joint axis"),
        ({"axis": "1e-300 0 0"}, "joint 'j1': zero joint axis"),
        ({"axis": "nan 0 1"}, "joint 'j1' axis: expected 3 finite numbers"),
        ({"axis": "1e308 1e308 0"}, "joint 'j1': joint axis too large"),
        ({"xyz": "1e308 0 0"}, "joint 'j1': origin xyz '1e308 0 0' is absurd"),
        ({"xyz": "0 -2e4 0"}, "is absurd"),
        ({"xyz": "inf 0 0"}, "expected 3 finite numbers"),
    ],
)
@pytest.mark.parametrize(
    "command", [["fk", "{f}", "--q", "0,0", "--json"], ["dh-from-urdf", "{f}"]]
)
def test_invalid_urdfs_are_rejected_at_load(capsys, tmp_path, kwargs, message, command):
    f = urdf(tmp_path, **kwargs)
    code, out, err = run(capsys, *(a.format(f=f) for a in command))
    assert code == 2 and out == "", out
    assert len(err.strip().splitlines()) == 1 and message in err, err


def test_a_valid_urdf_gives_a_rigid_transform_and_strict_json(capsys, tmp_path):
    f = urdf(tmp_path, axis="1 1 0")  # unaligned axis, normalised by Pinocchio
    code, out, _ = run(capsys, "fk", f, "--q", "0.4,-0.3", "--json")
    assert code == 0
    T = np.array(strict_json(out)["T"])
    assert np.allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3), atol=1e-12)
    # independent reference: Rodrigues rotation about (1,1,0)/sqrt(2), then Ry(-0.3), offset 0.3
    k = np.array([1.0, 1.0, 0.0]) / math.sqrt(2)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    R1 = np.eye(3) + math.sin(0.4) * K + (1 - math.cos(0.4)) * K @ K
    p = np.array([0, 0, 0.1]) + R1 @ np.array([0.3, 0, 0])
    assert np.allclose(T[:3, 3], p, atol=1e-12)


def test_json_text_refuses_nan_and_infinity():
    assert strict_json(json_text({"a": [1.0, 2]})) == {"a": [1.0, 2]}
    for bad in (float("nan"), float("inf"), np.float64("-inf"), np.array([0.0, np.nan])):
        with pytest.raises(RobokinError, match="not finite"):
            json_text({"x": bad})


@pytest.mark.parametrize(
    "argv",
    [
        ["fk", "stanford", "--q", "0.1,0.2,0.5,0.3,0.2,0.1", "--json"],
        ["jacobian", "stanford", "--q", "0.1,0.2,0.5,0.3,0.2,0.1", "--json"],
        ["show", "puma560", "--json"],
        ["list", "--json"],
        ["workspace", "planar_2r", "--samples", "1000", "--json"],
    ],
)
@pytest.mark.slow
def test_json_outputs_are_strict_json(capsys, argv):
    code, out, _ = run(capsys, *argv)
    assert code == 0
    strict_json(out)


def test_dh_from_urdf_never_writes_a_table_robokin_refuses(capsys, tmp_path):
    """Limits of 1e300: refused when the URDF is read (beyond MAX_JOINT_LIMIT), nothing written."""
    f = urdf(tmp_path, lower="-1e300", upper="1e300", kind="prismatic", axis="0 0 1")
    out = tmp_path / "t.yaml"
    code, stdout, err = run(capsys, "dh-from-urdf", f, "-o", out)
    assert code == 2 and stdout == "" and len(err.strip().splitlines()) == 1, err
    assert "limit lower='-1e300'" in err and not out.exists()
    f = urdf(tmp_path)  # the same arm with sane limits round-trips
    assert run(capsys, "dh-from-urdf", f, "-o", out)[0] == 0
    table = robokin.load(out).table
    assert len(table.rows) == 2


def test_measured_positions_of_1e300_are_rejected(capsys, tmp_path):
    meas = tmp_path / "m.csv"
    assert run(capsys, "simulate", "planar_2r", "--poses", "20", "--noise", "0", "-o", meas)[0] == 0
    lines = meas.read_text().splitlines()
    cells = lines[3].split(",")
    cells[2] = "1e300"
    lines[3] = ",".join(cells)
    meas.write_text("\n".join(lines) + "\n")
    out = tmp_path / "cal.yaml"
    code, stdout, err = run(capsys, "calibrate", "planar_2r", meas, "-o", out)
    assert code == 2 and stdout == "" and "line 4, column x" in err and not out.exists()


@pytest.mark.slow
def test_workspace_of_an_arc_is_not_negative(capsys, tmp_path):
    """A 1-DOF arm reaches an arc: its area is exactly 0 (Richardson gave -8.5e-6 m^2)."""
    f = tmp_path / "one.yaml"
    f.write_text(
        "name: one\nconvention: dh\nlinks:\n"
        "  - {alpha: 0, a: 0.5, d: 0, theta: 0, limits: [-1, 1]}\n"
    )
    code, out, _ = run(capsys, "workspace", f, "--json")
    assert code == 0 and strict_json(out)["measure"] == 0.0
    code, out, _ = run(capsys, "workspace", "planar_2r", "--json")  # the clamp keeps real areas
    a1, a2 = (row.a for row in robokin.catalog.load_table("planar_2r").rows)
    annulus = math.pi * ((a1 + a2) ** 2 - (a1 - a2) ** 2)  # full-turn joints: an annulus
    assert abs(strict_json(out)["measure"] - annulus) < 0.01 * annulus


def test_pinocchio_stderr_is_one_line(capfd, tmp_path):
    """Pinocchio's C++ parser prints several lines on fd 2; the CLI prints one."""
    f = tmp_path / "nolimit.urdf"
    f.write_text(
        '<robot name="x"><link name="a"/><link name="b"/><joint name="j" type="revolute">'
        '<parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint></robot>'
    )
    code = main(["fk", str(f), "--q", "0"])
    out, err = capfd.readouterr()
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "does not specify limits" in err, err


def test_model_checks_name_the_frame():
    from robokin.description.model_io import model_from_urdf

    text = (
        '<robot name="x"><link name="a"/><link name="b"/><joint name="j" type="fixed">'
        '<parent link="a"/><child link="b"/><origin xyz="9000 0 0"/></joint></robot>'
    )
    assert model_from_urdf(text).nframes >= 2  # 9 km is within the limit
    with pytest.raises(DescriptionError, match="absurd"):
        model_from_urdf(text.replace("9000", "10001"))
