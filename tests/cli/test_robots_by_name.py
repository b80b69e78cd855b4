"""Robots of example-robot-data by name: the index, catalog precedence, the CLI's source line."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import robokin
from robokin import catalog, robots_by_name
from robokin.cli.main import main
from robokin.extract.example_robots import robots_dir, urdf_files


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.slow
def test_every_shipped_urdf_has_exactly_one_name():
    paths = [robots_by_name.urdf_of(n) for n in robots_by_name.names()]
    assert sorted(str(p.relative_to(robots_dir())) for p in paths) == urdf_files()
    assert not set(robots_by_name.names()) & set(catalog.names())
    assert robots_by_name.urdf_of("ur10").name == "ur10_robot.urdf"
    assert robots_by_name.urdf_of("ur3").name == "ur3_robot.urdf"  # the _robot file wins


def _pinocchio_reads(path: Path) -> bool:
    try:
        pin.buildModelFromUrdf(str(path))
    except Exception:  # noqa: BLE001 (the upstream file is broken)
        return False
    return True


@pytest.mark.slow
def test_every_name_loads_unless_pinocchio_itself_cannot_read_the_file():
    refused, bounded = [], []
    for name in robots_by_name.names():
        path = robots_by_name.urdf_of(name)
        if not _pinocchio_reads(path):
            refused.append(name)
            with pytest.raises(robokin.RobokinError):
                robokin.load(name)
            continue
        try:
            robot = robokin.load(name)
        except robokin.DescriptionError as err:  # a documented bound (robokin/limits.py)
            assert "must be finite and at most" in err.what, (name, err.what)
            bounded.append(name)
            continue
        assert robot.source == str(path)
    assert len(refused) <= 2, refused  # today: ur_description:ur3 (no robot name)
    assert bounded == ["iris"], bounded  # rotor joints limited to +-1e16 (MAX_JOINT_LIMIT)


def test_catalog_names_win():
    assert robokin.load("ur5").table is not None  # the catalog's DH table
    assert robots_by_name.resolve("ur5") == "ur5"
    assert robots_by_name.urdf_of("panda_description:panda").name == "panda.urdf"


@pytest.mark.slow
def test_fk_by_name_matches_pinocchio_on_the_file(capsys):
    q = np.array([0.3, -1.1, 0.9, -0.4, 1.2, 0.5])
    code, out, err = run(capsys, "fk", "ur10", "--q", ",".join(map(str, q)), "--json")
    assert code == 0
    path = robots_by_name.urdf_of("ur10")
    assert f"robokin: note: ur10: example-robot-data {path}" in err
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    T_ref = data.oMf[model.getFrameId(json.loads(out)["frame"])].homogeneous
    assert np.allclose(json.loads(out)["T"], T_ref, atol=1e-12)


def test_catalog_names_print_no_source_note(capsys):
    code, _, err = run(capsys, "fk", "planar_2r", "--q", "0.1,0.2")
    assert code == 0 and err == ""


@pytest.mark.slow
def test_list_all_shows_the_example_robots_with_their_source(capsys):
    code, out, _ = run(capsys, "list", "--all", "--json")
    data = json.loads(out)
    assert {a["source"] for a in data["arms"]} == {"catalog"}
    by_name = {a["name"]: a["source"] for a in data["example_robots"]}
    assert Path(by_name["ur10"]) == robots_by_name.urdf_of("ur10")
    assert len(by_name) == len(urdf_files())
    code, out, _ = run(capsys, "list", "--all")
    assert "ur_description/urdf/ur10_robot.urdf" in out
    code, out, _ = run(capsys, "list")
    assert "ur10" not in out


def test_show_of_a_urdf_name_says_what_it_is(capsys):
    code, _, err = run(capsys, "show", "ur10")
    assert code == 2 and "example-robot-data" in err and "dh-from-urdf" in err


def test_unknown_name_suggests_example_robots(capsys):
    code, _, err = run(capsys, "fk", "ur11", "--q", "0")
    assert code == 2 and "did you mean ur10" in err
