"""robokin ik: exit codes 0 / 1 / 2 and the contract's JSON keys."""

import json

import numpy as np
import pytest

import robokin
from robokin.cli.main import main

KEYS = {"frame", "success", "q", "position_error", "orientation_error", "iterations"}


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_solved_target_exits_0_with_the_json_keys(capsys):
    robot = robokin.load("ur5")
    q = np.array([0.3, -1.2, 1.4, -0.5, 1.1, 0.2])
    T = robot.fk(q)
    code, out, _ = run(
        capsys, "ik", "ur5", "--T", ",".join(f"{v:.17g}" for v in T.ravel()), "--json"
    )
    assert code == 0
    data = json.loads(out)
    assert set(data) == KEYS and data["success"] is True and data["frame"] == "tool0"
    A = robot.fk(np.array(data["q"]))
    assert np.linalg.norm(A[:3, 3] - T[:3, 3]) <= 1e-6


def test_xyz_rpy_and_negative_values(capsys):
    robot = robokin.load("ur5")
    code, out, _ = run(
        capsys,
        "ik",
        "ur5",
        "--xyz",
        "-0.3,0.2,0.4",
        "--rpy",
        "-3.0,0.1,0.2",
        "--q0",
        "-0.5,-1,1,0,1,0",
        "--json",
    )
    data = json.loads(out)
    assert code == 0 and data["success"]
    from robokin.dh.transforms import T_from_xyz_rpy

    T = T_from_xyz_rpy([-0.3, 0.2, 0.4], [-3.0, 0.1, 0.2])
    A = robot.fk(np.array(data["q"]))
    assert (
        np.linalg.norm(A[:3, 3] - T[:3, 3]) <= 1e-6 and np.abs(A[:3, :3] - T[:3, :3]).max() < 1e-5
    )


@pytest.mark.slow
def test_unreachable_exits_1_and_still_prints_json(capsys):
    code, out, _ = run(capsys, "ik", "ur5", "--xyz", "4,0,0", "--task", "position", "--json")
    assert code == 1
    data = json.loads(out)
    assert set(data) == KEYS and data["success"] is False and data["position_error"] > 2.5


@pytest.mark.slow
def test_bad_input_exits_2_with_one_line(capsys):
    for argv in (
        ["ik", "ur5", "--xyz", "1,2"],
        ["ik", "ur5"],
        ["ik", "ur5", "--xyz", "0.3,0,0.3", "--task", "x,q"],
        ["ik", "ur5", "--T", ",".join(["1"] * 16)],
        ["ik", "ur5", "--xyz", "0.3,0,0.3", "--frame", "nope"],
        ["ik", "ur5", "--xyz", "0.3,0,0.3", "--q0", "1,2"],
        ["ik", "nosuchrobot", "--xyz", "0.3,0,0.3"],
        ["ik", "panda", "--xyz", "0.3,0,0.3", "--all"],
    ):
        code, out, err = run(capsys, *argv)
        assert code == 2, argv
        assert err.startswith("robokin: error: ") and err.count("\n") == 1, (argv, err)
        assert out == ""
        if "x,q" in argv:
            assert "--task: unknown task 'x,q'" in err  # the option, as typed


def test_all_adds_solutions(capsys):
    robot = robokin.load("planar_2r")
    T = robot.fk(np.array([0.4, 1.1]))
    code, out, _ = run(
        capsys,
        "ik",
        "planar_2r",
        "--xyz",
        f"{float(T[0, 3])!r},{float(T[1, 3])!r},0",
        "--task",
        "planar",
        "--all",
        "--json",
    )
    data = json.loads(out)
    assert code == 0 and set(data) == KEYS | {"solutions", "labels"}
    assert len(data["solutions"]) == 2 and sorted(data["labels"]) == ["down", "up"]
    for s in data["solutions"]:
        assert np.linalg.norm(robot.fk(np.array(s))[:2, 3] - T[:2, 3]) < 1e-9


@pytest.mark.slow
def test_all_prints_labelled_configurations_and_copies_on_request(capsys):
    robot = robokin.load("ur5")
    T = robot.fk(np.array([0.3, -1.0, 1.2, 0.4, 0.9, -2.5]))
    t16 = ",".join(repr(float(v)) for v in T.ravel())
    code, out, _ = run(capsys, "ik", "ur5", "--T", t16, "--all")
    lines = [x for x in out.splitlines() if x.startswith("  ")]
    assert code == 0 and len(lines) == 8 and "8 closed-form configuration(s)" in out
    assert all(x.split()[0].count("-") == 2 for x in lines)  # shoulder-elbow-wrist
    code, out, _ = run(capsys, "ik", "ur5", "--T", t16, "--all", "--copies", "--json")
    data = json.loads(out)
    assert code == 0 and len(data["solutions"]) == 512 == len(data["labels"])
    code, _, err = run(capsys, "ik", "ur5", "--T", t16, "--copies")
    assert code == 2 and err.count("\n") == 1


def test_text_output(capsys):
    code, out, _ = run(capsys, "ik", "stanford", "--xyz", "0.3,0.2,0.5", "--task", "position")
    assert code == 0 and "solved" in out and "q = [" in out
