"""Command-line helpers of the security tests: run ``main`` in-process, check one-line errors."""

from __future__ import annotations

from robokin.cli.main import main


def run(capsys, *argv):
    """(exit code, stdout, stderr) of ``robokin ARGV``, in-process."""
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def one_line_error(code, out, err):
    """Exit 2, nothing on stdout, and one ``robokin: error: ...`` line on stderr."""
    assert code == 2, err
    assert out == ""
    assert len(err.strip().splitlines()) == 1 and err.startswith("robokin: error: "), err
