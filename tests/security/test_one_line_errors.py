"""Inputs that used to raise tracebacks: now exit 2 with one line, nothing written."""

from __future__ import annotations

import pytest
from cli_helpers import one_line_error, run

from robokin.cli.main import main

ROW = "name: t\nconvention: dh\nlinks:\n  - {{alpha: 0, a: {a}, d: 0, theta: 0}}\n"


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ("!!int x", "not a valid int"),
        ("!!float x", "not a valid float"),
        ("!!bool x", "not a valid bool"),
        ("!!timestamp x", "tag 'tag:yaml.org,2002:timestamp' is not allowed"),
        ("!!set x", "tag 'tag:yaml.org,2002:set' is not allowed"),
        ("!!omap x", "is not allowed"),
        ("!!binary AAAA", "is not allowed"),
        ("2001-01-01", "timestamp' is not allowed"),
        ("1" * 5000, "not a valid int"),
        ("{[1]: 2}", "a key must be text or a number"),
        ("{{a: 1}: 2}", "a key must be text or a number"),
    ],
)
def test_yaml_values_of_the_wrong_kind(capsys, tmp_path, value, message):
    f = tmp_path / "t.yaml"
    f.write_text(ROW.format(a=value))
    code, out, err = run(capsys, "show", f)
    one_line_error(code, out, err)
    assert message in err and "line 4" in err


@pytest.mark.parametrize("text", ["[1]: 2\n", "? {a: 1}\n: 2\n", "? [x, [y]]\n"])
def test_unhashable_top_level_keys(capsys, tmp_path, text):
    f = tmp_path / "t.yaml"
    f.write_text(text)
    one_line_error(*run(capsys, "show", f))


@pytest.mark.parametrize(
    "argv",
    [
        ["view", "planar_2r", "--html", "{tmp}/missing/out.html"],
        ["workspace", "planar_2r", "--samples", "1000", "--plot", "{tmp}/missing/out.png"],
        ["convert", "planar_2r", "-o", "{tmp}/missing/out.urdf"],
        ["demo", "--no-view", "--out", "{tmp}/file"],
    ],
)
def test_outputs_into_a_missing_folder(capsys, tmp_path, argv):
    (tmp_path / "file").write_text("a file, not a folder")
    code, out, err = run(capsys, *(a.format(tmp=tmp_path) for a in argv))
    assert code == 2 and len(err.strip().splitlines()) == 1 and err.startswith("robokin: error: ")
    assert not (tmp_path / "missing").exists()


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (b"\xff\xfe0,0\n", "not UTF-8"),
        (b"0,0\n0,0,0\n", "same number of values"),
        (b"q1,q2\n0\n", "not a row of numbers"),
        (b"q1,q2\n0,0\n1\n", "not a row of numbers"),
        (b"0,0\n" + b"1" * 100 + b",0\n", "characters long"),
        (b"1e300,0\n", "finite and at most"),
    ],
)
def test_bad_trajectory_files(capsys, tmp_path, content, message):
    f = tmp_path / "q.csv"
    f.write_bytes(content)
    page = tmp_path / "out.html"
    code, out, err = run(capsys, "view", "planar_2r", "--trajectory", f, "--html", page)
    one_line_error(code, out, err)
    assert message in err
    assert not page.exists()


@pytest.mark.slow
def test_good_trajectory_still_works(capsys, tmp_path):
    f = tmp_path / "q.csv"
    f.write_text("q1,q2\n0,0\n0.1,0.2\n")
    code, _, err = run(
        capsys, "view", "planar_2r", "--trajectory", f, "--html", tmp_path / "o.html"
    )
    assert code == 0, err


@pytest.mark.slow
def test_matplotlib_errors_are_one_line(capsys, tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    import robokin.analysis.plots as plots

    def broken(*args, **kwargs):
        raise ValueError("Image size of 100000x100000 pixels is too large.\nsecond line")

    monkeypatch.setattr(plots, "plot_workspace", broken)
    png = tmp_path / "w.png"
    code, out, err = run(capsys, "workspace", "planar_2r", "--samples", "1000", "--plot", png)
    one_line_error(code, out, err)
    assert "matplotlib cannot draw the plot" in err and not png.exists()


@pytest.mark.slow
def test_workspace_plot_is_written_through_the_output_helper(capsys, tmp_path):
    pytest.importorskip("matplotlib")
    png = tmp_path / "w.png"
    png.write_bytes(b"old")
    png.chmod(0o600)
    code, _, err = run(capsys, "workspace", "planar_2r", "--samples", "1000", "--plot", png)
    assert code == 0, err
    assert png.read_bytes().startswith(b"\x89PNG") and png.stat().st_mode & 0o777 == 0o600


def test_an_unexpected_exception_is_still_one_line(capsys, monkeypatch):
    import robokin.cli.commands.show as show

    def broken(args):
        raise ValueError("a bug\nover two lines")

    monkeypatch.setattr(show, "run", broken)
    code, out, err = run(capsys, "show", "planar_2r")
    one_line_error(code, out, err)
    assert "internal error (ValueError: a bug over two lines)" in err
    monkeypatch.setenv("ROBOKIN_TRACEBACK", "1")
    with pytest.raises(ValueError, match="a bug"):
        main(["show", "planar_2r"])


def test_a_corrupt_mesh_is_one_line(capsys, tmp_path):
    """coal/assimp report over several lines; the error is one, without source locations."""
    pytest.importorskip("meshcat")
    (tmp_path / "bad.stl").write_text("solid x\nthis is not an stl\n")
    f = tmp_path / "m.urdf"
    f.write_text(
        '<robot name="m"><link name="a"><visual><geometry><mesh filename="bad.stl"/>'
        "</geometry></visual></link></robot>"
    )
    code, out, err = run(capsys, "view", f, "--html", tmp_path / "o.html")
    one_line_error(code, out, err)
    assert "Could not load resource" in err and "assimp.cpp" not in err
