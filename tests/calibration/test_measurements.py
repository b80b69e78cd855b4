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
