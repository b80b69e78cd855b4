"""Outputs: all or none, never an input, never a FIFO or device, modes kept."""

from __future__ import annotations

import errno
import os
import stat
import tempfile

import pytest
from cli_helpers import one_line_error, run

from robokin.cli import common
from robokin.errors import OutputError


@pytest.fixture()
def table(tmp_path):
    f = tmp_path / "arm.yaml"
    f.write_text(
        "name: arm\nconvention: dh\nlinks:\n"
        "  - {alpha: 0, a: 0.4, d: 0, theta: 0}\n  - {alpha: 0, a: 0.3, d: 0, theta: 0}\n"
    )
    return f


@pytest.mark.parametrize(
    "argv",
    [
        ["convert", "{t}", "-o", "{d}/a.urdf", "--xacro", "{d}/missing/b.xacro"],
        ["convert", "{t}", "-o", "{d}/missing/a.urdf", "--xacro", "{d}/b.xacro"],
        [
            "simulate",
            "{t}",
            "--poses",
            "10",
            "--noise",
            "0",
            "-o",
            "{d}/a.csv",
            "--truth",
            "{d}/missing/b.yaml",
        ],
        ["calibrate", "{t}", "{d}/m.csv", "-o", "{d}/a.yaml", "--report", "{d}/missing/r.json"],
        ["calibrate", "{t}", "{d}/m.csv", "-o", "{d}/a.yaml", "--urdf", "{d}/missing/u.urdf"],
    ],
)
def test_a_failing_second_output_leaves_nothing(capsys, tmp_path, table, argv):
    assert (
        run(capsys, "simulate", table, "--poses", "30", "--noise", "0", "-o", tmp_path / "m.csv")[0]
        == 0
    )
    before = set(os.listdir(tmp_path))
    one_line_error(*run(capsys, *(a.format(t=table, d=tmp_path) for a in argv)))
    assert set(os.listdir(tmp_path)) == before  # no output, no temporary file


def test_a_write_failure_after_the_checks_leaves_nothing(capsys, tmp_path, table, monkeypatch):
    real = tempfile.mkstemp
    calls = []

    def mkstemp(*args, **kwargs):
        calls.append(1)
        if len(calls) == 2:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(*args, **kwargs)

    monkeypatch.setattr(tempfile, "mkstemp", mkstemp)
    before = set(os.listdir(tmp_path))
    code, _, err = run(
        capsys, "convert", table, "-o", tmp_path / "a.urdf", "--xacro", tmp_path / "b.xacro"
    )
    one_line_error(code, "", err)
    assert "No space left" in err and set(os.listdir(tmp_path)) == before


@pytest.mark.parametrize("how", ["same", "symlink", "hardlink"])
def test_output_equal_to_the_input_is_refused(capsys, tmp_path, table, how):
    original = table.read_text()
    target = table
    if how == "symlink":
        target = tmp_path / "link.yaml"
        target.symlink_to(table)
    elif how == "hardlink":
        target = tmp_path / "hard.yaml"
        os.link(table, target)
    code, out, err = run(capsys, "convert", table, "-o", target)
    one_line_error(code, out, err)
    assert "is an input" in err and table.read_text() == original


def test_calibrate_output_equal_to_its_measurements_is_refused(capsys, tmp_path, table):
    meas = tmp_path / "m.csv"
    assert run(capsys, "simulate", table, "--poses", "30", "--noise", "0", "-o", meas)[0] == 0
    original = meas.read_text()
    one_line_error(*run(capsys, "calibrate", table, meas, "-o", meas))
    assert meas.read_text() == original


def test_dh_from_urdf_output_equal_to_its_input_is_refused(capsys, tmp_path, table):
    urdf = tmp_path / "arm.urdf"
    assert run(capsys, "convert", table, "-o", urdf)[0] == 0
    original = urdf.read_text()
    one_line_error(*run(capsys, "dh-from-urdf", urdf, "-o", urdf))
    assert urdf.read_text() == original


def test_fifo_and_device_outputs_are_refused(capsys, tmp_path, table):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    one_line_error(*run(capsys, "convert", table, "-o", fifo))
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)
    one_line_error(*run(capsys, "convert", table, "-o", "/dev/null"))
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)
    one_line_error(*run(capsys, "convert", table, "-o", tmp_path))  # a folder


def test_modes_are_kept_and_new_files_follow_the_umask(capsys, tmp_path, table):
    out = tmp_path / "a.urdf"
    out.write_text("old")
    out.chmod(0o600)
    assert run(capsys, "convert", table, "-o", out)[0] == 0
    assert stat.S_IMODE(os.stat(out).st_mode) == 0o600 and "<robot" in out.read_text()
    new = tmp_path / "b.urdf"
    umask = os.umask(0o027)
    try:
        assert run(capsys, "convert", table, "-o", new)[0] == 0
    finally:
        os.umask(umask)
    assert stat.S_IMODE(os.stat(new).st_mode) == 0o640


def test_the_same_output_twice_is_refused(tmp_path):
    with pytest.raises(OutputError, match="given twice"):
        common.write_outputs([(tmp_path / "a", "1"), (tmp_path / "a", "2")])
    assert not (tmp_path / "a").exists()


def test_a_failing_rename_restores_the_outputs_already_placed(tmp_path, monkeypatch):
    first, second = tmp_path / "a.urdf", tmp_path / "b.urdf"
    first.write_text("old a")
    real = os.replace
    calls = []

    def replace(src, dst):
        calls.append(dst)
        if str(dst) == str(second):
            raise OSError(errno.EIO, "Input/output error")
        return real(src, dst)

    monkeypatch.setattr(os, "replace", replace)
    with pytest.raises(OutputError, match="Input/output error"):
        common.write_outputs([(first, "new a"), (second, "new b")])
    assert first.read_text() == "old a" and not second.exists()
    assert sorted(os.listdir(tmp_path)) == ["a.urdf"]  # no temporary file or backup left
    assert len(calls) >= 2


@pytest.mark.slow
def test_plots_and_pages_keep_modes_too(capsys, tmp_path):
    """Files written outside the command layer (plots, pages) follow the same rules."""
    from robokin.outputs import write_atomic

    png, page = tmp_path / "ws.png", tmp_path / "page.html"
    png.write_bytes(b"old")
    png.chmod(0o600)
    assert run(capsys, "workspace", "planar_2r", "--samples", "4096", "--plot", png)[0] == 0
    assert stat.S_IMODE(os.stat(png).st_mode) == 0o600
    assert png.read_bytes().startswith(b"\x89PNG")
    umask = os.umask(0o022)
    try:
        write_atomic(page, "<html></html>")
        fresh = tmp_path / "fresh.png"  # the library's own plot writer, not the command's
        import robokin
        from robokin.analysis import workspace
        from robokin.analysis.plots import plot_workspace

        plot_workspace(workspace(robokin.load("planar_2r"), samples=4096), fresh)
    finally:
        os.umask(umask)
    assert stat.S_IMODE(os.stat(page).st_mode) == 0o644
    assert stat.S_IMODE(os.stat(fresh).st_mode) == 0o644  # not mkstemp's 0600


@pytest.mark.slow
def test_reachability_outputs_are_all_or_nothing(capsys, tmp_path):
    """A failing --plot (missing folder) is found before the work; -o is not written."""
    ok, bad = tmp_path / "map.npz", tmp_path / "no" / "such" / "map.png"
    args = ["reachability", "planar_2r", "--voxel", "0.5", "--orientations", "2", "--workers", "1"]
    one_line_error(*run(capsys, *args, "-o", ok, "--plot", bad))
    assert not ok.exists()
    code, out, err = run(capsys, *args, "-o", ok, "--plot", tmp_path / "map.png")
    assert code == 0, err
    assert ok.exists() and (tmp_path / "map.png").read_bytes().startswith(b"\x89PNG")


def test_plan_poses_refuses_its_input_as_output(capsys, tmp_path):
    table = tmp_path / "arm.yaml"
    from robokin.catalog import load_table
    from robokin.dh.parse import yaml_from_table

    table.write_text(yaml_from_table(load_table("planar_2r")))
    before = table.read_text()
    one_line_error(*run(capsys, "plan-poses", table, "--poses", "3", "-o", table))
    assert table.read_text() == before
