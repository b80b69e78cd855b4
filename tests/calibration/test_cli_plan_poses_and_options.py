"""robokin plan-poses, and calibrate's parameterization, loss and pose options, end to end."""

from __future__ import annotations

import json

import numpy as np
import pytest

from robokin.calibration.planning import read_poses
from robokin.catalog import load_table
from robokin.cli.main import main
from robokin.dh.parse import table_from_file


@pytest.mark.slow
def test_plan_poses_csv_and_json(tmp_path, capsys):
    out = tmp_path / "poses.csv"
    args = ["plan-poses", "puma560", "--poses", "25", "--candidates", "300", "--seed", "2"]
    assert main([*args, "--criterion", "D", "-o", str(out), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert set(rep) == {"poses", "criterion", "index", "index_random"}
    assert rep["poses"] == 25 and rep["criterion"] == "D"
    assert rep["index"] > rep["index_random"] > 0
    table = load_table("puma560")
    Q = read_poses(out, table.nq)
    assert Q.shape == (25, 6)
    assert np.all(Q >= table.lower_limits()) and np.all(Q <= table.upper_limits())
    assert out.read_text().splitlines()[0] == "q1,q2,q3,q4,q5,q6"


@pytest.mark.parametrize(
    "bad",
    [
        ["--poses", "0"],
        ["--poses", "10", "--candidates", "5"],
        ["--poses", "5", "--criterion", "O2"],
    ],
)
def test_plan_poses_bad_input(tmp_path, capsys, bad):
    out = tmp_path / "p.csv"
    assert main(["plan-poses", "stanford", *bad, "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("robokin: error: ") and "--" in err[0]
    assert not out.exists()


@pytest.mark.slow
def test_simulate_planned_hayati_truth_then_calibrate(tmp_path, capsys):
    poses, meas, truth = tmp_path / "p.csv", tmp_path / "m.csv", tmp_path / "t.yaml"
    out, report = tmp_path / "c.yaml", tmp_path / "r.json"
    assert (
        main(["plan-poses", "puma560", "--poses", "60", "--candidates", "400", "-o", str(poses)])
        == 0
    )
    assert (
        main(
            [
                "simulate",
                "puma560",
                "--poses",
                "60",
                "--poses-file",
                str(poses),
                "--noise",
                "2e-5",
                "--perturb-beta",
                "--seed",
                "3",
                "-o",
                str(meas),
                "--truth",
                str(truth),
            ]
        )
        == 0
    )
    assert table_from_file(truth).rows[1].beta != 0.0  # joints 2, 3 parallel: row 2 tilted
    code = main(
        [
            "calibrate",
            "puma560",
            str(meas),
            "-o",
            str(out),
            "--report",
            str(report),
            "--sigma-position",
            "2e-5",
            "--loss",
            "huber",
            "--urdf",
            str(tmp_path / "c.urdf"),
        ]
    )
    assert code == 0
    rep = json.loads(report.read_text())
    assert rep["parameterization"] == {
        "mode": "auto",
        "hayati_rows": [2],
        "parallel_pairs": rep["parameterization"]["parallel_pairs"],
    }
    assert rep["loss"] == "huber" and rep["outliers"] == []
    names = {p["name"]: p for p in rep["parameters"]}
    assert names["beta_2"]["identifiable"] and "d_2" not in names
    for p in rep["parameters"]:
        assert {"name", "nominal", "estimated", "std", "identifiable"} <= set(p)
    assert rep["pose_quality"]["gain"] > 1.0
    calibrated = table_from_file(out)
    assert calibrated.rows[1].beta == pytest.approx(table_from_file(truth).rows[1].beta, abs=1e-4)
    assert "beta" in out.read_text()


def test_calibrate_bad_plausible(tmp_path, capsys):
    meas = tmp_path / "m.csv"
    assert main(["simulate", "planar_2r", "--poses", "20", "--noise", "1e-5", "-o", str(meas)]) == 0
    out = tmp_path / "c.yaml"
    assert main(["calibrate", "planar_2r", str(meas), "-o", str(out), "--plausible", "1e-3"]) == 2
    assert "--plausible" in capsys.readouterr().err
    assert not out.exists()


def test_simulate_says_when_the_poses_file_overrides_poses(tmp_path, capsys):
    poses, meas = tmp_path / "p.csv", tmp_path / "m.csv"
    assert (
        main(["plan-poses", "planar_3r", "--poses", "6", "--candidates", "50", "-o", str(poses)])
        == 0
    )
    capsys.readouterr()
    argv = ["simulate", "planar_3r", "--noise", "1e-5", "--poses-file", str(poses), "-o", str(meas)]
    assert main(argv + ["--poses", "5"]) == 0
    err = capsys.readouterr().err
    assert "measuring its 6 configurations, not --poses 5" in err
    assert len(meas.read_text().splitlines()) == 7  # header and the file's 6 rows
    assert main(argv + ["--poses", "6"]) == 0
    assert "warning" not in capsys.readouterr().err
