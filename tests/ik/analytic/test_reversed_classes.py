"""Closed forms by chain reversal: a spherical wrist at the base, and axes 1-2 meeting with
axes 3-5 parallel (a UR type read backwards), on random tables of each class.

Reference: the union of a 256-start numerical search (``robot.ik_batch`` from
seeded random q0 inside the limits), deduplicated modulo 2 pi, and Pinocchio's FK.
"""

import numpy as np
import pytest
from ik_reference import _len, _rev, _sign90, serial_table

import robokin
from robokin.dh.table import DHTable  # noqa: TC001
from robokin.ik import ik_all

STARTS = 256


def skew_alpha(rng):
    return float(rng.uniform(0.4, 1.3) * rng.choice([-1, 1]))


def table_of(rng, kind: str) -> DHTable:
    R = lambda alpha, a, d: _rev(rng, alpha, a, d)  # noqa: E731
    off = lambda: float(rng.uniform(-0.3, 0.3))  # noqa: E731
    flat = lambda: float(rng.choice([0.0, np.pi]))  # noqa: E731
    if kind == "wrist_at_base":  # a1 = a2 = d2 = 0: axes 1, 2, 3 through one point
        rows = [R(_sign90(rng), 0.0, off()), R(_sign90(rng), 0.0, 0.0)]
        rows += [R(skew_alpha(rng), _len(rng, 0.2, 0.5), off()) for _ in range(3)]
        rows.append(R(float(rng.uniform(-3, 3)), _len(rng, 0, 0.1), off()))
    else:  # "meeting_then_parallel": a1 = 0; alpha3 = alpha4 in {0, pi}
        rows = [
            R(skew_alpha(rng), 0.0, off()),
            R(skew_alpha(rng), _len(rng, 0, 0.1), off()),
            R(flat(), _len(rng, 0.2, 0.6), off()),
            R(flat(), _len(rng, 0.2, 0.6), off()),
            R(skew_alpha(rng), _len(rng, 0.05, 0.2), off()),
            R(float(rng.uniform(-3, 3)), _len(rng, 0, 0.1), off()),
        ]
    return serial_table(rng, rows, f"random_{kind}")


def wrapped(Q):
    return np.mod(np.asarray(Q) + np.pi, 2 * np.pi) - np.pi


def dedupe(Q, tol=1e-5):
    out = []
    for q in wrapped(Q):
        if not any(np.abs(wrapped(q - k)).max() < tol for k in out):
            out.append(q)
    return out


def numerical_union(robot, T, rng):
    seeds = robot.lower + rng.random((STARTS, robot.nq)) * (robot.upper - robot.lower)
    Ts = np.broadcast_to(T, (STARTS, 4, 4))
    result = robot.ik_batch(Ts, q0=seeds)
    # polished from where it stopped (1e-6), so that near a singularity q is sharp too
    polished = robot.ik_batch(Ts, q0=result.q, tol_position=1e-11, tol_orientation=1e-11)
    return dedupe(polished.q[result.success & polished.success])


def check_against_the_references(robot, q, rng, union=True):
    T = robot.fk(q)
    sols = ik_all(robot, T)
    assert any(np.abs(wrapped(s - q)).max() < 1e-7 for s in sols)
    for s in sols:
        assert np.all((s >= robot.lower) & (s <= robot.upper))
        A = robot.fk(s)
        assert np.abs(A - T).max() < 1e-10
    if union:
        numerical = numerical_union(robot, T, rng)
        assert len(dedupe(sols)) == len(sols)
        for a in numerical:  # every numerical solution is a closed-form one
            assert any(np.abs(wrapped(a - s)).max() < 1e-5 for s in sols)
        for s in sols:  # and the search, 256 starts, finds every closed-form one
            assert any(np.abs(wrapped(a - s)).max() < 1e-5 for a in numerical)


@pytest.mark.parametrize("kind", ["wrist_at_base", "meeting_then_parallel"])
def test_reversed_classes_get_every_solution(kind):
    rng = np.random.default_rng(41 if kind == "wrist_at_base" else 42)
    for k in range(4):
        robot = robokin.load(table_of(rng, kind))
        solver = robokin.ik.all_solutions.solver_of(robot)
        assert solver is not None and solver.structure.startswith("reversed_"), kind
        for q in robot.lower + rng.random((2, 6)) * (robot.upper - robot.lower):
            check_against_the_references(robot, q, rng, union=k < 2)
