"""robokin export on the command line: files named, all or nothing, bad input exit 2."""

from __future__ import annotations

import os

import pytest

from robokin.cli.main import main
from robokin.extract.example_robots import urdf_path


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def listing(folder):
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


def test_mjcf_and_ros2_name_what_they_wrote(capsys, tmp_path):
    code, out, err = run(capsys, "export", "ur5", "--format", "mjcf", "-o", str(tmp_path / "a.xml"))
    assert code == 0 and out == ""
    assert err == f"wrote {tmp_path / 'a.xml'}\n"
    pkg = tmp_path / "ur5_description"
    code, _, err = run(capsys, "export", "ur5", "--format", "ros2", "-o", str(pkg))
    assert code == 0
    files = sorted(line.removeprefix("wrote ") for line in err.splitlines())
    assert files == sorted(str(p) for p in pkg.rglob("*") if p.is_file())
    assert "package.xml" in listing(pkg)


def test_mjcf_to_stdout(capsys):
    code, out, _ = run(capsys, "export", "planar_2r", "--format", "mjcf", "--actuators")
    assert code == 0 and out.startswith('<mujoco model="planar_2r">') and "<position" in out


def test_existing_output_refused_unless_force(capsys, tmp_path):
    pkg = tmp_path / "ur5_description"
    pkg.mkdir()
    (pkg / "keep.txt").write_text("mine")
    code, _, err = run(capsys, "export", "ur5", "--format", "ros2", "-o", str(pkg))
    assert code == 2 and len(err.splitlines()) == 1 and "--force" in err
    assert listing(tmp_path) == ["ur5_description", "ur5_description/keep.txt"]
    code, _, _ = run(capsys, "export", "ur5", "--format", "ros2", "-o", str(pkg), "--force")
    assert code == 0 and not (pkg / "keep.txt").exists() and (pkg / "package.xml").is_file()
    assert not [p for p in os.listdir(tmp_path) if p.startswith(".")]  # no staging left
    (tmp_path / "a.xml").write_text("old")
    code, _, _ = run(capsys, "export", "ur5", "--format", "mjcf", "-o", str(tmp_path / "a.xml"))
    assert code == 2 and (tmp_path / "a.xml").read_text() == "old"
    empty = tmp_path / "empty_description"
    empty.mkdir()
    assert run(capsys, "export", "ur5", "--format", "ros2", "-o", str(empty))[0] == 0


@pytest.mark.parametrize(
    ("argv", "what"),
    [
        (["ur5", "--format", "sdf", "-o", "{d}/a.sdf"], "--format: unknown export format 'sdf'"),
        (["ur5", "--format", "mjcf", "-o", "{d}/missing/a.xml"], "does not exist"),
        (["ur5", "--format", "mjcf", "-o", "/proc/a.xml"], "cannot write"),
        (["ur5", "--format", "ros2", "-o", "{d}/Ur5_Description"], "package name"),
        (["ur5", "--format", "ros2", "-o", "{d}/5ur"], "package name"),
        (["ur5", "--format", "ros2", "-o", "{d}/ur5__description"], "package name"),
        (["ur5", "--format", "ros2", "-o", "{d}/ur5_description_"], "package name"),
        (["ur5", "--format", "ros2", "-o", "{d}/ur5-description"], "package name"),
        (["ur5", "--format", "ros2", "-o", "{d}/u"], "package name"),
        (["ur5", "--format", "mjcf", "--frame", "nope", "-o", "{d}/a.xml"], "--frame"),
        (["no_such_arm", "--format", "mjcf", "-o", "{d}/a.xml"], "not a catalog arm"),
    ],
)
@pytest.mark.slow
def test_bad_input_is_exit_2_one_line_nothing_written(capsys, tmp_path, argv, what):
    argv = [a.replace("{d}", str(tmp_path)) for a in argv]
    code, out, err = run(capsys, "export", *argv)
    assert code == 2 and out == ""
    assert len(err.splitlines()) == 1 and err.startswith("robokin: error: ")
    assert what in err
    assert listing(tmp_path) == []


def test_ros2_of_a_foreign_urdf_is_refused(capsys, tmp_path):
    urdf = str(urdf_path("ur_description/urdf/ur10_robot.urdf"))
    code, _, err = run(capsys, "export", urdf, "--format", "ros2", "-o", str(tmp_path / "ur10_d"))
    assert code == 2 and "DH table" in err and listing(tmp_path) == []


def test_an_input_is_never_replaced_even_with_force(capsys, tmp_path):
    (tmp_path / "arm").mkdir()
    table = tmp_path / "arm" / "arm.yaml"
    table.write_text("name: arm\nconvention: dh\nlinks:\n  - {alpha: 0, a: 0.5, d: 0, theta: 0}\n")
    for fmt, out in (("mjcf", table), ("ros2", tmp_path / "arm")):
        code, _, err = run(capsys, "export", str(table), "--format", fmt, "-o", str(out), "--force")
        assert code == 2 and "input" in err and len(err.splitlines()) == 1
    assert listing(tmp_path) == ["arm", "arm/arm.yaml"]


@pytest.mark.slow
def test_a_failed_rename_leaves_nothing_and_restores_what_force_replaced(tmp_path, monkeypatch):
    import robokin
    from robokin.errors import OutputError
    from robokin.export import export, write

    urdf = str(urdf_path("ur_description/urdf/ur10_robot.urdf"))
    robot = robokin.load(urdf)
    (tmp_path / "a.xml").write_text("old")
    real_replace, calls = os.replace, []

    def failing_replace(src, dst):
        calls.append(dst)
        if len(calls) == 3:  # a.xml backed up, the new a.xml placed, then a_meshes/ fails
            raise OSError(28, "No space left on device")
        real_replace(src, dst)

    monkeypatch.setattr(write.os, "replace", failing_replace)
    with pytest.raises(OutputError, match="No space left"):
        export(robot, "mjcf", tmp_path / "a.xml", force=True, frame="tool0")
    monkeypatch.setattr(write.os, "replace", real_replace)
    assert listing(tmp_path) == ["a.xml"] and (tmp_path / "a.xml").read_text() == "old"
