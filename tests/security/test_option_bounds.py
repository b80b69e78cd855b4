"""Options and model values out of range: exit 2 with one line naming them, or work.

Each case used to print numpy RuntimeWarnings and end in an internal error, or
to write files robokin itself refuses with exit 0.
"""

from __future__ import annotations

import json
import re
import time

import numpy as np
import pytest
from cli_helpers import one_line_error, run

from robokin import limits
from robokin.dh.parse import dict_from_table, table_from_dict, yaml_from_table
from robokin.robot import Robot
from robokin.sources import table_from_source


@pytest.mark.parametrize("voxel", ["1e300", "1e-300", "nan", "-1"])
def test_voxel_out_of_range_is_one_line(capsys, voxel):
    code, out, err = run(capsys, "reachability", "planar_2r", "--voxel", voxel)
    one_line_error(code, out, err)
    assert "--voxel" in err and "internal error" not in err


def prismatic_urdf(tmp_path, bound: str):
    urdf = Robot.load("planar_2r").urdf
    joint = re.search(r'<joint name="joint_1" type="revolute">.*?</joint>', urdf, re.S).group(0)
    changed = joint.replace("revolute", "prismatic")
    changed = re.sub(r'lower="[^"]*"', f'lower="-{bound}"', changed)
    changed = re.sub(r'upper="[^"]*"', f'upper="{bound}"', changed)
    path = tmp_path / "prismatic.urdf"
    path.write_text(urdf.replace(joint, changed))
    return path


def test_workspace_on_1e308_prismatic_limits_is_one_line(capsys, tmp_path):
    path = prismatic_urdf(tmp_path, "1e308")
    code, out, err = run(capsys, "workspace", path, "--samples", "1000", "--json")
    one_line_error(code, out, err)
    assert "joint 'joint_1'" in err and "limit lower" in err


def test_workspace_at_the_largest_prismatic_limit_works(capsys, tmp_path):
    path = prismatic_urdf(tmp_path, f"{limits.MAX_JOINT_LIMIT:g}")
    code, out, err = run(capsys, "workspace", path, "--samples", "1000", "--json")
    # a 2e12 m by 0.6 m strip is too thin for 1000 samples: a warning says so, no error
    assert code == 0 and "error" not in err and json.loads(out)["estimator"]["converged"] is False


@pytest.mark.parametrize(
    "options",
    [
        ["--noise", "1e308"],
        ["--noise", "1e-4", "--perturb", "1e308"],
        ["--noise", "1e-4", "--noise-angle", "1e308", "--pose"],
    ],
)
def test_simulate_refuses_sigmas_whose_output_robokin_refuses(capsys, tmp_path, options):
    meas, truth = tmp_path / "m.csv", tmp_path / "t.yaml"
    argv = ["simulate", "stanford", "--poses", "20", "-o", meas, "--truth", truth, *options]
    code, out, err = run(capsys, *argv)
    one_line_error(code, out, err)
    assert [o for o in options if o.startswith("--") and o != "--pose"][-1] in err
    assert not meas.exists() and not truth.exists()


def test_simulate_reads_its_output_back_before_writing(capsys, tmp_path, monkeypatch):
    import robokin.calibration as calibration

    real = calibration.simulate

    def broken(*args, **kwargs):  # an injected fault: a NaN slips into the measurements
        meas, truth = real(*args, **kwargs)
        meas.p[3, 1] = np.nan
        return meas, truth

    monkeypatch.setattr(calibration, "simulate", broken)
    meas = tmp_path / "m.csv"
    code, out, err = run(
        capsys, "simulate", "stanford", "--poses", "20", "--noise", "1e-4", "-o", meas
    )
    one_line_error(code, out, err)
    assert "would not be readable" in err and not meas.exists()


def test_plan_poses_work_limit_counts_rows_and_parameters(capsys, tmp_path):
    out_csv = tmp_path / "p.csv"
    argv = ["plan-poses", "stanford", "--poses", "10", "--candidates", "100000", "--pose"]
    start = time.monotonic()
    code, out, err = run(capsys, *argv, "--identify", "dh,base,tool", "-o", out_csv)
    one_line_error(code, out, err)
    assert "--candidates" in err and "(rows x parameters)^2" in err
    assert time.monotonic() - start < 10 and not out_csv.exists()
    code, out, err = run(
        capsys, "plan-poses", "stanford", "--poses", "8", "--candidates", "100", "-o", out_csv
    )
    assert code == 0 and out_csv.exists(), err


def test_fk_columns_stay_apart_at_1000_m(capsys, tmp_path):
    data = dict_from_table(table_from_source("planar_2r"))
    data["links"][0]["a"] = 1000.0
    data["links"][1]["a"] = 500.0
    path = tmp_path / "long.yaml"
    path.write_text(yaml_from_table(table_from_dict(data)))
    code, out, err = run(capsys, "fk", path, "--q", "0,0")
    assert code == 0, err
    rows = out.split("T =\n")[1].splitlines()[:4]
    matrix = np.array([[float(v) for v in row.split()] for row in rows])
    T = Robot.load(str(path)).fk(np.zeros(2))
    assert np.allclose(matrix, T, atol=1e-6) and T[0, 3] > 1000


def test_a_robot_name_with_a_newline_is_refused_at_load(capsys, tmp_path):
    urdf = Robot.load("planar_2r").urdf
    path = tmp_path / "nl.urdf"
    path.write_text(re.sub(r'<robot name="[^"]*"', '<robot name="a&#10;robokin: fake"', urdf))
    code, out, err = run(capsys, "fk", path, "--q", "0,0")
    one_line_error(code, out, err)
    assert "control character" in err
