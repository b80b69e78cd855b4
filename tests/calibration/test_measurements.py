"""Measurement files: round trip and clear errors."""

from __future__ import annotations

import numpy as np
import pytest

from robokin.calibration import read_measurements, simulate, write_measurements
from robokin.catalog import load_table
from robokin.errors import MeasurementError


@pytest.mark.parametrize("pose", [False, True])
def test_round_trip_is_exact(tmp_path, pose):
    meas, _ = simulate(load_table("stanford"), 5, 1e-5, seed=3, orientation=pose)
    path = tmp_path / "m.csv"
    write_measurements(path, meas)
    back = read_measurements(path, nq=6)
    assert np.array_equal(back.Q, meas.Q) and np.array_equal(back.p, meas.p)
    if pose:
        assert np.allclose(back.R, meas.R, atol=1e-15)
    else:
        assert back.R is None


GOOD = "q1,q2,x,y,z,qx,qy,qz,qw\n0.1,0.2,1,2,3,0,0,0,1\n"


@pytest.mark.parametrize(
    ("text", "where", "what"),
    [
        ("", None, "empty file"),
        ("q1,q2,x,y\n0,0,1,2\n", "line 1", "bad header"),
        ("q1,q3,x,y,z\n0,0,1,2,3\n", "line 1", "bad header"),
        ("q1,q2,q3,x,y,z\n0,0,0,1,2,3\n", "line 1", "3 joint columns"),
        ("q1,q2,x,y,z\n0,0,1,2\n", "line 2", "4 values, expected 5"),
        ("q1,q2,x,y,z\n# comment\n0,nan,1,2,3\n", "line 3, column q2", "finite"),
        ("q1,q2,x,y,z\n0,0,1,abc,3\n", "line 2, column y", "not a number"),
        (GOOD + "0,0,1,2,3,0,0,0.1,1\n", "line 3, columns qx,qy,qz,qw", "quaternion norm"),
        ("q1,q2,x,y,z\n", None, "no measurements"),
    ],
)
def test_bad_files(tmp_path, text, where, what):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(MeasurementError, match=what) as info:
        read_measurements(path, nq=2)
    assert info.value.source == str(path)
    assert info.value.where == where


def test_missing_file(tmp_path):
    with pytest.raises(MeasurementError, match="no such file"):
        read_measurements(tmp_path / "nope.csv")


def test_quaternion_within_tolerance_is_normalised(tmp_path):
    path = tmp_path / "m.csv"
    path.write_text("q1,q2,x,y,z,qx,qy,qz,qw\n0,0,1,2,3,0,0,0,1.0000005\n")
    assert np.allclose(read_measurements(path).R[0], np.eye(3), atol=1e-15)


def _shuffled_by_name(meas, rng, extra=True, sigma=None):
    """The file of ``meas`` with joint columns joint_<row> in a random order (rows 1..n)."""
    n = meas.nq
    cols = [f"joint_{k + 1}" for k in range(n)] + ["x", "y", "z"]
    values = np.hstack([meas.Q, meas.p])
    if meas.has_orientation:
        from robokin.calibration.measurements import quaternion_from_R

        cols += ["qx", "qy", "qz", "qw"]
        values = np.hstack([values, quaternion_from_R(meas.R)])
    order = rng.permutation(len(cols))
    cols, values = [cols[i] for i in order], values[:, order]
    if extra:
        cols.insert(2, "note")
        values = np.insert(values, 2, 7.0, axis=1)
    if sigma is not None:
        cols.append("sigma")
        values = np.hstack([values, np.asarray(sigma, float).reshape(-1, 1)])
    lines = [",".join(cols)] + [",".join(repr(float(v)) for v in row) for row in values]
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("pose", [False, True])
def test_joint_columns_by_name_in_any_order_sigma_and_ignored_columns(tmp_path, pose):
    # contract 5.1: joint columns by the source's joint names, any order; an
    # optional sigma column; columns the format does not name ignored with a warning
    rng = np.random.default_rng(8)
    meas, _ = simulate(load_table("stanford"), 6, 1e-5, seed=2, orientation=pose)
    sigma = rng.uniform(1e-5, 1e-4, meas.n)
    path = tmp_path / "m.csv"
    path.write_text(_shuffled_by_name(meas, rng, sigma=sigma))
    names = [f"joint_{k}" for k in range(1, 7)]
    back = read_measurements(path, nq=6, joint_names=names)
    assert np.array_equal(back.Q, meas.Q) and np.array_equal(back.p, meas.p)
    assert back.R is None if not pose else np.allclose(back.R, meas.R, atol=1e-15)
    assert np.array_equal(back.sigma, sigma)
    assert len(back.warnings) == 1 and "note" in back.warnings[0]
    # the plain format still reads without warnings or sigma
    write_measurements(path, meas)
    plain = read_measurements(path, nq=6, joint_names=names)
    assert plain.warnings == () and plain.sigma is None


@pytest.mark.parametrize(
    ("text", "what"),
    [
        ("joint_1,x,y,z\n0,1,2,3\n", "not a column for every joint"),
        ("joint_2,joint_1,x,y,z,qx,qy\n0,0,1,2,3,0,0\n", "all of qx,qy,qz,qw"),
        ("joint_2,joint_1,x,y,z,sigma\n0,0,1,2,3,0\n", "sigma must be positive"),
        ("joint_2,joint_1,x,y,z,sigma\n0,0,1,2,3,-1\n", r"positive \[m\], got -1$"),
        ("joint_2,joint_1,x,y,z,x\n0,0,1,2,3,4\n", "repeated columns"),
        ("q1,q2,m1.x,m1.y,m1.z\n0,0,1,2,3\n", "read by robokin calibrate"),
    ],
)
def test_named_columns_errors(tmp_path, text, what):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(MeasurementError, match=what) as info:
        read_measurements(path, nq=2, joint_names=["joint_1", "joint_2"])
    assert info.value.source == str(path)
    assert info.value.where is not None and info.value.where.startswith("line")
