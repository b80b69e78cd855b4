"""robokin workspace / redundancy through the CLI: the contract's JSON and errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from robokin.cli.main import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.slow
def test_workspace_json_planar(capsys, tmp_path):
    plot = tmp_path / "ws.png"
    code, out, _ = run(
        capsys,
        "workspace",
        "planar_2r",
        "--samples",
        "65536",
        "--seed",
        "3",
        "--plot",
        str(plot),
        "--json",
    )
    assert code == 0
    data = json.loads(out)
    assert data["samples"] == 65536 and data["dimension"] == 2
    assert data["measure"] == pytest.approx(4 * np.pi * 0.5 * 0.3, rel=0.02)
    lo, hi = np.array(data["bounds"])  # one entry per dimension: x, y of the plane
    assert np.allclose(hi, [0.8, 0.8], atol=0.01) and np.allclose(lo, [-0.8, -0.8], atol=0.01)
    assert np.array(data["bounds_world"]).shape == (2, 3)
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.slow
def test_workspace_json_spatial(capsys):
    code, out, _ = run(capsys, "workspace", "anthropomorphic_3r", "--samples", "65536", "--json")
    assert code == 0
    data = json.loads(out)
    a2, a3 = 0.4, 0.35
    exact = 4 / 3 * np.pi * ((a2 + a3) ** 3 - abs(a2 - a3) ** 3)
    assert data["dimension"] == 3 and data["measure"] == pytest.approx(exact, rel=0.02)
    lo, hi = np.array(data["bounds"])
    assert np.allclose(hi, [0.75] * 3, atol=0.02) and np.allclose(lo, [-0.75] * 3, atol=0.02)


def test_redundancy_planar_3r(capsys):
    code, out, _ = run(
        capsys, "redundancy", "planar_3r", "--task", "planar", "--q", "0.3,0.8,-0.5", "--json"
    )
    assert code == 0
    data = json.loads(out)
    assert (data["joints"], data["task_dimension"], data["degree_of_redundancy"]) == (3, 2, 1)
    assert data["rank"] == 2 and data["singular"] is False
    n = np.array(data["null_space"])
    assert n.shape == (3, 1) and np.isclose(np.linalg.norm(n), 1.0)


def test_redundancy_detects_stretched_arm(capsys):
    code, out, _ = run(
        capsys, "redundancy", "planar_3r", "--task", "planar", "--q", "0.4,0,0", "--json"
    )
    data = json.loads(out)
    assert code == 0 and data["singular"] is True and data["rank"] == 1


def test_redundancy_coordinate_list_and_pose(capsys):
    code, out, _ = run(capsys, "redundancy", "stanford", "--task", "x,y,z,wz", "--json")
    assert code == 0 and json.loads(out)["degree_of_redundancy"] == 2
    code, out, _ = run(capsys, "redundancy", "stanford", "--task", "pose", "--json")
    assert code == 0 and json.loads(out)["degree_of_redundancy"] == 0


@pytest.mark.parametrize(
    "argv",
    [
        ["redundancy", "stanford", "--task", "xyzzy"],
        ["redundancy", "stanford", "--task", "pose", "--q", "1,2"],
        ["redundancy", "stanford", "--task", "pose", "--q", "nan,0,0.5,0,0,0"],
        ["workspace", "no_such_arm"],
        ["workspace", "planar_2r", "--samples", "0"],
    ],
)
def test_bad_input_is_exit_2_one_line(capsys, argv):
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and err.startswith("robokin: error: ")


def test_workspace_executor_options_bad_input_is_one_line_and_writes_nothing(capsys, tmp_path):
    plot = tmp_path / "ws.png"
    for opts in (["--workers", "0"], ["--workers", "-3"], ["--dask", "tcp://127.0.0.1:9"]):
        code, out, err = run(capsys, "workspace", "planar_2r", "--plot", str(plot), *opts)
        assert code == 2 and out == "" and err.count("\n") == 1, (opts, err)
        assert err.startswith("robokin: error: ") and opts[0] in err
        assert not plot.exists()


def test_reachability_of_an_arm_that_cannot_orient_uses_the_position_task(capsys, tmp_path):
    out_map = tmp_path / "map.npz"
    code = main(
        ["reachability", "anthropomorphic_3r", "--voxel", "0.15", "-o", str(out_map), "--json"]
    )
    out, _ = capsys.readouterr()
    assert code == 0
    obj = json.loads(out)
    assert obj["task"] == "position" and "cannot orient" in obj["note"]
    assert obj["orientations"] == 1 and obj["volume_dexterous"] == 0.0
    # independent reference: shoulder at the origin, links 0.4 and 0.35, full joint ranges:
    # a point is reachable iff 0.05 <= |p| <= 0.75
    with np.load(out_map) as z:
        index, origin, voxel = z["index"], z["origin"], float(z["voxel"])
    centres = origin + (np.argwhere(np.ones(index.shape, bool)) + 0.5) * voxel
    r = np.linalg.norm(centres, axis=1)
    flat = index.reshape(-1)
    inside, outside = (r > 0.06) & (r < 0.74), r > 0.76
    assert inside.sum() > 100 and np.all(flat[inside] == 1.0)
    assert np.all(flat[outside] == 0.0)
