"""robokin accuracy: ISO 9283 AP/RP against the standard's formulas written out here."""

from __future__ import annotations

import json
import math

import numpy as np

from robokin.analysis.iso9283 import iso_cube_poses
from robokin.cli.main import main


def _reference(rows, cmd):
    """AP_P and RP_l by the ISO 9283 formulas, in plain loops."""
    n = len(rows)
    xm = sum(r[0] for r in rows) / n
    ym = sum(r[1] for r in rows) / n
    zm = sum(r[2] for r in rows) / n
    ap = math.sqrt((xm - cmd[0]) ** 2 + (ym - cmd[1]) ** 2 + (zm - cmd[2]) ** 2)
    ls = [math.sqrt((r[0] - xm) ** 2 + (r[1] - ym) ** 2 + (r[2] - zm) ** 2) for r in rows]
    lm = sum(ls) / n
    s_l = math.sqrt(sum((v - lm) ** 2 for v in ls) / (n - 1))
    am = sum(r[3] for r in rows) / n
    s_a = math.sqrt(sum((r[3] - am) ** 2 for r in rows) / (n - 1))
    return ap, lm + 3 * s_l, am - cmd[3], 3 * s_a


def test_accuracy_command_matches_the_iso_formulas(tmp_path, capsys):
    rng = np.random.default_rng(11)
    plan = tmp_path / "plan.csv"
    argv = ["accuracy", "--plan", "--center", "0.5,0,0.4", "--side", "0.3", "-o", str(plan)]
    assert main(argv) == 0
    P = np.loadtxt(plan, delimiter=",", skiprows=1)[:, 1:]
    np.testing.assert_allclose(P, iso_cube_poses([0.5, 0, 0.4], 0.3))
    assert np.allclose(P[0], [0.5, 0, 0.4]) and np.allclose(P[1], [0.38, -0.12, 0.28])
    lines = ["pose,x,y,z,a,b,c,cx,cy,cz,ca,cb,cc"]
    data = {}
    for k, p in enumerate(P, 1):
        bias = rng.normal(0, 1e-3, 3)
        cmd = list(p) + [0.1, 0.0, -0.2]
        rows = []
        for _ in range(30):
            x = p + bias + rng.normal(0, 2e-4, 3)
            o = np.array(cmd[3:]) + 1e-3 + rng.normal(0, 5e-4, 3)
            rows.append(list(x) + list(o))
            lines.append(",".join(repr(float(v)) for v in [k, *x, *o, *cmd]))
        data[str(k)] = (rows, cmd)
    meas = tmp_path / "rep.csv"
    meas.write_text("\n".join(lines) + "\n")
    capsys.readouterr()
    assert main(["accuracy", str(meas), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)["poses"]
    assert sorted(out) == ["1", "2", "3", "4", "5"]
    for key, (rows, cmd) in data.items():
        ap, rp, ap_a, rp_a = _reference(rows, cmd)
        assert math.isclose(out[key]["AP_P"], ap, rel_tol=1e-12)
        assert math.isclose(out[key]["RP_l"], rp, rel_tol=1e-12)
        assert math.isclose(out[key]["AP_a"], ap_a, rel_tol=1e-9)
        assert math.isclose(out[key]["RP_a"], rp_a, rel_tol=1e-9)
    assert main(["accuracy", str(meas)]) == 0
    assert "accuracy AP" in capsys.readouterr().out


def test_accuracy_bad_input_is_one_line(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("pose,x,y,z\n1,0,0,0\n")
    assert main(["accuracy", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "missing column(s) cx,cy,cz" in err[0]
    assert main(["accuracy", "--plan", "--center", "1,2", "--side", "1", "-o", "x.csv"]) == 2


def test_predicted_rp_matches_pinocchio_samples(capsys):
    """RP from joint noise: the command's Monte Carlo against Pinocchio FK samples."""
    import robokin
    from robokin.analysis.iso9283 import pose_accuracy

    q = [0.3, -0.5, 0.4, 0.2, 0.6, -0.1]
    argv = ["accuracy", "--predict", "puma560", "--q", ",".join(map(str, q))]
    assert main(argv + ["--sigma-q", "1e-3", "--samples", "4000", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    robot = robokin.load("puma560")
    rng = np.random.default_rng(12)
    P = np.array([robot.fk(np.array(q) + rng.normal(0, 1e-3, 6))[:3, 3] for _ in range(4000)])
    ref = pose_accuracy(P, robot.fk(np.array(q))[:3, 3])["RP_l"]
    assert abs(out["RP_l"] - ref) < 0.05 * ref
    assert out["AP_P"] > 0


def test_the_plan_is_written_and_said_once(tmp_path, capsys):
    out = tmp_path / "positions.csv"
    assert (
        main(["accuracy", "--plan", "--center", "0.5,0,0.4", "--side", "0.2", "-o", str(out)]) == 0
    )
    captured = capsys.readouterr()
    assert captured.out == ""
    assert [line for line in captured.err.splitlines() if line.startswith("wrote")] == [
        f"wrote {out} (the five ISO 9283 test positions, metres)"
    ]
    assert len(out.read_text().strip().splitlines()) == 1 + 5  # header and the five positions
