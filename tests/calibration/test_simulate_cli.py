"""robokin simulate: bounded options, plain words."""

from __future__ import annotations

import pytest

from robokin.cli.main import main


@pytest.mark.parametrize(
    "option", [["--noise", "1e308"], ["--perturb", "1e308"], ["--noise-angle", "1e308", "--pose"]]
)
def test_huge_sigmas_exit_2_and_write_nothing(tmp_path, capsys, option):
    out = tmp_path / "m.csv"
    argv = ["simulate", "puma560", "--poses", "5", "--noise", "1e-5", "-o", str(out)]
    assert main(argv + option) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and option[0] in err[0]
    assert not out.exists()


def test_unperturbed_truth_is_not_called_perturbed(tmp_path, capsys):
    out = tmp_path / "m.csv"
    argv = ["simulate", "stanford", "--poses", "5", "--noise", "0", "--perturb", "0"]
    assert main(argv + ["-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "perturbed stanford" not in text and "not perturbed" in text
