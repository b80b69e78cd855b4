"""Any 6R arm: every solution by Raghavan and Roth's elimination (general_6r), and calibrated
catalog arms (every DH parameter moved by up to 1e-3) through it and their idealised twin.

Reference: the union of a 256-start numerical search (``robot.ik_batch`` from seeded
random q0 inside the limits), deduplicated modulo 2 pi, and Pinocchio's FK (1e-10).
"""

from dataclasses import replace

import numpy as np
import pytest
from ik_reference import _len, _rev, dedupe_mod_2pi, numerical_union, serial_table, wrapped
from test_calibrated_arms import perturbed

import robokin
from robokin.ik import all_solutions
from robokin.ik.all_solutions import solver_of
from robokin.ik.analytic import solver_for
from robokin.ik.analytic.detect import lines_of_robot
from robokin.ik.analytic.general6r import GeneralSixR

SINGULAR = 1e-3  # smallest singular value of J below which LM's basin is too small to count on


def check_against_the_references(robot, q, rng):
    """ik_all against FK (1e-10), the limits and a 256-start numerical union.

    Every numerical solution must be a closed-form one; every closed-form one must be
    found by the search too, unless it is next to a singular configuration (smallest
    singular value of J below SINGULAR), where the 256 LM starts can all miss it (it is
    still held to FK within 1e-10). Returns how many were excused that way.
    """
    T = robot.fk(q)
    sols = robot.ik_all(T)
    assert any(np.abs(wrapped(s - q)).max() < 1e-7 for s in sols)
    assert len(dedupe_mod_2pi(sols)) == len(sols)
    for s in sols:
        assert np.all((s >= robot.lower) & (s <= robot.upper))
        assert np.abs(robot.fk(s) - T).max() < 1e-10
    numerical = numerical_union(robot, T, rng)
    for a in numerical:
        assert any(np.abs(wrapped(a - s)).max() < 1e-5 for s in sols)
    excused = 0
    for s in sols:
        if not any(np.abs(wrapped(a - s)).max() < 1e-5 for a in numerical):
            assert np.linalg.svd(robot.jacobian(s), compute_uv=False)[-1] < SINGULAR
            excused += 1
    return excused


def general_table(rng):
    """A 6R table with no two axes parallel or meeting (random twists and lengths)."""
    rows = [
        _rev(rng, float(rng.uniform(0.3, 1.4) * rng.choice([-1, 1])), _len(rng, 0.05, 0.5), off)
        for off in rng.uniform(-0.3, 0.3, 6)
    ]
    return serial_table(rng, rows, "random_general_6r")


def in_limits(robot, rng, n):
    return robot.lower + rng.random((n, robot.nq)) * (robot.upper - robot.lower)


@pytest.mark.parametrize("name", ["puma560", "ur5", "anthropomorphic_6r"])
def test_calibrated_catalog_arms_match_the_numerical_union(name):
    rng = np.random.default_rng(sum(map(ord, name)) + 60)
    robot = perturbed(name, rng)
    solver = solver_of(robot)
    assert solver.structure.startswith("near_") and solver.general is not None
    for q in in_limits(robot, rng, 6):
        check_against_the_references(robot, q, rng)


@pytest.mark.parametrize("name", ["puma560", "ur5", "anthropomorphic_6r"])
def test_the_elimination_alone_finds_the_generating_q_of_calibrated_arms(name):
    rng = np.random.default_rng(sum(map(ord, name)) + 61)
    robot = perturbed(name, rng)
    general = GeneralSixR(robot.name, lines_of_robot(robot))
    Q = in_limits(robot, rng, 400)
    Ts = robot.fk_batch(Q)
    S, ok = general.solve_batch(Ts)
    d = np.abs(np.mod(S - Q[:, None] + np.pi, 2 * np.pi) - np.pi).max(axis=-1)
    assert np.all(np.any(ok & (d < 1e-7), axis=-1))
    n, b = np.nonzero(ok)
    assert np.abs(robot.fk_batch(S[n, b]) - Ts[n]).max() < 1e-10
    assert np.all((S[n, b] >= robot.lower) & (S[n, b] <= robot.upper))


def test_perturbed_stanford_keeps_its_idealised_closed_form():
    """A prismatic joint: no elimination, the idealised Stanford arm polished."""
    rng = np.random.default_rng(62)
    robot = perturbed("stanford", rng)
    solver = solver_of(robot)
    assert solver.structure.startswith("near_") and solver.general is None
    for q in in_limits(robot, rng, 4):
        check_against_the_references(robot, q, rng)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_general_arms_get_every_solution(seed):
    rng = np.random.default_rng(6000 + seed)
    robot = robokin.load(general_table(rng))
    assert solver_of(robot).structure == "general_6r"
    for q in in_limits(robot, rng, 3):
        check_against_the_references(robot, q, rng)


def test_an_arm_far_from_any_structure_gets_every_solution():
    """PUMA 560 moved by up to 0.1 (m, rad) in every parameter: beyond the idealised twins."""
    rng = np.random.default_rng(63)
    robot = perturbed("puma560", rng, 0.1)
    assert solver_of(robot).structure == "general_6r"
    for q in in_limits(robot, rng, 3):
        check_against_the_references(robot, q, rng)


def test_more_than_eight_solutions():
    """A general 6R arm has up to 16 solutions: targets with more than 8 are all found."""
    rng = np.random.default_rng(64)
    most = 0
    for _ in range(4):
        table = general_table(rng)
        solver = solver_for(table)
        robot = robokin.load(table)
        Q = in_limits(robot, rng, 300)
        S, ok = solver.solve_batch(robot.fk_batch(Q))
        most = max(most, int(ok.sum(axis=1).max()))
        i = int(np.argmax(ok.sum(axis=1)))
        if ok[i].sum() > 8:
            check_against_the_references(robot, Q[i], rng)
    assert most > 8


def test_degenerate_geometry_has_no_general_solver():
    """Axes 1 and 2 coincide (a = alpha = 0, no offset): q1 + q2 is all that counts."""
    rng = np.random.default_rng(65)
    table = general_table(rng)
    rows = list(table.rows)
    rows[0] = replace(rows[0], alpha=0.0, a=0.0, d=0.0)
    assert solver_for(replace(table, rows=tuple(rows))) is None


def test_a_table_with_no_structure_gets_the_general_solver():
    """Twists 0.4 ... 0.9 rad, a = 0.2 m, d = 0 ... 0.5 m: no wrist, no parallel axes."""
    rows = [
        replace(_rev(np.random.default_rng(k), 0.4 + 0.1 * k, 0.2, 0.1 * k), theta=0.0)
        for k in range(6)
    ]
    rng = np.random.default_rng(66)
    robot = robokin.load(serial_table(rng, rows, "skew_6r"))
    assert solver_of(robot).structure == "general_6r"
    for q in in_limits(robot, rng, 2):
        check_against_the_references(robot, q, rng)


@pytest.mark.parametrize("held", [0, 1, 2])
def test_panda_with_a_shoulder_joint_held_is_solved_backwards(held):
    """Joint 1, 2 or 3 held: no decomposition; the elimination on the reversed arm."""
    robot = robokin.load("panda")
    rng = np.random.default_rng(67 + held)
    for q in in_limits(robot, rng, 3):
        T = robot.fk(q)
        sols = all_solutions.ik_all(robot, T, free={held: q[held]})
        assert sols.structure == "reversed_general_6r"
        assert any(np.abs(s - q).max() < 1e-7 for s in sols)
        for s in sols:
            assert s[held] == q[held]
            assert np.all((s >= robot.lower) & (s <= robot.upper))
            assert np.abs(robot.fk(s) - T).max() < 1e-10


def test_batches_of_several_chunks_give_the_small_batch_solutions():
    """More than CHUNK targets run in chunks: one shape, and per target the same solution set."""
    from robokin.ik.analytic.base import CHUNK

    rng = np.random.default_rng(68)
    robot = perturbed("puma560", rng)
    solver = solver_of(robot)
    Q = in_limits(robot, rng, CHUNK + 40)
    Ts = robot.fk_batch(Q)
    S, ok = solver.solve_batch(Ts)
    assert S.shape == (len(Ts), solver.branches, 6) and ok.any(axis=1).all()
    for i in (0, CHUNK - 1, CHUNK, CHUNK + 39):
        Si, oki = solver.solve_batch(Ts[i : i + 1])
        A, B = S[i][ok[i]], Si[0][oki[0]]
        assert len(A) == len(B)
        assert all(np.abs(wrapped(B - a)).max(axis=1).min() < 1e-9 for a in A)
