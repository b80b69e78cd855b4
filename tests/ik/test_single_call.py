"""One numerical ``robot.ik(T)`` call on cached kernel arguments gives ik_batch's answer.

Reference: ``ik_batch`` with N = 1 through its full path (the engine choice,
the checks, the argument packing), which the numerical tests check against
Pinocchio's FK.
"""

from __future__ import annotations

import numpy as np
import pytest

import robokin
from robokin.errors import RobokinError
from robokin.ik import solve

pytest.importorskip("numba")


@pytest.fixture(scope="module", autouse=True)
def warm_kernel():
    """Compile (or load) the serial kernel once, so that the fast path is the one tested."""
    robot = robokin.load("ur5")
    robot.ik_batch(robot.fk(np.zeros(6))[None], engine="numba")
    from robokin import jit

    assert jit.cache_warm(jit.IK_KERNELS, "solve_serial")


@pytest.fixture
def calls(monkeypatch):
    """Calls answered by the single-call path (not handed on to ik_batch)."""
    count = [0]
    real = solve._fast_ik

    def counted(*args):
        result = real(*args)
        count[0] += result is not None
        return result

    monkeypatch.setattr(solve, "_fast_ik", counted)
    return count


def batch_of_one(monkeypatch, robot, T, q0=None, task="pose", **options):
    with monkeypatch.context() as m:
        m.setattr(solve, "_fast_ik", lambda *a: None)
        return robot.ik(T, q0=q0, task=task, **options)


def assert_same(a, b):
    assert a.success == b.success and a.iterations == b.iterations
    assert np.array_equal(a.q, b.q)
    assert a.position_error == b.position_error and a.orientation_error == b.orientation_error
    assert (a.frame, a.task) == (b.frame, b.task)


CASES = [
    ("ur5", {}, None, "pose"),
    ("puma560", {}, None, "pose"),
    ("panda", {}, None, "pose"),
    ("panda", {}, None, "position"),
    ("ur5", {"seed": 3, "restarts": 5, "max_iterations": 20}, "q0", "pose"),
    ("puma560", {"tol_position": 1e-9, "tol_orientation": 1e-8, "engine": "auto"}, None, "pose"),
    ("stanford", {"engine": "numba"}, "q0", "pose"),
]


@pytest.mark.parametrize(("name", "options", "seeded", "task"), CASES)
def test_one_call_equals_the_batch_of_one(name, options, seeded, task, rng, monkeypatch, calls):
    robot = robokin.load(name)
    for _ in range(5):
        T = robot.fk(rng.uniform(robot.lower, robot.upper))
        q0 = rng.uniform(robot.lower, robot.upper) if seeded else None
        got = robot.ik(T, q0=q0, task=task, **options)
        assert_same(got, batch_of_one(monkeypatch, robot, T, q0, task, **options))
    assert calls[0] == 5


def test_an_unreachable_target_and_a_list_target(monkeypatch, calls):
    robot = robokin.load("ur5")
    T = robot.fk(np.full(6, 0.2))
    far = T.copy()
    far[:3, 3] += 3.0
    got = robot.ik(far, restarts=3)
    assert not got.success
    assert_same(got, batch_of_one(monkeypatch, robot, far, restarts=3))
    assert_same(robot.ik(T.tolist()), batch_of_one(monkeypatch, robot, T))
    assert calls[0] == 2


@pytest.mark.parametrize(
    ("change", "options"),
    [
        (lambda T: T.__setitem__((0, 0), np.nan), {}),
        (lambda T: T.__setitem__((3, 3), 2.0), {}),
        (lambda T: T.__setitem__((0, 1), 0.3), {}),
        (lambda T: T.__setitem__((slice(0, 3), 0), -T[:3, 0]), {}),
        (lambda T: None, {"restarts": -1}),
        (lambda T: None, {"max_iterations": 1.5}),
        (lambda T: None, {"task": "xyz"}),
        (lambda T: None, {"frame": "nowhere"}),
        (lambda T: None, {"q0": np.zeros(5)}),
        (lambda T: None, {"engine": "fortran"}),
    ],
)
def test_bad_input_raises_the_batch_paths_error(change, options, monkeypatch, calls):
    robot = robokin.load("ur5")
    T = robot.fk(np.full(6, 0.2))
    change(T)
    with pytest.raises(RobokinError) as fast:
        robot.ik(T, **options)
    with monkeypatch.context() as m:
        m.setattr(solve, "_fast_ik", lambda *a: None)
        with pytest.raises(RobokinError) as slow:
            robot.ik(T, **options)
    assert type(fast.value) is type(slow.value) and str(fast.value) == str(slow.value)
    assert calls[0] == 0


def test_other_paths_are_left_to_ik_batch(rng, monkeypatch, calls):
    robot = robokin.load("panda")
    T = robot.fk(rng.uniform(robot.lower, robot.upper))
    robot.ik(T, task="position", q_preferred=robot.lower * 0.5)
    robot.ik(T, engine="numpy")
    robokin.load("parallelogram").ik(np.eye(4), restarts=1)
    assert calls[0] == 0
    monkeypatch.setattr(solve, "_WARM", [False])
    monkeypatch.setattr(solve.jit, "cache_warm", lambda module, function: False)
    assert robot.ik(T).success
    assert calls[0] == 0


def test_the_target_key_is_the_batch_paths(rng):
    from robokin.ik.restarts import target_keys

    Ts = rng.normal(size=(50, 4, 4)) * 10.0 ** rng.integers(-8, 4, (50, 1, 1))
    Ts[0] = np.eye(4)
    Ts[1, 0, 0] = -0.0
    for T in Ts:
        assert np.array_equal(solve.target_key(T), target_keys(T[None]))
