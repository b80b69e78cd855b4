"""The calibrated arms' compiled candidates (``near_<structure>``) give what the numpy path gives.

Reference: the numpy path itself (``Nearby.numpy_candidates``, run inside
``jit.numpy_only()``, and ``ik_all(engine="numpy")``), which test_calibrated_arms
and test_general_6r hold to a 256-start numerical search; here also the union of
that search (ik_reference) on the compiled path, and Pinocchio's FK (``robot.fk``).
Arms: catalog arms with every DH parameter moved, by +-1e-3 exactly (as
scripts/bench_ik_peers.py builds ``puma560_cal``) or by up to 1e-3.
"""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest
from ik_reference import check_against_the_references, wrapped
from test_calibrated_arms import perturbed
from test_general_6r import in_limits

import robokin
from robokin import jit
from robokin.catalog import load_table
from robokin.ik import all_solutions
from robokin.ik.all_solutions import solver_of
from robokin.ik.analytic import general6r, nearby, nearby_single
from robokin.ik.analytic.general6r import GeneralSixR
from robokin.ik.analytic.nearby import Nearby
from robokin.ik.analytic.reverse import Reversed, reversed_lines

pytest.importorskip("numba")


@pytest.fixture(scope="module", autouse=True)
def warm_kernels():
    """Compile (or load) the kernels once, so that the compiled path is the one tested."""
    from robokin.ik.analytic.compiled import compiled_for

    general6r.compile_kernels()
    nearby.compile_kernels()
    ur5 = robokin.load("ur5")
    compiled_for(solver_of(ur5)).solve_batch(ur5.fk_batch(np.zeros((1, 6))))
    assert jit.cache_warm(jit.NEARBY_KERNELS, "nearby_candidates")
    warm_single_call()


def warm_single_call():
    """Compile (or load) the single call's kernel (nearby_one), as the precompile step does."""
    for name in ("ur5", "puma560"):  # the closed-form twin, the skew (decoupled_skew) twin
        robot = calibrated(name, np.random.default_rng(0))
        nearby_single.compile_kernels(robot, solver_of(robot))
    assert nearby_single.ready()


def calibrated(name, rng):
    """The catalog arm with every DH parameter moved by +-1e-3 (bench_ik_peers' ``_cal``)."""
    table = load_table(name)
    rows = []
    for row in table.rows:
        s = rng.choice([-1.0, 1.0], 4) * 1e-3
        moved = dict(alpha=row.alpha + s[0], a=row.a + s[1], d=row.d + s[2], theta=row.theta + s[3])
        rows.append(dataclasses.replace(row, **moved))
    return robokin.load(dataclasses.replace(table.with_rows(rows), name=f"{name}_cal"))


ARMS = ["ur5_cal", "ur5_moved", "puma560_cal", "anthropomorphic_6r_moved"]


def arm(key, seed):
    rng = np.random.default_rng(seed)
    name, _, how = key.rpartition("_")
    return calibrated(name, rng) if how == "cal" else perturbed(name, rng)


def counting(monkeypatch):
    """Count the compiled path's calls (Nearby.compiled_candidates, and the single call)."""
    calls = [0]
    real = Nearby.compiled_candidates

    def counted(self, Ts, packed):
        calls[0] += 1
        return real(self, Ts, packed)

    monkeypatch.setattr(Nearby, "compiled_candidates", counted)
    return count_single_calls(monkeypatch, calls)


def count_single_calls(monkeypatch, calls):
    """calls[0] += 1 on each single call robot.ik_all(T) of a calibrated arm (nearby_one)."""
    real_single = nearby_single.single

    def single(solver, robot, make):  # robot.ik_all(T): nearby_one, one kernel call
        one = real_single(solver, robot, make)
        if not one:
            return one

        def counted_one(T, q0=None):
            calls[0] += 1
            return one(T, q0)

        return counted_one

    monkeypatch.setattr(nearby_single, "single", single)
    return calls


def same_rows(A, B, tol=1e-9) -> bool:
    """The same set of rows (modulo 2 pi) within tol."""
    A, B = np.asarray(A).reshape(-1, 6), np.asarray(B).reshape(-1, 6)
    if len(A) != len(B):
        return False
    return all(np.abs(wrapped(B - a)).max(axis=1).min() < tol for a in A)


def check_solutions(robot, S, T, q):
    assert any(np.abs(wrapped(s - q)).max() < 1e-7 for s in S)
    for s in S:
        assert np.abs(robot.fk(s) - T).max() < 1e-10
        assert np.all((s >= robot.lower) & (s <= robot.upper))


@pytest.mark.parametrize("key", ARMS)
def test_solve_batch_matches_the_numpy_path(key, monkeypatch):
    robot = arm(key, 8100 + len(key))
    solver = solver_of(robot)
    assert isinstance(solver, Nearby) and solver.general is not None
    rng = np.random.default_rng(8200 + len(key))
    Q = in_limits(robot, rng, 60)
    Ts = robot.fk_batch(Q)
    Ts[-2:, :3, 3] *= 50.0  # unreachable: every candidate dropped
    calls = counting(monkeypatch)
    fast, ok = solver.solve_batch(Ts)
    assert calls[0] == 1
    with jit.numpy_only():
        slow, ok_slow = solver.solve_batch(Ts)
    assert calls[0] == 1  # numpy_only: the kernels never ran
    assert not ok[-2:].any()
    for n in range(len(Ts) - 2):
        assert same_rows(fast[n][ok[n]], slow[n][ok_slow[n]]), n
        check_solutions(robot, fast[n][ok[n]], Ts[n], Q[n])
    assert not np.any(fast[~ok])  # dropped entries are 0


def converged(robot, Q, ok, T):
    """The candidates (K, 6) flagged valid whose FK is within 1e-9 of T."""
    Q = Q[ok]
    if not len(Q):
        return Q
    with warnings.catch_warnings():  # a candidate outside the limits: no warning
        warnings.simplefilter("ignore")
        return Q[np.abs(robot.fk_batch(Q) - T).max(axis=(1, 2)) < 1e-9]


def same_multiset(A, B, tol=1e-9) -> bool:
    """The same rows (modulo 2 pi) as often in A as in B."""
    left = list(np.asarray(B).reshape(-1, 6))
    if len(A) != len(left):
        return False
    for a in A:
        d = [np.abs(wrapped(b - a)).max() for b in left]
        if not d or min(d) >= tol:
            return False
        left.pop(int(np.argmin(d)))
    return True


def both_candidate_sets(solver, Ts):
    fast = solver.compiled_candidates(Ts, solver.kernel_ready(len(Ts)))
    with jit.numpy_only():
        slow = solver.numpy_candidates(Ts)
    return fast, slow


@pytest.mark.parametrize("key", ["ur5_cal", "puma560_cal", "backwards"])
def test_every_converged_candidate_is_the_numpy_paths(key):
    """Before the checks: the same converged candidates, as often (both sets and the join)."""
    robot = arm("ur5_cal" if key == "backwards" else key, 9000 + len(key))
    solver = solver_of(robot)
    if key == "backwards":
        lines = reversed_lines(solver.chain)
        general = Reversed(robot.name, solver.chain, GeneralSixR(robot.name, lines))
        solver = Nearby(robot.name, solver.chain, solver.inner, general)
    Ts = robot.fk_batch(in_limits(robot, np.random.default_rng(9100 + len(key)), 30))
    (Qf, okf), (Qs, oks) = both_candidate_sets(solver, Ts)
    assert Qf.shape == Qs.shape == (len(Ts), solver.branches, 6)
    for n in range(len(Ts)):
        A, B = converged(robot, Qf[n], okf[n], Ts[n]), converged(robot, Qs[n], oks[n], Ts[n])
        assert len(A) >= 1 and same_multiset(A, B), n
        # valid first, then the invalid ones (the order compact gives)
        assert not np.any(np.diff(okf[n].astype(int)) > 0)


@pytest.mark.parametrize("key", ARMS)
def test_single_ik_all_calls_match_the_numpy_engine(key, monkeypatch):
    """robot.ik_all(T) on the compiled candidates against ik_all(engine="numpy"), labels too."""
    robot = arm(key, 8300 + len(key))
    solver_of(robot)  # built first (its self-check)
    calls = counting(monkeypatch)
    rng = np.random.default_rng(8400 + len(key))
    for k, q in enumerate(in_limits(robot, rng, 8)):
        T = robot.fk(q)
        fast = robot.ik_all(T)
        assert calls[0] == k + 1
        slow = all_solutions.ik_all(robot, T, engine="numpy")
        assert calls[0] == k + 1
        assert same_rows(list(fast), list(slow))
        assert sorted(map(str, fast.labels)) == sorted(map(str, slow.labels))
        check_solutions(robot, fast, T, q)


@pytest.mark.parametrize("key", ["ur5_cal", "puma560_cal"])
def test_compiled_path_against_a_numerical_union(key, monkeypatch):
    """Every solution a 256-start numerical search finds, and only those (ik_reference)."""
    robot = arm(key, 8500 + len(key))
    calls = counting(monkeypatch)
    rng = np.random.default_rng(8600 + len(key))
    for q in in_limits(robot, rng, 3):
        check_against_the_references(robot, q, rng, union=True)
    assert calls[0] == 3


def test_elimination_on_the_arm_read_backwards_matches_numpy(monkeypatch):
    """A Nearby whose general solver is Reversed(GeneralSixR): the kernel's reverse flag."""
    robot = arm("ur5_cal", 8700)
    solver = solver_of(robot)
    general = Reversed(
        robot.name, solver.chain, GeneralSixR(robot.name, reversed_lines(solver.chain))
    )
    backwards = Nearby(robot.name, solver.chain, solver.inner, general)
    calls = counting(monkeypatch)
    rng = np.random.default_rng(8701)
    Q = in_limits(robot, rng, 30)
    Ts = robot.fk_batch(Q)
    fast, ok = backwards.solve_batch(Ts)
    with jit.numpy_only():
        slow, ok_slow = backwards.solve_batch(Ts)
    assert calls[0] == 1
    for n in range(len(Ts)):
        assert same_rows(fast[n][ok[n]], slow[n][ok_slow[n]]), n
        check_solutions(robot, fast[n][ok[n]], Ts[n], Q[n])


def test_precompile_signatures_are_the_ones_used():
    """A solve needs no type the precompile step did not compile: no silent compilation."""
    from robokin.ik.analytic import _general6r_kernels as G
    from robokin.ik.analytic import _nearby_kernels as K

    kernels = (K.nearby_candidates, G.general_candidates, G.finish_pose, G.polish_rows)
    general6r.compile_kernels()
    nearby.compile_kernels()
    before = [len(k.signatures) for k in kernels]
    robot = arm("ur5_cal", 8800)
    solver = solver_of(robot)
    Ts = robot.fk_batch(in_limits(robot, np.random.default_rng(8801), 3))
    solver.solve_batch(Ts)
    solver.solve_batch(Ts[0][None].copy())
    robot.ik_all(Ts[1])
    assert [len(k.signatures) for k in kernels] == before


def test_numpy_only_keeps_the_candidates_off_the_kernels(monkeypatch):
    robot = arm("ur5_cal", 8900)
    solver = solver_of(robot)

    def refuse(*args, **kwargs):
        raise AssertionError("a kernel ran inside jit.numpy_only()")

    monkeypatch.setattr(Nearby, "compiled_candidates", refuse)
    with jit.numpy_only():
        assert solver.kernel_ready(10**9) is None
        solver.solve_batch(robot.fk_batch(np.zeros((1, 6))))
        all_solutions.ik_all(robot, robot.fk(np.zeros(6)), engine="auto")
    assert solver.kernel_ready(1) is not None


def test_a_cold_cache_is_not_compiled_for_a_small_job(monkeypatch):
    """No silent compilation: with the kernel's cache cold the numpy join answers."""
    robot = arm("ur5_cal", 9200)
    solver = solver_of(robot)
    real = jit.cache_warm
    cold = lambda module, function: module != jit.NEARBY_KERNELS and real(module, function)  # noqa: E731
    monkeypatch.setattr(jit, "cache_warm", cold)
    calls = counting(monkeypatch)
    Q = in_limits(robot, np.random.default_rng(9201), 20)
    Ts = robot.fk_batch(Q)
    fast, ok = solver.solve_batch(Ts)
    assert calls[0] == 0 and solver.kernel_ready(len(Ts)) is None
    assert solver.kernel_ready(nearby.COLD_MIN) is not None  # a batch worth compiling
    for n in range(len(Ts)):
        check_solutions(robot, fast[n][ok[n]], Ts[n], Q[n])


@pytest.mark.parametrize("joint, values", [(4, (0.0, np.pi, -np.pi)), (2, (0.0,))])
def test_near_singular_targets_match_the_numpy_engine(joint, values, monkeypatch):
    """Calibrated UR5 with q5 near 0 or +-pi (wrist) or q3 near 0 (stretched elbow).

    Near a double root q is fixed only to about sqrt(eps) (the pose moves with
    the square of q's error: two solutions 1e-7 apart both have FK errors of
    1e-15): the sets are compared to SAME_TOL (1e-7, what makes two solutions
    one), each solution's FK to 1e-10. In a fresh venv on Debian's Python 3.11.2
    the compiled and the numpy answers at one such target were 1.07e-9 apart
    (FK errors 6e-15 and 4e-16), in this project's venv equal; not explained.
    """
    robot = arm("ur5_cal", 9300 + joint)
    calls = counting(monkeypatch)
    rng = np.random.default_rng(9400 + joint)
    for q in in_limits(robot, rng, 24):
        off = rng.choice([0.0, 1e-9, 1e-7, 1e-5, 1e-3]) * rng.choice([-1, 1])
        q[joint] = rng.choice(values) + off
        T = robot.fk(q)
        fast = robot.ik_all(T)
        slow = all_solutions.ik_all(robot, T, engine="numpy")
        assert len(fast) >= 1 and same_rows(list(fast), list(slow), all_solutions.SAME_TOL)
        for s in fast:
            assert np.abs(robot.fk(s) - T).max() < 1e-10
            assert np.all((s >= robot.lower) & (s <= robot.upper))
    assert calls[0] == 24
