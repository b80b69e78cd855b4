"""ik_all: the contract's wrapper around the closed-form solvers.

Reference: a planar 2R closed form written here (law of cosines, both elbows),
independent of robokin.ik.analytic.
"""

import numpy as np
import pytest

import robokin
from robokin.ik import all_solutions


def two_r_reference(x, y, a1, a2):
    """Both elbow solutions of a planar 2R arm reaching (x, y), angles wrapped to (-pi, pi]."""
    c2 = (x * x + y * y - a1 * a1 - a2 * a2) / (2 * a1 * a2)
    if abs(c2) > 1:
        return []
    out = []
    for s2 in (np.sqrt(1 - c2 * c2), -np.sqrt(1 - c2 * c2)):
        q2 = np.arctan2(s2, c2)
        q1 = np.arctan2(y, x) - np.arctan2(a2 * s2, a1 + a2 * c2)
        out.append(np.angle(np.exp(1j * np.array([q1, q2]))))
    return out


class ReferenceTwoR:
    """The reference above behind the pinned solver interface (structure, task, solve)."""

    structure, task = "planar_2r", "planar"

    def __init__(self, a1, a2):
        self.a1, self.a2 = a1, a2

    def solve(self, T):
        return two_r_reference(T[0, 3], T[1, 3], self.a1, self.a2)


def same_set(A, B, tol=1e-9):
    return len(A) == len(B) and all(min(np.abs(a - b).max() for b in B) < tol for a in A)


@pytest.fixture
def planar_2r_with_reference(monkeypatch):
    robot = robokin.load("planar_2r")
    monkeypatch.setattr(all_solutions, "solver_of", lambda r: ReferenceTwoR(0.5, 0.3))
    return robot


def test_wrapper_filters_on_the_requested_task(planar_2r_with_reference):
    robot = planar_2r_with_reference
    q = np.array([0.4, 1.1])
    T = robot.fk(q)
    sols = robot.ik_all(T, task="planar")
    assert same_set(sols, two_r_reference(T[0, 3], T[1, 3], 0.5, 0.3)) and len(sols) == 2
    # pose: only the elbow whose tool angle q1 + q2 matches the target's
    sols = robot.ik_all(T)
    assert len(sols) == 1 and np.allclose(sols[0], q, atol=1e-9)


def test_wrapper_raises_not_supported(planar_2r_with_reference):
    robot = planar_2r_with_reference
    T = robot.fk(np.array([0.4, 1.1]))
    with pytest.raises(robokin.NotSupported, match="continuum"):
        robot.ik_all(T, task="x")  # leaves y free: a continuum
    with pytest.raises(robokin.NotSupported, match="default frame"):
        robot.ik_all(T, frame="link_1")
    with pytest.raises(robokin.FrameNotFound):
        robot.ik_all(T, frame="nope")
    far = T.copy()
    far[:3, 3] = [2.0, 0.0, 0.0]
    assert robot.ik_all(far, task="planar") == []


def test_no_closed_form_raises_not_supported():
    robot = robokin.load("panda")
    assert isinstance(robokin.NotSupported("x"), robokin.RobokinError)
    with pytest.raises(robokin.NotSupported):
        robot.ik_all(robot.fk(0.5 * (robot.lower + robot.upper)))
    with pytest.raises(robokin.NotSupported):
        robokin.load("parallelogram").ik_all(np.eye(4))


analytic = pytest.importorskip("robokin.ik.analytic", reason="closed-form solvers (issue 12b)")


@pytest.mark.parametrize("name", ["planar_2r", "puma560", "ur5", "stanford", "anthropomorphic_6r"])
def test_every_closed_form_solution_hits_the_target_and_contains_the_generator(name):
    robot = robokin.load(name)
    rng = np.random.default_rng(21)
    task = "planar" if name == "planar_2r" else "pose"
    for q in robot.lower + rng.random((5, robot.nq)) * (robot.upper - robot.lower):
        T = robot.fk(q)
        sols = robot.ik_all(T, task=task)
        assert min(np.abs(s - q).max() for s in sols) < 1e-6
        for s in sols:
            assert np.all((s >= robot.lower) & (s <= robot.upper))
            A = robot.fk(s)
            assert np.linalg.norm(A[:3, 3] - T[:3, 3]) < 1e-9
            if task == "pose":
                assert np.abs(A[:3, :3] - T[:3, :3]).max() < 1e-9


def test_planar_2r_closed_form_equals_the_reference():
    robot = robokin.load("planar_2r")
    rng = np.random.default_rng(22)
    for q in rng.uniform(-3, 3, (20, 2)):
        T = robot.fk(q)
        assert same_set(
            robot.ik_all(T, task="planar"), two_r_reference(T[0, 3], T[1, 3], 0.5, 0.3), 1e-7
        )
