"""robokin list / show / convert / demo, and the error contract of the CLI."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET

import pytest

from robokin import catalog
from robokin.cli.main import main
from robokin.dh import table_from_dict


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_list_json(capsys):
    code, out, _ = run(capsys, "list", "--json")
    assert code == 0
    names = [a["name"] for a in json.loads(out)["arms"]]
    assert names == catalog.names()
    for required in (
        "planar_2r",
        "planar_3r",
        "planar_3r_mdh",
        "spherical",
        "anthropomorphic_3r",
        "spherical_wrist",
        "stanford",
        "anthropomorphic_6r",
    ):
        assert required in names


def test_list_text(capsys):
    code, out, _ = run(capsys, "list")
    assert code == 0 and "stanford" in out


def test_show_json_is_the_yaml_schema_in_si(capsys, tmp_path):
    path = tmp_path / "arm.yaml"
    path.write_text(
        "name: arm\nconvention: mdh\nunits: {length: mm, angle: deg}\nlinks:\n"
        "  - {alpha: 90, a: 100, d: 0, theta: 0}\n"
        "  - {alpha: 0, a: 0, d: 0, theta: 0, joint: prismatic, limits: [0, 200]}\n"
    )
    code, out, _ = run(capsys, "show", str(path), "--json")
    assert code == 0
    data = json.loads(out)
    assert data["units"] == {"length": "m", "angle": "rad"}
    assert data["links"][0]["a"] == pytest.approx(0.1)
    assert data["links"][1]["limits"] == pytest.approx([0.0, 0.2])
    assert table_from_dict(data).rows == table_from_dict(data).rows  # loadable
    assert table_from_dict(data) == table_from_dict(data | {"name": "arm"})


def test_show_text(capsys):
    code, out, _ = run(capsys, "show", "spherical")
    assert code == 0 and "prismatic" in out


def test_convert_stdout_and_files(capsys, tmp_path):
    code, out, _ = run(capsys, "convert", "stanford")
    assert code == 0 and ET.fromstring(out.encode()).get("name") == "stanford"
    urdf, xacro = tmp_path / "s.urdf", tmp_path / "s.urdf.xacro"
    code, out, _ = run(capsys, "convert", "stanford", "-o", str(urdf), "--xacro", str(xacro))
    assert code == 0 and out == ""
    assert ET.parse(urdf).getroot().get("name") == "stanford"
    assert "xacro:robokin_joint" in xacro.read_text()


BAD_TABLES = {
    "misspelt.yaml": "name: a\nconvention: dh\nlinks:\n  - {alpha: 0, a: 1, d: 0, thetta: 0}\n",
    "nan.yaml": "name: a\nconvention: dh\nlinks:\n  - {alpha: .nan, a: 1, d: 0, theta: 0}\n",
    "hostile.yaml": "name: a\nconvention: dh\nlinks:\n"
    "  - {alpha: \"__import__('os').system('touch /tmp/pwned')\", a: 1, d: 0, theta: 0}\n",
    "xacro.yaml": "name: \"${xacro.load_yaml('/etc/passwd')}\"\nconvention: dh\nlinks:\n"
    "  - {alpha: 0, a: 1, d: 0, theta: 0}\n",
    "broken.yaml": "name: a\nconvention: dh\nlinks: [\n",
    "empty.yaml": "",
}


@pytest.mark.parametrize("filename", sorted(BAD_TABLES))
@pytest.mark.parametrize("command", ["show", "convert"])
def test_bad_input_exit_2_one_line_no_output_file(capsys, tmp_path, filename, command):
    path = tmp_path / filename
    path.write_text(BAD_TABLES[filename])
    out_file = tmp_path / "out.urdf"
    argv = [command, str(path)] + (
        ["-o", str(out_file), "--xacro", str(tmp_path / "x.xacro")] if command == "convert" else []
    )
    code, out, err = run(capsys, *argv)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(f"robokin: error: {path}: ")
    assert "Traceback" not in err and out == ""
    assert not out_file.exists() and not (tmp_path / "x.xacro").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == [filename]


def test_missing_file_and_unknown_arm(capsys, tmp_path):
    code, _, err = run(capsys, "convert", str(tmp_path / "nope.yaml"))
    assert code == 2 and "no such file" in err and err.count("\n") == 1
    code, _, err = run(capsys, "show", "no_such_arm")
    assert code == 2 and "valid catalog names" in err and "stanford" in err


def test_failed_convert_keeps_existing_output(capsys, tmp_path):
    out_file = tmp_path / "keep.urdf"
    out_file.write_text("previous")
    bad = tmp_path / "bad.yaml"
    bad.write_text(BAD_TABLES["nan.yaml"])
    assert run(capsys, "convert", str(bad), "-o", str(out_file))[0] == 2
    assert out_file.read_text() == "previous"


def test_usage_errors_are_one_line(capsys):
    code, _, err = run(capsys, "convert")
    assert code == 2 and len(err.strip().splitlines()) == 1 and err.startswith("robokin: error:")
    code, _, err = run(capsys, "frobnicate")
    assert code == 2 and len(err.strip().splitlines()) == 1


def test_q_value_starting_with_minus_is_accepted():
    from robokin.cli.main import _join_values

    assert _join_values(["fk", "x", "--q", "-0.5,1.2"]) == ["fk", "x", "--q=-0.5,1.2"]


@pytest.mark.slow
def test_demo_builds_and_checks_serial_arms(capsys, tmp_path):
    code, out, _ = run(capsys, "demo", "--out", str(tmp_path), "--no-view")
    for name in ("stanford", "planar_3r_mdh", "anthropomorphic_6r"):
        assert (tmp_path / "urdf" / f"{name}.urdf").exists()
        assert (tmp_path / "xacro" / f"{name}.urdf.xacro").exists()
        assert name in out
    assert "eq (79)" in out and "worst FK deviation" in out
    # the inverse-kinematics section: every closed form finds each target's own q
    ik_lines = [line for line in out.splitlines() if "closed form (" in line]
    assert len(ik_lines) >= 9 and all("own q found 100%" in line for line in ik_lines), out
    assert code == 0, out


def test_unwritable_output_is_exit_2(capsys, tmp_path):
    target = tmp_path / "no" / "such" / "dir" / "out.urdf"
    code, _, err = run(capsys, "convert", "planar_2r", "-o", str(target))
    assert code == 2 and err.startswith(f"robokin: error: {target}: cannot write")
    assert len(err.strip().splitlines()) == 1
