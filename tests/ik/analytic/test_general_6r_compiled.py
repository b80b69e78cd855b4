"""The compiled general 6R elimination gives what the numpy one (LAPACK's QZ) gives.

Reference: the numpy path itself (``GeneralSixR.qz_roots``, and ``ik_all`` with
``engine="numpy"``, both tested against a 256-start numerical search in
test_general_6r), on the same seeded targets of calibrated catalog arms (every
DH parameter moved by up to 1e-3) and random general 6R arms; Pinocchio's FK.
"""

from __future__ import annotations

import numpy as np
import pytest
from ik_reference import dedupe_mod_2pi, wrapped
from test_calibrated_arms import perturbed
from test_general_6r import general_table, in_limits
from test_nearby_compiled import count_single_calls

import robokin
from robokin import jit
from robokin.ik import all_solutions
from robokin.ik.all_solutions import solver_of
from robokin.ik.analytic import general6r
from robokin.ik.analytic.detect import lines_of_robot
from robokin.ik.analytic.general6r import GeneralSixR

pytest.importorskip("numba")


@pytest.fixture(scope="module", autouse=True)
def warm_kernels():
    """Compile (or load) the kernels once, so that the compiled path is the one tested."""
    general6r.compile_kernels()
    for entry in ("general_candidates", "polish_rows"):
        assert jit.cache_warm(jit.GENERAL_6R_KERNELS, entry), entry


def arms():
    rng = np.random.default_rng(7100)
    out = [perturbed(name, rng) for name in ("puma560", "ur5", "anthropomorphic_6r")]
    return out + [robokin.load(general_table(rng)) for _ in range(2)]


def solutions(Q, real, err):
    """The distinct (mod 2 pi) roots with FK error below 1e-10, per target."""
    return [dedupe_mod_2pi(Q[n][real[n] & (err[n] < 1e-10)], 1e-7) for n in range(len(Q))]


def same_set(A, B) -> bool:
    return len(A) == len(B) and all(
        len(B) and np.abs(wrapped(np.asarray(B) - a)).max(axis=1).min() < 1e-7 for a in A
    )


@pytest.mark.parametrize("k", range(5))
def test_compiled_roots_are_the_qz_roots(k):
    robot = arms()[k]
    general = GeneralSixR(robot.name, lines_of_robot(robot))
    rng = np.random.default_rng(7200 + k)
    Q = in_limits(robot, rng, 40)
    Ts = robot.fk_batch(Q)
    Qc, rc, ec, declined = general.compiled_roots(Ts)
    assert len(declined) == 0
    fast, slow = solutions(Qc, rc, ec), solutions(*general.qz_roots(Ts))
    for n in range(len(Ts)):
        assert same_set(fast[n], slow[n]), n
        assert any(np.abs(wrapped(s - Q[n])).max() < 1e-7 for s in fast[n])
        if len(fast[n]):
            assert np.abs(robot.fk_batch(np.asarray(fast[n])) - Ts[n]).max() < 1e-10


@pytest.mark.parametrize("k", range(5))
def test_a_single_ik_all_call_matches_the_numpy_path(k, monkeypatch):
    """robot.ik_all(T) (compiled kernels) against ik_all(engine="numpy"), labels included."""
    robot = arms()[k]
    solver_of(robot)  # built first: its self-check runs the elimination too
    calls = [0]
    real = general6r.GeneralSixR.compiled_roots

    def counted(self, Ts):
        calls[0] += 1
        return real(self, Ts)

    monkeypatch.setattr(general6r.GeneralSixR, "compiled_roots", counted)
    count_single_calls(monkeypatch, calls)  # or the calibrated arms' single call
    rng = np.random.default_rng(7300 + k)
    for q in in_limits(robot, rng, 6):
        T = robot.fk(q)
        before = calls[0]
        fast = robot.ik_all(T)
        assert calls[0] == before + 1  # the compiled elimination (or nearby_one) answered
        slow = all_solutions.ik_all(robot, T, engine="numpy")
        assert calls[0] == before + 1  # ... and never for engine="numpy"
        assert same_set(list(fast), list(slow))
        assert sorted(map(str, fast.labels)) == sorted(map(str, slow.labels))
        assert any(np.abs(wrapped(s - q)).max() < 1e-7 for s in fast)
        for s in fast:
            assert np.abs(robot.fk(s) - T).max() < 1e-10
            assert np.all((s >= robot.lower) & (s <= robot.upper))


def test_numpy_only_keeps_the_solver_off_the_kernels(monkeypatch):
    robot = arms()[0]
    assert solver_of(robot).structure.startswith("near_")

    def refuse(*args, **kwargs):
        raise AssertionError("a kernel ran inside jit.numpy_only()")

    monkeypatch.setattr(general6r.GeneralSixR, "compiled_roots", refuse)
    with jit.numpy_only():
        assert not jit.use_numba(10**9, 1, 1, jit.GENERAL_6R_KERNELS, "general_candidates")
        solver_of(robot).solve_chunk(robot.fk_batch(np.zeros((1, 6))))
    assert jit.use_numba(1, 1, 10**9, jit.GENERAL_6R_KERNELS, "general_candidates")


@pytest.mark.parametrize("name", ["ur5", "puma560", "stanford", "puma560_moved", "general"])
def test_compiled_checks_of_solve_chunk_match_numpy(name, monkeypatch):
    """solve_chunk's checks after the candidates (finish_pose) against the numpy ones."""
    rng = np.random.default_rng(7400 + len(name))
    if name == "general":
        robot = robokin.load(general_table(rng))
    elif name.endswith("_moved"):
        robot = perturbed(name.removesuffix("_moved"), rng)
    else:
        robot = robokin.load(name)
    solver = solver_of(robot)
    Q = in_limits(robot, rng, 30)
    Ts = robot.fk_batch(Q)
    Ts[-3:, :3, 3] *= 50.0  # unreachable: every candidate dropped
    calls = [0]
    real = type(solver)._finish_compiled

    def counted(self, *args):
        calls[0] += 1
        return real(self, *args)

    monkeypatch.setattr(type(solver), "_finish_compiled", counted)
    fast = solver.solve_chunk(Ts)
    assert calls[0] == 1
    with jit.numpy_only():
        slow = solver.solve_chunk(Ts)
    assert calls[0] == 1
    for n in range(len(Ts)):  # the same set (candidate order: the sharpest copy first)
        A, B = fast[0][n][fast[1][n]], slow[0][n][slow[1][n]]
        assert len(A) == len(B) and all(np.abs(B - a).max(axis=1).min() < 1e-9 for a in A), n
        assert not np.any(fast[0][n][~fast[1][n]])  # dropped entries are 0
    assert not fast[1][-3:].any() and fast[1][:-3].any(axis=1).all()


@pytest.mark.parametrize("seed", [0, 1])
def test_compiled_skew_spherical_wrist_candidates_match_numpy(seed):
    """A calibrated PUMA's idealised twin (axes 1, 2 skew): decoupled_skew against numpy."""
    rng = np.random.default_rng(7500 + seed)
    robot = perturbed("puma560", rng)
    inner = solver_of(robot).inner
    assert inner.structure == "general_spherical_wrist" and inner.skew_packed() is not None
    Q = in_limits(robot, rng, 40)
    Ts = robot.fk_batch(Q)
    Ts[-2:, :3, 3] *= 50.0  # unreachable
    fast = inner._candidates(Ts)
    with jit.numpy_only():
        slow = inner._candidates(Ts)
    np.testing.assert_array_equal(fast[1], slow[1])
    # rounding only: 3e-8 rad seen at q5 ~ 2e-3 (q4, q6 ill-conditioned near an aligned wrist)
    np.testing.assert_allclose(fast[0][fast[1]], slow[0][slow[1]], atol=1e-6)
    assert np.median(np.abs(fast[0][fast[1]] - slow[0][slow[1]])) < 1e-9
    # the twin may have no real candidate near the edge of the workspace (the elimination's)
    assert not fast[1][-2:].any() and fast[1][:-2].any(axis=1).mean() > 0.9


@pytest.mark.parametrize("name", ["ur5", "puma560", "ur5_moved", "puma560_moved"])
def test_compiled_branch_labels_match_numpy(name):
    from robokin.ik.analytic.labels import labels

    rng = np.random.default_rng(7600 + len(name))
    robot = perturbed(name.removesuffix("_moved"), rng) if "_moved" in name else robokin.load(name)
    solver = solver_of(robot)
    Q = in_limits(robot, rng, 200)
    fast = labels(solver, Q)
    with jit.numpy_only():
        slow = labels(solver, Q)
    assert fast == slow and None not in fast
    assert len(set(fast)) == 8  # every branch name occurs: the test sees all three bits


def test_a_target_the_kernel_declines_is_solved_by_qz(monkeypatch):
    """status 1 (dggev failed): that target's roots come from the numpy QZ path."""
    from robokin.ik.analytic import _general6r_kernels as G

    robot = arms()[0]
    general = GeneralSixR(robot.name, lines_of_robot(robot))
    rng = np.random.default_rng(7700)
    Q = in_limits(robot, rng, 3)
    Ts = robot.fk_batch(Q)
    real = G.general_candidates

    def failing_first(*args):
        real(*args)
        Qo, ok, err, status = args[-4:]
        status[0], Qo[0], err[0] = 1, np.nan, -1.0  # what a failed call leaves: garbage

    monkeypatch.setattr(G, "general_candidates", failing_first)
    Qc, rc, ec, declined = general.compiled_roots(Ts)
    np.testing.assert_array_equal(declined, [0])
    fast, slow = solutions(Qc, rc, ec), solutions(*general.qz_roots(Ts))
    for n in range(len(Ts)):
        assert same_set(fast[n], slow[n])
        assert any(np.abs(wrapped(s - Q[n])).max() < 1e-7 for s in fast[n])


@pytest.mark.parametrize("name", ["ur5", "puma560_moved"])
def test_ik_all_numpy_engine_runs_no_kernel(name, monkeypatch):
    """engine="numpy" (the command line's single query) runs no kernel, labels included.

    Every cache is reported warm, so each use_numba question outside numpy_only
    would say yes; the general 6R labels' kernel cost `robokin ik ur5 --all`
    0.6 s of its 1.2 s (importing numba, scipy's LAPACK and loading the kernel).
    """
    rng = np.random.default_rng(7500 + len(name))
    robot = perturbed("puma560", rng) if name.endswith("_moved") else robokin.load(name)
    T = robot.fk(in_limits(robot, rng, 1)[0])
    said_yes = []
    real = jit.use_numba

    def spy(rows, warm_min, cold_min, module, function):
        answer = real(rows, warm_min, cold_min, module, function)
        if answer:
            said_yes.append(function)
        return answer

    monkeypatch.setattr(jit, "cache_warm", lambda module, function: True)
    monkeypatch.setattr(jit, "available", lambda: True)
    monkeypatch.setattr(jit, "use_numba", spy)
    assert spy(1, 1, 10**9, jit.GENERAL_6R_KERNELS, "spatial_labels")  # the spy can see a yes
    said_yes.clear()
    sols = all_solutions.ik_all(robot, T, engine="numpy")
    assert len(sols) >= 1 and said_yes == [], said_yes
