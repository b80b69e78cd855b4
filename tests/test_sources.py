"""SOURCE arguments: a URDF where a table is needed is named as such."""

from __future__ import annotations

import pytest

from robokin.cli.main import main
from robokin.description.urdf import urdf_from_table
from robokin.sources import table_from_source


@pytest.mark.parametrize("command", [["show"], ["convert"], ["plan-poses", "--poses", "3"]])
def test_a_urdf_in_the_working_folder_is_not_read_as_yaml(tmp_path, monkeypatch, capsys, command):
    # "arm.urdf" (no folder in the path) used to be parsed as YAML: a YAML
    # syntax error instead of "a URDF file has no DH table"
    monkeypatch.chdir(tmp_path)
    (tmp_path / "arm.urdf").write_text(urdf_from_table(table_from_source("planar_2r")))
    out = tmp_path / "out.csv"
    argv = [command[0], "arm.urdf", *command[1:]]
    argv += ["-o", str(out)] if command[0] == "plan-poses" else []
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert err[0].startswith("robokin: error: arm.urdf: a URDF file has no DH table here")
    assert not out.exists()
