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


def _renamed(text: str, rng, note=True, sigma=None) -> str:
    """A q1..qn,x,y,z file with joint_<k> columns in a random order, an extra column, sigma."""
    lines = text.strip().splitlines()
    cols = [
        f"joint_{c[1:]}" if c[:1] == "q" and c[1:].isdigit() else c for c in lines[0].split(",")
    ]
    rows = [line.split(",") for line in lines[1:]]
    order = list(rng.permutation(len(cols)))
    cols, rows = [cols[i] for i in order], [[r[i] for i in order] for r in rows]
    if note:
        cols, rows = cols + ["note"], [r + ["7"] for r in rows]
    if sigma is not None:
        cols, rows = (
            cols + ["sigma"],
            [r + [repr(float(s))] for r, s in zip(rows, sigma, strict=True)],
        )
    return "\n".join(",".join(r) for r in [cols, *rows]) + "\n"


def test_table_source_reads_joint_names_any_order_and_ignores_other_columns(tmp_path, capsys):
    # contract 5.1 for a table source: joint columns by the joints' names
    # (joint_<row>), any order; unknown columns ignored with one warning; a
    # sigma column of one value is the position sigma. The fit equals the one
    # from the plain file with that sigma given as --sigma-position.
    import numpy as np

    rng = np.random.default_rng(3)
    plain = tmp_path / "m.csv"
    argv = ["simulate", "anthropomorphic_3r", "--poses", "30", "--noise", "2e-5", "--seed", "2"]
    assert main(argv + ["-o", str(plain)]) == 0
    named = tmp_path / "named.csv"
    named.write_text(_renamed(plain.read_text(), rng, sigma=[2e-5] * 30))
    capsys.readouterr()
    outs = {}
    for name, path, extra in [("plain", plain, ["--sigma-position", "2e-5"]), ("named", named, [])]:
        rep = tmp_path / f"{name}.json"
        cmd = ["calibrate", "anthropomorphic_3r", str(path), "-o", str(tmp_path / f"{name}.yaml")]
        assert main(cmd + ["--report", str(rep), *extra]) == 0
        outs[name] = (json.loads(rep.read_text()), capsys.readouterr().err)
    assert "ignored" not in outs["plain"][1]
    warning = [line for line in outs["named"][1].splitlines() if "ignored" in line]
    assert (
        len(warning) == 1 and warning[0].startswith("robokin: warning: ") and "note" in warning[0]
    )
    for a, b in zip(outs["plain"][0]["parameters"], outs["named"][0]["parameters"], strict=True):
        assert a["name"] == b["name"] and a["estimated"] == b["estimated"]
    assert outs["named"][0]["weights"]["position"] == 2e-5


def test_table_source_refuses_a_varying_sigma_column(tmp_path, capsys):
    import numpy as np

    rng = np.random.default_rng(4)
    plain = tmp_path / "m.csv"
    argv = ["simulate", "anthropomorphic_3r", "--poses", "10", "--noise", "2e-5", "-o", str(plain)]
    assert main(argv) == 0
    named = tmp_path / "named.csv"
    named.write_text(
        _renamed(plain.read_text(), rng, note=False, sigma=rng.uniform(1e-5, 1e-4, 10))
    )
    out = tmp_path / "c.yaml"
    capsys.readouterr()
    assert main(["calibrate", "anthropomorphic_3r", str(named), "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"robokin: error: {named}: column sigma: ")
    assert not out.exists()


def test_urdf_source_refuses_the_table_fit_options(tmp_path, capsys):
    # a URDF chain fit has no robust loss, Hayati rows, plausible test or
    # criterion: asking for one is an error, never silently an l2 fit
    from robokin.description.urdf import urdf_from_table
    from robokin.sources import table_from_source

    urdf = tmp_path / "arm.urdf"
    urdf.write_text(urdf_from_table(table_from_source("anthropomorphic_3r")))
    meas = tmp_path / "m.csv"
    argv = ["simulate", "anthropomorphic_3r", "--poses", "20", "--noise", "2e-5", "-o", str(meas)]
    assert main(argv) == 0
    out = tmp_path / "c.urdf"
    for option in (
        ["--loss", "huber"],
        ["--parameterization", "hayati"],
        ["--plausible", "1e-3,2e-3"],
    ):
        capsys.readouterr()
        assert main(["calibrate", str(urdf), str(meas), "-o", str(out), *option]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith(f"robokin: error: {urdf}: {option[0]}: ")
        assert not out.exists()
    assert main(["calibrate", str(urdf), str(meas), "-o", str(out), "--loss", "l2"]) == 0
