"""Closed-form IK: singular targets, unreachable targets, detection, the batch form."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from conftest import reference_frames
from ik_reference import brute_force, fk_many, random_table, residual

import robokin
from robokin.catalog import load_table
from robokin.dh.table import DHRow, DHTable
from robokin.ik.analytic import solver_for


def assert_solutions(table, s, Tt, sols):
    robot = robokin.load(table)
    assert sols
    for q in sols:
        assert np.all(np.isfinite(q))
        assert np.all(q >= table.lower_limits()) and np.all(q <= table.upper_limits())
        assert np.abs(residual(table, s.task, robot.fk(q)[None], Tt)).max() < 1e-9


def on_continuum(a, b, free) -> bool:
    """Whether b is on a's continuum: equal but for joints ``free`` (their sum or difference)."""
    rest = [k for k in range(len(a)) if k not in free]
    if np.abs(np.mod(a[rest] - b[rest] + np.pi, 2 * np.pi) - np.pi).max() > 1e-5:
        return False
    i, j = free
    for sign in (1, -1):
        d = (a[i] + sign * a[j]) - (b[i] + sign * b[j])
        if abs(np.mod(d + np.pi, 2 * np.pi) - np.pi) < 1e-5:
            return True
    return False


@pytest.mark.parametrize("name", ["anthropomorphic_6r", "puma560", "stanford"])
@pytest.mark.slow
def test_aligned_wrist_gives_one_representative_per_branch(name, rng):
    table = load_table(name)
    s = solver_for(table)
    lo, hi = table.lower_limits(), table.upper_limits()
    for _ in range(3):
        q = rng.uniform(lo, hi) * 0.8
        q[4] = 0.0
        Tt = fk_many(table, q)[0]
        sols = s.solve(Tt)
        assert_solutions(table, s, Tt, sols)
        aligned = [a for a in sols if abs(np.sin(a[4])) < 1e-9]
        assert aligned  # the target's own arm branch
        # one representative per branch (up to the 2 pi copies of wide joints)
        reps = {tuple(np.round(np.mod(a + np.pi, 2 * np.pi) - np.pi, 6)) for a in aligned}
        assert len({r[:3] for r in reps}) == len(reps)
        # every brute-force solution lies on the continuum of one representative
        for b in brute_force(table, s.task, Tt, rng, starts=100):
            if abs(np.mod(b[4] + np.pi, 2 * np.pi) - np.pi) < 1e-6:
                assert any(on_continuum(a, b, (3, 5)) for a in sols), (b, sols)


def test_stretched_elbow_is_a_double_root(rng):
    table = load_table("anthropomorphic_3r")
    s = solver_for(table)
    for q3 in (0.0, np.pi):
        q = np.array([rng.uniform(-3, 3), rng.uniform(-3, 3), q3])
        q[2] = np.clip(q[2], -np.pi, np.pi)
        Tt = fk_many(table, q)[0]
        sols = s.solve(Tt)
        assert_solutions(table, s, Tt, sols)
        assert len(sols) == 2  # shoulder left / right, elbow branches merged


@pytest.mark.slow
def test_ur_wrist_singularity_and_stretched_elbow(rng):
    table = load_table("ur5")
    s = solver_for(table)
    for k in (4, 2):
        q = rng.uniform(-2.5, 2.5, 6)
        q[k] = 0.0
        Tt = fk_many(table, q)[0]
        assert_solutions(table, s, Tt, s.solve(Tt))


@pytest.mark.slow
def test_wrist_centre_on_the_axis_of_joint_1(rng):
    table = load_table("anthropomorphic_6r")
    s = solver_for(table)
    hits = 0
    for q3 in (np.pi / 2, -np.pi / 2):
        q = np.array([0.3, np.pi / 2, q3, 0.4, 0.7, -0.2])
        centre = reference_frames(table, q)["link_4"][:3, 3]
        if np.hypot(*centre[:2]) > 1e-12:
            continue
        hits += 1
        Tt = fk_many(table, q)[0]
        sols = s.solve(Tt)
        assert_solutions(table, s, Tt, sols)
    assert hits


def test_planar_target_at_the_origin_of_equal_links(rng):
    table = random_table(rng, "planar_2r")
    rows = list(table.rows)
    rows[1] = replace(rows[1], a=rows[0].a, d=rows[1].d)
    table = table.with_rows(rows)
    s = solver_for(table)
    q = np.array([0.4, np.pi if rows[0].a * rows[1].a > 0 else 0.0])
    Tt = fk_many(table, q)[0]
    sols = s.solve(Tt)
    assert_solutions(table, s, Tt, sols)


def test_planar_task_ignores_the_other_coordinates(rng):
    table = load_table("planar_2r")
    s = solver_for(table)
    q = np.array([0.5, -1.0])
    Tt = fk_many(table, q)[0]
    Tt[2, 3] += 0.3
    Tt[:3, :3] = np.array([[0, 0, 1], [0, 1, 0], [-1, 0, 0.0]])
    assert_solutions(table, s, Tt, s.solve(Tt))


@pytest.mark.parametrize(
    ("name", "xyz"),
    [
        ("anthropomorphic_3r", (2.0, 0.0, 0.0)),
        ("anthropomorphic_3r", (0.01, 0.0, 0.02)),  # inside the hole |a2 - a3| = 0.05
        ("planar_2r", (1.0, 0.2, 0.0)),
        ("planar_2r", (0.1, 0.0, 0.0)),
        ("spherical", (0.1, 0.1, 0.0)),  # closer than d3 >= 0.3 allows
        ("stanford", (0.0, 3.0, 0.0)),
        ("anthropomorphic_6r", (1.5, 0.0, 0.2)),
        ("puma560", (0.0, 0.0, 3.0)),
        ("ur5", (2.0, 0.0, 0.0)),
    ],
)
def test_unreachable_targets_give_no_solution(name, xyz):
    table = load_table(name)
    s = solver_for(table)
    Tt = np.eye(4)
    Tt[:3, 3] = xyz
    assert s.solve(Tt) == []
    Q, ok = s.solve_batch(np.stack([Tt, Tt]))
    assert not ok.any() and np.all(np.isfinite(Q))


def test_unreachable_tool_angle_at_full_reach():
    table = load_table("planar_3r")
    s = solver_for(table)
    Tt = np.eye(4)
    Tt[0, 3] = 1.1  # a1 + a2 + a3: only with the tool along x
    Tt[:2, :2] = [[0, -1], [1, 0]]
    assert s.solve(Tt) == []


def _row(alpha, a, d, joint="revolute", parent=0):
    lim = (0.0, 0.5) if joint == "prismatic" else (-np.pi, np.pi)
    return DHRow(
        alpha=alpha, a=a, d=d, theta=0.0, joint=joint, lower=lim[0], upper=lim[1], parent=parent
    )


def _table(rows):
    return DHTable(
        name="t", convention="dh", rows=tuple(replace(r, parent=i) for i, r in enumerate(rows))
    )


@pytest.mark.parametrize(
    "table",
    [
        load_table("panda"),
        load_table("parallelogram"),
        _table([_row(np.pi / 2, 0.3, 0.1), _row(0.0, 0.4, 0.0)]),  # 2 joints, axes not parallel
        _table([_row(0.0, 0.0, 0.0, "prismatic"), _row(np.pi / 2, 0.3, 0.0), _row(0, 0.2, 0)]),
        _table([_row(0.3, 0.2, 0.1) for _ in range(4)]),
        _table([_row(np.pi / 2, 0.0, 0.0) for _ in range(5)] + [_row(0, 0, 0.1, "prismatic")]),
    ],
    ids=["panda", "parallelogram", "2r_skew", "prr", "4r", "5r1p"],
)
def test_no_solver_for_other_structures(table):
    assert solver_for(table) is None


def test_detection_ignores_the_name(rng):
    table = replace(random_table(rng, "ur_parallel"), name="panda")
    assert solver_for(table).structure == "ur_parallel"
    assert solver_for(replace(load_table("panda"), name="ur5")) is None


@pytest.mark.parametrize(
    "name",
    [
        "planar_2r",
        "planar_3r",
        "spherical",
        "anthropomorphic_3r",
        "spherical_wrist",
        "stanford",
        "anthropomorphic_6r",
        "puma560",
        "ur5",
    ],
)
@pytest.mark.slow
def test_batch_equals_solve_per_target(name, rng):
    table = load_table(name)
    s = solver_for(table)
    Q = rng.uniform(table.lower_limits(), table.upper_limits(), (40, table.nq))
    Ts = fk_many(table, Q)
    far = s.task != "wx,wy,wz"  # an orientation-only target is reachable anywhere
    Ts[::7, :3, 3] += 5.0  # some unreachable targets
    QB, ok = s.solve_batch(Ts)
    assert QB.shape == (40, s.branches, table.nq) and ok.shape == (40, s.branches)
    for i in range(40):
        single = s.solve(Ts[i])
        copies = [c for q in QB[i][ok[i]] for c in s.copies(q)]
        assert len(single) == len(copies)
        assert all(np.array_equal(a, b) for a, b in zip(single, copies, strict=True))
        assert (far and i % 7 == 0) == (not ok[i].any())


def test_bad_targets_raise_a_robokin_error():
    s = solver_for(load_table("puma560"))
    with pytest.raises(robokin.RobokinError, match="shape"):
        s.solve(np.eye(3))
    with pytest.raises(robokin.RobokinError, match="shape"):
        s.solve_batch(np.eye(4))
    T = np.eye(4)
    T[0, 3] = np.nan
    with pytest.raises(robokin.RobokinError, match="NaN"):
        s.solve(T)


def test_large_batches_are_chunked_like_small_ones(rng):
    from robokin.ik.analytic.base import CHUNK

    table = load_table("planar_3r")
    s = solver_for(table)
    Q = rng.uniform(-np.pi, np.pi, (2 * CHUNK + 5, 3))
    Ts = fk_many(table, Q)
    QB, ok = s.solve_batch(Ts)
    for i in range(0, len(Ts), 997):
        Qi, oki = s.solve_batch(Ts[i : i + 1])
        assert np.array_equal(QB[i], Qi[0]) and np.array_equal(ok[i], oki[0])
    assert ok.any(axis=1).all()


def test_aligned_wrist_representative_respects_coupled_limits():
    table = load_table("anthropomorphic_6r")
    rows = list(table.rows)
    rows[5] = replace(rows[5], lower=-0.3, upper=0.3)  # q6 tight, q4 free in [-pi, pi]
    table = table.with_rows(rows)
    s = solver_for(table)
    q = np.array([0.3, 0.8, -0.6, 1.0, 0.0, 0.2])
    Tt = fk_many(table, q)[0]
    sols = s.solve(Tt)
    assert_solutions(table, s, Tt, sols)
    mine = [a for a in sols if np.abs(a[:3] - q[:3]).max() < 1e-9 and abs(a[4]) < 1e-9]
    assert len(mine) == 1
    assert on_continuum(mine[0], q, (3, 5))


def test_revolute_joints_without_finite_limits_turn_freely(rng):
    table = load_table("anthropomorphic_3r")
    table = table.with_rows([replace(r, lower=-np.inf, upper=np.inf) for r in table.rows])
    s = solver_for(table)
    q = rng.uniform(-np.pi, np.pi, 3)
    Tt = fk_many(table, q)[0]
    sols = s.solve(Tt)
    assert len(sols) == 4 and all(np.all(np.abs(x) <= np.pi) for x in sols)
    assert min(np.abs(x - q).max() for x in sols) < 1e-9


@pytest.mark.parametrize("name", ["planar_3r", "spherical", "puma560", "ur5"])
def test_an_empty_batch_gives_empty_arrays(name):
    s = solver_for(load_table(name))
    Q, ok = s.solve_batch(np.zeros((0, 4, 4)))
    assert Q.shape == (0, s.branches, s.nq) and ok.shape == (0, s.branches)


@pytest.mark.parametrize("numba", [True, False])
@pytest.mark.slow
def test_verification_fk_equals_pinocchio(numba, monkeypatch, rng):
    """The closed forms check their candidates with the shared batch FK of their axis chain
    (compiled, or numpy without numba): equal to the Pinocchio model of the table."""
    from robokin import jit
    from robokin.ik.analytic.chain import AxisLines
    from robokin.kinematics import engines

    monkeypatch.setattr(engines, "numba_available", lambda: numba)
    monkeypatch.setattr(jit, "cache_warm", lambda module, function: True)  # no cold threshold
    for structure in ("elbow_spherical_wrist", "stanford", "ur_parallel", "spherical_rrp"):
        table = random_table(rng, structure)
        robot = robokin.load(table)
        N = 3 * 700  # at least AUTO_NUMBA_MIN rows: the compiled kernel when numba is on
        Q = rng.uniform(table.lower_limits(), table.upper_limits(), (N, table.nq))
        got = AxisLines.from_table(table).fk(Q.reshape(3, 700, -1)).reshape(N, 4, 4)
        ref = robot.fk_batch(Q, engine="pinocchio")
        np.testing.assert_allclose(got, ref, atol=1e-12, rtol=0, err_msg=structure)
