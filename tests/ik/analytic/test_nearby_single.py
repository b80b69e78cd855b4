"""The calibrated arms' single call (``robot.ik_all(T)`` on nearby_one) answers as ik_all's steps.

Reference: ``ik_all`` with the single call switched off, i.e. the compiled batch
path (``solve_batch``) followed by ik_all's numpy post-processing (distinct
modulo 2 pi, the FK check on Pinocchio, the limits, the copy nearest q0 or in
[-pi, pi], the sort by q0), the same values in the same order; and
``ik_all(engine="numpy")`` as a set, with Pinocchio's FK (``robot.fk``).
"""

from __future__ import annotations

import numpy as np
import pytest
from test_general_6r import in_limits
from test_nearby_compiled import (
    arm,
    check_solutions,
    same_rows,
    warm_kernels,  # noqa: F401 (autouse: every kernel warm)
)

import robokin
from robokin.ik import all_solutions
from robokin.ik.all_solutions import single_call, solver_of
from robokin.ik.analytic import nearby_single
from robokin.ik.analytic.nearby import Nearby

pytest.importorskip("numba")

ARMS = ["ur5_cal", "ur5_moved", "puma560_cal", "anthropomorphic_6r_moved"]


def without_single_call(monkeypatch, robot, T, **options):
    """ik_all on the batch path and the numpy post-processing (no single call)."""
    with monkeypatch.context() as m:
        m.setattr(all_solutions, "_nearby_call", lambda solver, robot: False)
        m.delattr(robot, "_ik_all_one", raising=False)
        return all_solutions._ik_all(
            robot, T, None, "pose", options.get("q0"), False, None, fast=True
        )


def refuse_batch_path(monkeypatch):
    def refuse(self, Ts, packed):
        raise AssertionError("the single call ran the batch path")

    monkeypatch.setattr(Nearby, "compiled_candidates", refuse)


@pytest.mark.parametrize("key", ARMS)
def test_single_call_equals_the_batch_path_and_numpy_post_processing(key, monkeypatch):
    robot = arm(key, 7100 + len(key))
    solver = solver_of(robot)
    assert callable(single_call(robot)) and isinstance(solver, Nearby)
    rng = np.random.default_rng(7200 + len(key))
    Q = in_limits(robot, rng, 16)
    q0s = in_limits(robot, rng, 16)
    for q, q0 in zip(Q, q0s, strict=True):
        T = robot.fk(q)
        ref = without_single_call(monkeypatch, robot, T)
        ref_q0 = without_single_call(monkeypatch, robot, T, q0=q0)
        with monkeypatch.context() as m:
            refuse_batch_path(m)
            fast = robot.ik_all(T)
            fast_q0 = robot.ik_all(T, q0=q0)
        for got, want in ((fast, ref), (fast_q0, ref_q0)):
            assert len(got) == len(want) >= 1
            assert np.abs(np.array(got) - np.array(want)).max() < 1e-9  # same order
            assert got.labels == want.labels and got.structure == want.structure
            check_solutions(robot, got, T, q)
        slow = all_solutions.ik_all(robot, T, engine="numpy")
        assert same_rows(list(fast), list(slow))
        assert sorted(map(str, fast.labels)) == sorted(map(str, slow.labels))
        d = [np.linalg.norm(s - q0) for s in fast_q0]
        assert d == sorted(d)


def test_unreachable_and_malformed_targets(monkeypatch):
    robot = arm("ur5_cal", 7300)
    T = robot.fk(in_limits(robot, np.random.default_rng(7301), 1)[0])
    far = T.copy()
    far[:3, 3] *= 50.0
    with monkeypatch.context() as m:
        refuse_batch_path(m)
        assert list(robot.ik_all(far)) == []
        assert len(robot.ik_all(T.tolist())) >= 1  # a nested list: converted
    bad = T.copy()
    bad[0, 0] = np.nan
    with pytest.raises(robokin.TargetError):
        robot.ik_all(bad)
    bad = T.copy()
    bad[:3, :3] *= 1.1
    with pytest.raises(robokin.TargetError):
        robot.ik_all(bad)


def test_cold_cache_gives_no_single_call(monkeypatch):
    """No silent compilation: nearby_one's cache cold, the batch path answers."""
    from robokin import jit

    robot = arm("puma560_cal", 7400)
    real = jit.cache_warm
    monkeypatch.setattr(jit, "cache_warm", lambda module, f: f != "nearby_one" and real(module, f))
    monkeypatch.setitem(jit._STATE, ("warm", jit.NEARBY_KERNELS, "nearby_one"), False)
    assert not nearby_single.ready()
    assert nearby_single.single(solver_of(robot), robot, None) is None
    T = robot.fk(in_limits(robot, np.random.default_rng(7401), 1)[0])
    assert len(robot.ik_all(T)) >= 1
    assert not hasattr(solver_of(robot), "_ik_all_one")


def test_a_fallback_answer_is_the_numpy_paths(monkeypatch):
    """nearby_one leaves the call to ik_all's numpy steps (here every call: a bound of 1e-30)."""
    robot = arm("ur5_cal", 7500)
    with monkeypatch.context() as m:  # the single call built with MATCH_TOL 1e-30: FALLBACK
        m.setattr(all_solutions, "MATCH_TOL", 1e-30)
        one = single_call(robot)
    assert callable(one)
    rng = np.random.default_rng(7501)
    for q in in_limits(robot, rng, 4):
        T = robot.fk(q)
        assert one(T) is None
        got = robot.ik_all(T)
        want = without_single_call(monkeypatch, robot, T)
        assert len(got) == len(want) >= 1
        assert np.abs(np.array(got) - np.array(want)).max() < 1e-9
        check_solutions(robot, got, T, q)


def test_the_precompiled_signature_is_the_one_used():
    """No silent compilation: single calls, with and without q0, need no new overload."""
    from robokin.ik.analytic import _nearby_kernels as K

    before = len(K.nearby_one.signatures)
    assert before >= 1
    for key in ("ur5_cal", "puma560_cal"):
        robot = arm(key, 7600 + len(key))
        q = in_limits(robot, np.random.default_rng(7601), 2)
        robot.ik_all(robot.fk(q[0]))
        robot.ik_all(robot.fk(q[0]), q0=q[1])
    assert len(K.nearby_one.signatures) == before
