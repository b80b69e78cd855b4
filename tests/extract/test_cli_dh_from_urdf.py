"""``robokin dh-from-urdf`` on the command line."""

import numpy as np
from fk_compare import max_fk_error

from robokin.cli.main import main
from robokin.dh import table_from_file
from robokin.extract.example_robots import urdf_path

UR5 = urdf_path("ur_description/urdf/ur5_robot.urdf")


def test_writes_a_table_with_the_urdf_fk(tmp_path, capsys):
    out = tmp_path / "ur5.yaml"
    assert (
        main(["dh-from-urdf", str(UR5), "--tip", "tool0", "--convention", "mdh", "-o", str(out)])
        == 0
    )
    table = table_from_file(out)
    assert table.convention == "mdh" and table.nq == 6
    assert max_fk_error(UR5.read_text(), table, "world", "tool0", np.random.default_rng(1)) < 1e-9
    assert main(["show", str(out), "--json"]) == 0


def test_stdout_without_output(capsys):
    assert main(["dh-from-urdf", str(UR5), "--base", "base_link", "--tip", "ee_link"]) == 0
    assert "convention: dh" in capsys.readouterr().out


def _fails(args, capsys):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.startswith("robokin: error: ") and err.count("\n") == 1
    return err


def test_errors_are_one_line_and_leave_no_file(tmp_path, capsys):
    out = tmp_path / "t.yaml"
    assert "no such file" in _fails(
        ["dh-from-urdf", str(tmp_path / "x.urdf"), "-o", str(out)], capsys
    )
    bad = tmp_path / "bad.urdf"
    bad.write_text("<html></html>")
    assert "not a URDF" in _fails(["dh-from-urdf", str(bad), "-o", str(out)], capsys)
    assert "several deepest leaves" in _fails(["dh-from-urdf", str(UR5), "-o", str(out)], capsys)
    assert "no link 'nope'" in _fails(
        ["dh-from-urdf", str(UR5), "--tip", "nope", "-o", str(out)], capsys
    )
    assert "no chain" in _fails(
        ["dh-from-urdf", str(UR5), "--base", "tool0", "--tip", "base_link", "-o", str(out)], capsys
    )
    assert not out.exists()
    assert list(tmp_path.iterdir()) == [bad]
