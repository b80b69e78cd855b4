"""robokin simulate / calibrate end to end."""

from __future__ import annotations

import json

from robokin.cli.main import main
from robokin.dh.parse import table_from_file


def test_simulate_then_calibrate(tmp_path, capsys):
    meas, truth, held = tmp_path / "m.csv", tmp_path / "t.yaml", tmp_path / "h.csv"
    assert (
        main(
            [
                "simulate",
                "stanford",
                "--poses",
                "80",
                "--noise",
                "1e-5",
                "--seed",
                "4",
                "-o",
                str(meas),
                "--truth",
                str(truth),
                "--pose",
            ]
        )
        == 0
    )
    # held-out data of the same truth: simulate the truth itself, unperturbed
    assert (
        main(
            [
                "simulate",
                str(truth),
                "--perturb",
                "0",
                "--poses",
                "40",
                "--noise",
                "1e-5",
                "--seed",
                "5",
                "-o",
                str(held),
            ]
        )
        == 0
    )
    out, report, urdf = tmp_path / "c.yaml", tmp_path / "r.json", tmp_path / "c.urdf"
    assert (
        main(
            [
                "calibrate",
                "stanford",
                str(meas),
                "-o",
                str(out),
                "--identify",
                "dh,tool",
                "--urdf",
                str(urdf),
                "--validate",
                str(held),
                "--report",
                str(report),
                "--sigma-position",
                "1e-5",
                "--sigma-orientation",
                "1e-5",
            ]
        )
        == 0
    )
    table = table_from_file(out)
    assert table.name == "stanford" and table.convention == "dh" and table.n_rows == 6
    rep = json.loads(report.read_text())
    assert rep["converged"] and rep["measurement_kind"] == "pose"
    v = rep["residuals"]["validate"]
    assert v["after"]["position_rms"] < v["before"]["position_rms"] / 50
    assert 0.5e-5 < rep["noise_sigma"]["position"] < 2e-5
    assert '<robot name="stanford"' in urdf.read_text()
    assert "converged" in capsys.readouterr().out


def test_bad_measurements_exit_2_without_output(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("q1,q2,q3,q4,q5,q6,x,y,z\n0,0,0.5,0,0,0,1,2\n")
    out = tmp_path / "c.yaml"
    assert main(["calibrate", "stanford", str(bad), "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"robokin: error: {bad}: line 2: 8 values, expected 9 (q1,q2,q3,q4,q5,q6,x,y,z)"]
    assert not out.exists() and list(tmp_path.iterdir()) == [bad]


def test_closed_chain_and_bad_options(tmp_path, capsys):
    out = tmp_path / "m.csv"
    assert main(["simulate", "parallelogram", "--poses", "5", "--noise", "0", "-o", str(out)]) == 2
    assert main(["simulate", "stanford", "--poses", "5", "--noise", "-1", "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and "closed chains" in err[0] and "--noise" in err[1]
    assert not out.exists()
