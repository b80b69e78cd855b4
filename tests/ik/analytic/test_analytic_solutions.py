"""Closed-form solution sets against an independent FK and a brute-force search."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from ik_reference import STRUCTURES, brute_force, fk_many, random_table, residual, same_sets

import robokin
from robokin.catalog import load_table
from robokin.dh.table import DHRow
from robokin.ik.analytic import solver_for

CATALOG = {
    "planar_2r": "planar_2r",
    "planar_3r": "planar_3r",
    "planar_3r_mdh": "planar_3r",
    "spherical": "spherical_rrp",
    "anthropomorphic_3r": "elbow_3r",
    "spherical_wrist": "spherical_wrist",
    "stanford": "stanford",
    "anthropomorphic_6r": "elbow_spherical_wrist",
    "puma560": "elbow_spherical_wrist",
    "ur5": "ur_parallel",
}
TASKS = {"planar_2r": "planar", "planar_3r": "planar_pose", "spherical_wrist": "wx,wy,wz"}


def expected_task(structure):
    if structure in TASKS:
        return TASKS[structure]
    return (
        "position"
        if structure in ("elbow_3r", "general_3r", "spherical_rrp", "general_rrp")
        else "pose"
    )


def check_target(table, s, Tt, rng, starts=300):
    """FK of every solution hits the target; the set equals the brute-force set."""
    robot = robokin.load(table)
    lo, hi = table.lower_limits(), table.upper_limits()
    sols = s.solve(Tt)
    for q in sols:
        assert q.shape == (table.nq,)
        assert np.all(np.isfinite(q))
        assert np.all(q >= lo) and np.all(q <= hi)
        err = residual(table, s.task, robot.fk(q)[None], Tt)
        assert np.abs(err).max() < 1e-9, (q, err)
    reference = brute_force(table, s.task, Tt, rng, starts=starts)
    assert reference, "the brute-force search found no solution of a reachable target"
    assert same_sets(table, sols, reference), (sols, reference)
    return sols


@pytest.mark.parametrize("name", sorted(CATALOG))
@pytest.mark.slow
def test_catalog_arm_solution_sets(name, rng):
    table = load_table(name)
    s = solver_for(table)
    assert s is not None and s.structure == CATALOG[name]
    assert s.task == expected_task(s.structure)
    for _ in range(2):
        q = rng.uniform(table.lower_limits(), table.upper_limits())
        Tt = fk_many(table, q)[0]
        sols = check_target(table, s, Tt, rng)
        assert sols


@pytest.mark.parametrize("structure", STRUCTURES)
@pytest.mark.parametrize("seed", [1, 2])
@pytest.mark.slow
def test_random_table_solution_sets(structure, seed):
    rng = np.random.default_rng(1000 + seed)
    table = random_table(rng, structure)
    s = solver_for(table)
    assert s is not None, table
    assert s.structure == structure
    assert s.task == expected_task(structure)
    for _ in range(2):
        q = rng.uniform(table.lower_limits(), table.upper_limits())
        check_target(table, s, fk_many(table, q)[0], rng)


@pytest.mark.parametrize("structure", STRUCTURES)
@pytest.mark.slow
def test_tight_limits_keep_every_solution_inside(structure):
    rng = np.random.default_rng(77)
    table = random_table(rng, structure, tight=0.6)
    s = solver_for(table)
    lo, hi = table.lower_limits(), table.upper_limits()
    for _ in range(2):
        q = rng.uniform(lo, hi)
        sols = check_target(table, s, fk_many(table, q)[0], rng, starts=150)
        assert any(np.abs(x - q).max() < 1e-6 for x in sols)


def test_mdh_table_is_solved_like_its_dh_twin(rng):
    a, b = solver_for(load_table("planar_3r")), solver_for(load_table("planar_3r_mdh"))
    for _ in range(5):
        q = rng.uniform(-np.pi, np.pi, 3)
        Tt = fk_many(load_table("planar_3r"), q)[0]
        assert same_sets(load_table("planar_3r"), a.solve(Tt), b.solve(Tt))


def mdh_twin(table):
    """The same arm in modified DH: row i takes alpha_{i-1}, a_{i-1}; a fixed row ends it."""
    rows, prev = [], (0.0, 0.0)
    for r in table.rows:
        rows.append(replace(r, alpha=prev[0], a=prev[1]))
        prev = (r.alpha, r.a)
    rows.append(DHRow(alpha=prev[0], a=prev[1], d=0.0, theta=0.0, joint="fixed", parent=len(rows)))
    return replace(table, convention="mdh", rows=tuple(rows))


@pytest.mark.parametrize("name", ["puma560", "ur5", "stanford"])
def test_mdh_twins_of_the_industrial_arms(name, rng):
    table = load_table(name)
    twin = mdh_twin(table)
    s, t = solver_for(table), solver_for(twin)
    assert t is not None and t.structure == s.structure
    for _ in range(3):
        q = rng.uniform(table.lower_limits(), table.upper_limits())
        Tt = fk_many(table, q)[0]
        assert np.abs(fk_many(twin, q)[0] - Tt).max() < 1e-12
        assert same_sets(table, s.solve(Tt), t.solve(Tt))


def test_wide_limits_give_every_2pi_copy(rng):
    table = load_table("ur5")  # every joint in [-2 pi, 2 pi]
    s = solver_for(table)
    q = rng.uniform(-np.pi, np.pi, 6)
    Tt = fk_many(table, q)[0]
    Q, ok = s.solve_batch(Tt[None])
    sols = s.solve(Tt)
    assert len(sols) == 2**6 * ok.sum()
    reduced = np.mod(np.array(sols) + np.pi, 2 * np.pi) - np.pi
    for x in reduced:
        assert (
            min(np.abs(x - y).max() for y in np.mod(Q[0][ok[0]] + np.pi, 2 * np.pi) - np.pi) < 1e-9
        )
    assert len({tuple(np.round(x, 6)) for x in sols}) == len(sols)


def test_eight_solutions_for_generic_poses(rng):
    for name in ("anthropomorphic_6r", "ur5"):
        table = load_table(name)
        s = solver_for(table)
        counts = []
        for _ in range(20):
            q = rng.uniform(-np.pi, np.pi, 6) * 0.9
            Q, ok = s.solve_batch(fk_many(table, q))
            counts.append(int(ok.sum()))
        assert max(counts) == 8


@pytest.mark.parametrize("seed", [3, 4])
@pytest.mark.slow
def test_first_two_axes_parallel_third_not(seed):
    """Pieper's other special case: the height along w1 is the equation in q3 alone."""
    rng = np.random.default_rng(seed)
    table = random_table(rng, "general_3r")
    rows = list(table.rows)
    rows[0] = replace(rows[0], alpha=0.0)  # axes 1 and 2 parallel, a1 != 0 apart
    table = table.with_rows(rows)
    s = solver_for(table)
    assert s.structure == "general_3r" and s.position.kind == "parallel"
    for _ in range(2):
        q = rng.uniform(table.lower_limits(), table.upper_limits())
        check_target(table, s, fk_many(table, q)[0], rng)
