"""ik_all(T, free={j: value}): the held-joint solvers kept per robot give the rebuilt ones' answers.

Reference: the arm with joint j held at each value built from scratch
(``AxisLines.with_joint_fixed`` and the full detection, what ik_all did per
call before the solvers were kept), and robokin's FK.
"""

import numpy as np
import pytest

import robokin
from robokin.ik import free_joint
from robokin.ik.analytic import detect


def wrapped(d):
    return np.mod(d + np.pi, 2 * np.pi) - np.pi


def rebuilt_solutions(robot, T, j, value):
    """The solutions of the arm rebuilt with joint j held: FK-checked, distinct mod 2 pi."""
    lines = detect.lines_of_robot(robot).with_joint_fixed(j, value)
    solver = detect.solver_for_lines(robot.name, lines)
    Q, ok = solver.solve_batch(T[None])
    out = []
    for q in np.insert(Q[0][ok[0]], j, value, axis=1):
        if np.abs(robot.fk(q) - T).max() < 1e-9 and all(
            np.abs(wrapped(q - p)).max() > 1e-7 for p in out
        ):
            out.append(q)
    return out


def same_mod_2pi(A, B, tol=1e-7):
    return len(A) == len(B) and all(min(np.abs(wrapped(a - b)).max() for b in B) < tol for a in A)


@pytest.mark.parametrize("j", [0, 3, 6])
def test_a_sweep_holds_the_joint_and_equals_the_rebuilt_arms(j, monkeypatch):
    """First, a middle and the last joint of the Panda, over a sweep of values."""
    robot = robokin.load("panda")
    rng = np.random.default_rng(70 + j)
    built = []
    real = detect.solver_for_lines
    monkeypatch.setattr(  # the held arms' detections (6 joints; the robot's own has 7)
        detect, "solver_for_lines", lambda name, lines: built.append(lines.n) or real(name, lines)
    )
    found = 0
    for q in robot.lower + rng.random((3, 7)) * (robot.upper - robot.lower):
        T = robot.fk(q)
        sweep = np.r_[q[j], np.linspace(robot.lower[j], robot.upper[j], 5)]
        for value in sweep:
            sols = robot.ik_all(T, free={j: value})
            if value == q[j]:
                found += any(np.abs(wrapped(s - q)).max() < 1e-7 for s in sols)
            for s in sols:
                assert s[j] == value  # held exactly, not solved for
                assert np.all((s >= robot.lower) & (s <= robot.upper))
                assert np.abs(robot.fk(s) - T).max() < 1e-10
            with monkeypatch.context() as m:
                m.setattr(detect, "solver_for_lines", real)
                assert same_mod_2pi(list(sols), rebuilt_solutions(robot, T, j, value))
    assert found == 3  # the generating q, at its own value
    # first or last joint: one solver for the whole sweep (the value moves T); a middle
    # joint: one full detection, the other values built on the structure it found
    assert built.count(6) == 1


def test_a_middle_joint_keeps_its_last_values():
    robot = robokin.load("panda")
    T = robot.fk(np.array([0.1, -0.3, 0.2, -2.0, 0.1, 1.8, 0.5]))
    values = np.linspace(-0.5, 0.5, free_joint.KEEP_VALUES + 3)
    for v in values:
        robot.ik_all(T, free={4: v})
    kept = free_joint._HELD[robot]
    assert sorted(k[1] for k in kept if isinstance(k, tuple)) == sorted(
        values[-free_joint.KEEP_VALUES :]
    )
    first = kept[(4, values[-1])]
    robot.ik_all(T, free={4: values[-1]})
    assert kept[(4, values[-1])] is first  # the same value: the kept solver
