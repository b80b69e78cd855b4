"""Limits are enforced before the work starts, and fast (files are read only up to the limit)."""

from __future__ import annotations

import time

import pytest
from cli_helpers import one_line_error, run

from robokin import limits
from robokin.calibration.measurements import measurements_from_text
from robokin.description.model_io import check_urdf_text
from robokin.errors import DescriptionError, MeasurementError, TableError
from robokin.textfile import read_bytes


def chain_urdf(n_moving: int, n_fixed: int = 0) -> str:
    parts = ['<robot name="c"><link name="l0"/>']
    for i in range(1, n_moving + n_fixed + 1):
        kind = "revolute" if i <= n_moving else "fixed"
        parts.append(
            f'<link name="l{i}"/><joint name="j{i}" type="{kind}"><parent link="l{i - 1}"/>'
            f'<child link="l{i}"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>'
            '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        )
    return "".join(parts) + "</robot>"


# ----------------------------------------------------------------- file sizes, while reading


class CountingFile:
    """A file object that counts the bytes handed out (an endless stream)."""

    def __init__(self):
        self.given = 0

    def read(self, n):
        self.given += n
        return b"x" * n

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


def test_read_bytes_stops_after_limit_plus_one(monkeypatch):
    stream = CountingFile()
    monkeypatch.setattr("builtins.open", lambda *a, **k: stream)
    with pytest.raises(TableError, match="larger than the limit of 1000 bytes"):
        read_bytes("endless", TableError, 1000)
    assert stream.given == 1001


def test_read_bytes_at_the_limit_is_accepted(tmp_path):
    path = tmp_path / "f"
    path.write_bytes(b"a" * 1000)
    assert read_bytes(path, TableError, 1000) == b"a" * 1000


@pytest.mark.parametrize(
    ("suffix", "argv"),
    [
        (".yaml", ["show", "{f}"]),
        (".urdf", ["fk", "{f}", "--q", "0"]),
        (".urdf", ["dh-from-urdf", "{f}"]),
        (".csv", ["calibrate", "planar_2r", "{f}", "-o", "{out}"]),
        (".csv", ["view", "planar_2r", "--trajectory", "{f}", "--html", "{out}"]),
    ],
)
@pytest.mark.parametrize("kind", ["dev_zero", "sparse_200MB"])
def test_huge_inputs_fail_fast(capsys, tmp_path, suffix, argv, kind):
    f = tmp_path / f"big{suffix}"
    if kind == "dev_zero":
        f.symlink_to("/dev/zero")
    else:
        with open(f, "wb") as handle:
            handle.truncate(200_000_000)
    out = tmp_path / "out.yaml"
    start = time.perf_counter()
    code, stdout, err = run(capsys, *(a.format(f=f, out=out) for a in argv))
    assert time.perf_counter() - start < 10.0
    one_line_error(code, stdout, err)
    assert "larger than the limit" in err
    assert not out.exists()


# ----------------------------------------------------------------- model sizes


def test_moving_joint_limit():
    check_urdf_text(chain_urdf(limits.MAX_MOVING_JOINTS))  # the largest accepted
    with pytest.raises(DescriptionError, match="moving joints, more than the limit"):
        check_urdf_text(chain_urdf(limits.MAX_MOVING_JOINTS + 1))


def test_link_and_joint_limits():
    with pytest.raises(DescriptionError, match="links, more than the limit"):
        check_urdf_text(chain_urdf(2, limits.MAX_LINKS))
    text = chain_urdf(2, limits.MAX_JOINTS - 2)
    check_urdf_text(text)
    assert text.count("<link ") == limits.MAX_JOINTS + 1 <= limits.MAX_LINKS


@pytest.mark.slow
def test_long_chain_is_rejected_by_fk_before_pinocchio(capsys, tmp_path):
    f = tmp_path / "long.urdf"
    f.write_text(chain_urdf(5000))  # 5000 joints used to segfault Pinocchio
    start = time.perf_counter()
    one_line_error(*run(capsys, "fk", f, "--q", "0"))
    assert time.perf_counter() - start < 10.0


@pytest.mark.slow
def test_table_with_too_many_moving_rows(capsys, tmp_path):
    rows = "".join("  - {alpha: 0, a: 0.1, d: 0, theta: 0}\n" for _ in range(129))
    f = tmp_path / "many.yaml"
    f.write_text(f"name: many\nconvention: dh\nlinks:\n{rows}")
    code, out, err = run(capsys, "fk", f, "--q", ",".join(["0"] * 129))
    one_line_error(code, out, err)
    assert "129 moving joints" in err


def test_urdf_size_limit_on_text():
    with pytest.raises(DescriptionError, match="larger than the limit"):
        check_urdf_text(" " * (limits.MAX_URDF_BYTES + 1))


# ----------------------------------------------------------------- CSV rows and cells


@pytest.mark.slow
def test_csv_row_limit():
    row = "0,0,0,0,0\n"
    text = "q1,q2,x,y,z\n" + row * limits.MAX_CSV_ROWS
    assert measurements_from_text(text).n == limits.MAX_CSV_ROWS
    with pytest.raises(MeasurementError, match=f"more than {limits.MAX_CSV_ROWS} data lines"):
        measurements_from_text(text + row)


def test_csv_cell_limit(capsys, tmp_path):
    long = "0." + "1" * limits.MAX_CELL_CHARS
    f = tmp_path / "m.csv"
    f.write_text(f"q1,q2,x,y,z\n{long},0,0,0,0\n")
    code, out, err = run(capsys, "calibrate", "planar_2r", f, "-o", tmp_path / "o.yaml")
    one_line_error(code, out, err)
    assert "characters long" in err
    f.write_text("q1,q2,x,y,z\n" + "0," * 4 + "1" * 200_000 + "\n")  # past csv's own limit
    one_line_error(*run(capsys, "calibrate", "planar_2r", f, "-o", tmp_path / "o.yaml"))


def test_csv_column_limit():
    cols = ",".join(f"q{k}" for k in range(1, limits.MAX_CSV_COLUMNS + 1))
    with pytest.raises(MeasurementError, match="columns, more than the limit"):
        measurements_from_text(cols + ",x,y,z\n")


# ----------------------------------------------------------------- option values


@pytest.mark.parametrize(
    "argv",
    [
        ["workspace", "planar_2r", "--samples", "1e9"],
        ["workspace", "planar_2r", "--samples", str(limits.MAX_SAMPLES + 1)],
        ["workspace", "planar_2r", "--seed", "-1"],
        ["workspace", "planar_2r", "--seed", str(2**64)],
        [
            "simulate",
            "planar_2r",
            "--poses",
            str(limits.MAX_POSES + 1),
            "--noise",
            "0",
            "-o",
            "x.csv",
        ],
        ["simulate", "planar_2r", "--poses", "3", "--noise", "0", "--seed", "-5", "-o", "x.csv"],
        ["plan-poses", "planar_2r", "--poses", "3", "--seed", "-1", "-o", "x.csv"],
        ["plan-poses", "planar_2r", "--poses", "3", "--seed", str(2**64), "-o", "x.csv"],
        ["reachability", "planar_2r", "--voxel", "0.5", "--seed", "-1", "-o", "x.csv"],
        ["reachability", "planar_2r", "--orientations", str(limits.MAX_ORIENTATIONS + 1)],
        ["reachability", "ur5", "--voxel", "0.001", "-o", "x.csv"],
        ["view", "planar_2r", "--port", "70000"],
        ["view", "planar_2r", "--port", "0"],
        ["view", "planar_2r", "--port", "-1"],
    ],
)
@pytest.mark.slow
def test_option_limits(capsys, tmp_path, monkeypatch, argv):
    monkeypatch.chdir(tmp_path)
    one_line_error(*run(capsys, *argv))
    assert not (tmp_path / "x.csv").exists()


def comb_urdf(n: int) -> str:
    """A spine of n revolute joints, each spine link also carrying a fixed leaf."""
    parts = ['<robot name="comb"><link name="s0"/>']
    for i in range(1, n + 1):
        parts.append(
            f'<link name="s{i}"/><link name="leaf{i}"/>'
            f'<joint name="j{i}" type="revolute"><parent link="s{i - 1}"/><child link="s{i}"/>'
            '<origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>'
            '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
            f'<joint name="f{i}" type="fixed"><parent link="s{i - 1}"/><child link="leaf{i}"/>'
            "</joint>"
        )
    return "".join(parts) + "</robot>"


@pytest.mark.slow
def test_chain_extraction_is_linear_and_not_recursive():
    """A comb of 128 spine joints and 128 leaves: 256 leaves-to-root walks were quadratic;
    a chain of 1000 links recursed in descendants(). Both now take one pass."""
    import sys

    from robokin.extract.urdf_chain import tree_from_urdf_text

    tree = tree_from_urdf_text(comb_urdf(limits.MAX_MOVING_JOINTS))
    assert tree.default_tip(tree.root) == f"s{limits.MAX_MOVING_JOINTS}"
    assert len(tree.path("s0", f"s{limits.MAX_MOVING_JOINTS}")) == limits.MAX_MOVING_JOINTS
    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(200)  # far below the tree depth: recursion would fail
    try:
        chain = tree_from_urdf_text(chain_urdf(100, limits.MAX_JOINTS - 100))
        assert len(chain.descendants(chain.root)) == limits.MAX_JOINTS
        assert chain.default_tip(chain.root) == f"l{limits.MAX_JOINTS}"
    finally:
        sys.setrecursionlimit(limit)


def test_a_fifo_as_input_is_refused_without_blocking(capsys, tmp_path):
    import os

    fifo = tmp_path / "t.yaml"
    os.mkfifo(fifo)  # no writer: opening it would block forever
    code, out, err = run(capsys, "show", fifo)
    one_line_error(code, out, err)
    assert "FIFO" in err
