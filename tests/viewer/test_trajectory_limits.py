"""``view --trajectory``: rows outside the limits are said, rows of the wrong width refused."""

from __future__ import annotations

from robokin.cli.main import main


def test_rows_outside_the_limits_get_one_warning(tmp_path, capsys):
    traj = tmp_path / "q.csv"
    traj.write_text("q1,q2\n1e6,0\n0.1,0.2\n")
    code = main(
        ["view", "planar_2r", "--trajectory", str(traj), "--html", str(tmp_path / "p.html")]
    )
    err = capsys.readouterr().err
    assert code == 0
    warnings = [line for line in err.splitlines() if "outside the joint limits" in line]
    assert len(warnings) == 1 and "1 of 2 configurations" in warnings[0], err


def test_rows_of_the_wrong_width_are_refused_naming_the_file(tmp_path, capsys):
    traj = tmp_path / "q.csv"
    traj.write_text("q1,q2,q3\n1,0,0\n")
    page = tmp_path / "p.html"
    code = main(["view", "planar_2r", "--trajectory", str(traj), "--html", str(page)])
    err = capsys.readouterr().err
    assert code == 2 and not page.exists()
    assert err.startswith(f"robokin: error: {traj}: ") and len(err.strip().splitlines()) == 1, err
