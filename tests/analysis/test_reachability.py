"""Reachability maps: the index against closed-form IK written here; map file and CLI."""

import json

import numpy as np
import pytest
from parallelogram_reference import reachable as parallelogram_reaches

import robokin
from robokin.analysis.orientations import (
    planar_orientations,
    rotations,
    spatial_orientations,
    super_fibonacci,
)
from robokin.analysis.reachability import ReachabilityError, ReachabilityMap, reachability
from robokin.cli.main import main
from robokin.dh.parse import table_from_dict
from robokin.robot import Robot

PI = np.pi
A = (0.5, 0.4, 0.2)
LIMITS = ((-PI, PI), (-2.0, 2.0), (-1.5, 1.5))


def _planar_3r_limited():
    rows = [
        {"alpha": 0, "a": a, "d": 0, "theta": 0, "limits": list(lim)}
        for a, lim in zip(A, LIMITS, strict=True)
    ]
    return Robot.from_table(table_from_dict({"name": "p3r", "convention": "dh", "links": rows}))


def _planar_3r_count(p, phis):
    """Orientations phi (about z) with which tool0 reaches p inside LIMITS (closed form here)."""
    a1, a2, a3 = A
    count = 0
    for phi in phis:
        wx, wy = p[0] - a3 * np.cos(phi), p[1] - a3 * np.sin(phi)
        c2 = (wx * wx + wy * wy - a1 * a1 - a2 * a2) / (2 * a1 * a2)
        hit = False
        if abs(c2) <= 1:
            for sign in (1, -1):
                q2 = sign * np.arccos(c2)
                q1 = np.arctan2(wy, wx) - np.arctan2(a2 * np.sin(q2), a1 + a2 * np.cos(q2))
                q = np.array([q1, q2, phi - q1 - q2])
                lo = np.array([lim[0] for lim in LIMITS])
                hi = np.array([lim[1] for lim in LIMITS])
                q = lo + np.mod(q - lo, 2 * PI)
                hit |= bool(np.all(q <= hi))
        count += hit
    return count


def test_orientation_sets_are_unit_deterministic_and_spread():
    q = spatial_orientations(50, seed=0)
    assert q.shape == (50, 4) and np.allclose(np.linalg.norm(q, axis=1), 1)
    assert np.array_equal(q, spatial_orientations(50, seed=0))
    assert not np.allclose(q, spatial_orientations(50, seed=1))
    # well spread: the closest pair is far apart, and every random rotation has a near one
    R = rotations(super_fibonacci(200))
    ang = lambda Ra, Rb: np.arccos(  # noqa: E731
        np.clip((np.einsum("aji,bjk->abik", Ra, Rb).trace(axis1=2, axis2=3) - 1) / 2, -1, 1)
    )
    D = ang(R, R) + 10 * np.eye(200)
    assert D.min() > 0.25  # rad; a random set of 200 has pairs < 0.1
    rng = np.random.default_rng(0)
    g = rng.normal(size=(500, 4))
    Rr = rotations(g / np.linalg.norm(g, axis=1, keepdims=True))
    assert ang(Rr, R).min(axis=1).max() < 0.75
    P = planar_orientations(8, np.eye(3))
    phi = np.sort(np.arctan2(rotations(P)[:, 1, 0], rotations(P)[:, 0, 0]))
    assert np.allclose(np.diff(phi), 2 * PI / 8)
    assert np.allclose(rotations(P)[:, 2], [0, 0, 1])  # rotations about z only


def _have_ik() -> bool:
    try:
        import robokin.ik.analytic  # noqa: F401
    except ImportError:
        return False
    return True


needs_ik = pytest.mark.skipif(not _have_ik(), reason="needs the closed-form IK (robokin.ik)")


@needs_ik
@pytest.mark.slow
def test_planar_3r_index_equals_exact_fraction():
    robot = _planar_3r_limited()
    m = reachability(robot, voxel=0.04, orientations=24, seed=3)
    assert m.planar and m.index.shape[2] == 1 and m.meta["solver"] == "analytic"
    assert m.origin[2] == pytest.approx(-0.02)  # one voxel thick, centred on z = 0
    R = rotations(m.orientations)
    phis = np.arctan2(R[:, 1, 0], R[:, 0, 0])
    rng = np.random.default_rng(0)
    flat = m.index.reshape(-1)
    partial = np.flatnonzero((flat > 0) & (flat < 1))
    others = rng.choice(flat.size, 150, replace=False)
    picks = np.concatenate([rng.choice(partial, 150, replace=False), others])
    assert len(partial) > 100
    for v in picks:
        ijk = np.array(np.unravel_index(v, m.index.shape))
        p = m.origin + (ijk + 0.5) * m.voxel
        assert round(flat[v] * 24) == _planar_3r_count(p, phis), p
    d = m.to_dict()
    assert d["reachable_voxels"] == int((m.index > 0).sum()) and d["engine"] == "local"


@needs_ik
@pytest.mark.slow
def test_map_file_round_trip_and_cli(tmp_path, capsys):
    out = tmp_path / "map.npz"
    plot = tmp_path / "map.png"
    code = main(
        [
            "reachability",
            "planar_3r",
            "--voxel",
            "0.1",
            "--orientations",
            "8",
            "--workers",
            "1",
            "-o",
            str(out),
            "--plot",
            str(plot),
            "--json",
        ]
    )
    assert code == 0
    d = json.loads(capsys.readouterr().out)
    for key in (
        "voxel",
        "orientations",
        "voxels",
        "reachable_voxels",
        "mean_index",
        "volume_reachable",
        "volume_dexterous",
        "engine",
    ):
        assert key in d
    assert d["engine"] == "local" and d["orientations"] == 8 and d["voxel"] == 0.1
    with np.load(out) as z:
        assert set(z.files) >= {"index", "origin", "voxel", "orientations"}
        assert z["orientations"].shape == (8, 4) and z["index"].ndim == 3
        assert int((z["index"] > 0).sum()) == d["reachable_voxels"]
    m = ReachabilityMap.load(out)
    assert m.voxel == 0.1 and m.planar
    assert plot.stat().st_size > 1000


def test_bad_input_is_one_line_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "map.npz"
    bad = (["--voxel", "0"], ["--voxel", "-1"], ["--orientations", "0"], ["--workers", "0"])
    for argv in bad:
        code = main(["reachability", "planar_3r", *argv, "-o", str(out)])
        err = capsys.readouterr().err
        assert code == 2 and err.startswith("robokin: error: ") and err.count("\n") == 1
        assert not out.exists()
    code = main(["reachability", "planar_3r", "--dask", "tcp://127.0.0.1:9", "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and "--dask" in err and err.count("\n") == 1 and not out.exists()
    with pytest.raises(ReachabilityError):
        reachability(robokin.load("planar_2r"), voxel=float("nan"))


def test_orientation_count_is_bounded_in_the_library_too():
    from robokin.limits import MAX_ORIENTATIONS

    robot = robokin.load("planar_2r")
    with pytest.raises(ReachabilityError, match="orientations"):
        reachability(robot, voxel=0.5, orientations=MAX_ORIENTATIONS + 1)


@pytest.mark.slow
def test_closed_chain_map_equals_its_closed_form_and_skips_the_far_voxels():
    """The parallelogram (numerical IK through the loop closure) against its 2R closed form."""
    m = reachability(robokin.load("parallelogram"), voxel=0.1, seed=0)
    assert m.planar and m.meta["solver"] == "numerical" and m.meta["task"] == "planar"
    for ijk in np.ndindex(m.index.shape):
        p = m.origin + (np.array(ijk) + 0.5) * m.voxel
        assert m.index[ijk] == float(parallelogram_reaches(p)), p
    reached = int((m.index > 0).sum())
    asked = m.meta["candidates"] - m.meta["bound_skipped"]
    assert reached == 43 and m.meta["bound_skipped"] > 40  # most unreachable: no IK at all
    # a closed chain's target costs a chunk of its own (progress after each one)
    assert m.meta["chunks"] == asked and asked - reached <= 5
    assert m.meta["ik_queries"] == reached + 4 * (asked - reached)


def test_a_foreign_urdf_gets_the_closed_form_oracle():
    """UR10 from example-robot-data (no table): analytic; FK poses inside the limits are reached."""
    from robokin.analysis.ik_oracle import IKOracle, revolute_mask

    robot = robokin.load("ur10")
    assert robot.table is None
    oracle = IKOracle(robot, "pose")
    assert oracle.kind == "analytic"
    assert revolute_mask(robot).all()
    rng = np.random.default_rng(5)
    Q = rng.uniform(robot.lower, robot.upper, (40, robot.nq))
    assert oracle.reachable(robot.fk_batch(Q)).all()
    far = robot.fk_batch(Q[:5])
    far[:, :3, 3] += 10.0  # 10 m away: out of reach
    assert not oracle.reachable(far).any()
