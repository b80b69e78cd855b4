"""The compiled closed forms give what the numpy solvers give: solve_batch and ik_all.

Reference: the numpy solvers themselves (robokin.ik.analytic, each tested
against brute-force searches elsewhere), run with the compiled path switched
off, on the same targets: random ones, singular ones, unreachable ones.
"""

from __future__ import annotations

import sys
from dataclasses import replace

import numpy as np
import pytest
from ik_reference import random_table

import robokin
from robokin.errors import TargetError
from robokin.ik import all_solutions
from robokin.ik.analytic import compiled, solver_for

pytest.importorskip("numba")

ARMS = ("ur5", "puma560", "stanford", "anthropomorphic_6r")
STRUCTURES = ("ur_parallel", "elbow_spherical_wrist", "stanford", "general_spherical_wrist")


@pytest.fixture(scope="module", autouse=True)
def warm_kernel():
    """Compile (or load) the kernel once, so that the compiled path is the one tested."""
    robot = robokin.load("ur5")
    packed = compiled.compiled_for(all_solutions.solver_of(robot), robot)
    packed.solve_batch(robot.fk(np.zeros(6))[None])  # the batch entry
    packed.ik_all(robot.fk(np.zeros(6)), None)  # the single call's entry
    compiled.kernel(compiled.LABEL_ROWS)(
        np.zeros((1, 6)), packed.F, packed.flags, np.empty(1, dtype=np.int64)
    )
    for entry in (compiled.ENTRY, compiled.ONE, compiled.LABEL_ROWS):
        assert compiled.ready(1, entry), f"{entry}'s cache is not warm after compiling it"


@pytest.fixture
def calls(monkeypatch):
    """The number of kernel calls (the compiled path was taken)."""
    count = [0]

    def counting(real):
        def counted(*args):
            count[0] += 1
            return real(*args)

        return counted

    entries = {e: counting(compiled.kernel(e)) for e in (compiled.ENTRY, compiled.ONE)}
    monkeypatch.setattr(compiled, "_KERNEL", entries)
    return count


def numpy_ik_all(monkeypatch, robot, T, **kw):
    with monkeypatch.context() as m:
        m.setattr(all_solutions, "_compiled_ik_all", lambda *a: None)
        m.setattr(compiled, "compiled_batch", lambda *a: None)  # its solve_batch too
        return robokin.ik.ik_all(robot, T, **kw)


def numpy_batch(monkeypatch, solver, Ts):
    with monkeypatch.context() as m:
        m.setattr(compiled, "compiled_batch", lambda *a: None)
        return solver.solve_batch(Ts)


def targets(robot, rng, n=40):
    """FK of n random q, then 6 singular ones (wrist aligned or flipped, elbow stretched)."""
    Q = rng.uniform(robot.lower, robot.upper, (n, robot.nq))
    special = Q[:6].copy()
    special[0, 4], special[1, 4], special[2, 4] = 0.0, 1e-8, np.pi  # wrist
    special[3, 2], special[4, 2] = 0.0, np.pi  # elbow
    special[5, 1:] = 0.0
    return robot.fk_batch(np.clip(np.vstack([Q, special]), robot.lower, robot.upper))


def wrapped(d):
    return np.mod(d + np.pi, 2 * np.pi) - np.pi


def distinct_mod_2pi(Q):
    out = []
    for q in Q:
        if all(np.abs(wrapped(q - p)).max() > 1e-7 for p in out):
            out.append(q)
    return out


def assert_same_batch(a, b, exact=None):
    """Equal flags and q on the targets ``exact`` (default all).

    On the others (singular targets) the same solutions modulo 2 pi, within 1e-6:
    a q5 one rounding away from +-pi wraps to either end of its range, in either
    solver (a 2 pi copy is then kept as a second branch), and a double root (the
    stretched elbow) has only ~8 digits in either (both pass the 1e-9 FK check).
    """
    (Qa, oka), (Qb, okb) = a, b
    exact = np.arange(len(oka)) if exact is None else exact
    assert np.array_equal(oka[exact], okb[exact])
    assert np.abs(Qa[exact] - Qb[exact]).max() < 1e-9
    for t in np.setdiff1d(np.arange(len(oka)), exact):
        A, B = distinct_mod_2pi(Qa[t][oka[t]]), distinct_mod_2pi(Qb[t][okb[t]])
        assert len(A) == len(B)
        assert all(min(np.abs(wrapped(x - y)).max() for y in B) < 1e-6 for x in A)


def assert_same_solutions(a, b, exact=True):
    """Same structure, labels and q.

    Where not ``exact`` (a singular target), q as in assert_same_batch's singular
    case, and labels only from the same set: on a singular configuration the two
    branches meet, and the sign test that names them is decided by rounding.
    """
    assert type(a) is all_solutions.Solutions and a.structure == b.structure
    assert len(a) == len(b)
    assert a.labels == b.labels if exact else set(a.labels) <= set(compiled.LABELS) | {None}
    for x, y in zip(a, b, strict=True):
        assert np.abs(x - y).max() < 1e-9 if exact else np.abs(wrapped(x - y)).max() < 1e-6


@pytest.mark.parametrize("name", ARMS)
def test_batch_equals_the_numpy_solver_on_catalog_arms(name, rng, monkeypatch, calls):
    robot = robokin.load(name)
    s = solver_for(robot)
    Ts = targets(robot, rng)
    far = Ts[:1].copy()
    far[0, :3, 3] += 5.0  # beyond reach
    Ts = np.concatenate([Ts, far])
    got = s.solve_batch(Ts)
    assert calls[0] == 1
    assert got[1].any() and not got[1][-1].any()
    random = np.r_[np.arange(40), len(Ts) - 1]
    assert_same_batch(got, numpy_batch(monkeypatch, s, Ts), exact=random)


@pytest.mark.parametrize("structure", STRUCTURES)
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_batch_equals_the_numpy_solver_on_random_tables(structure, seed, monkeypatch):
    rng = np.random.default_rng(seed)
    table = random_table(rng, structure)
    s = solver_for(table)
    assert s is not None and s.structure == structure
    packed = compiled.compiled_for(s)
    if packed is None:  # a layout the kernel does not cover (skew axes 1, 2)
        assert structure == "general_spherical_wrist" and s.position.kind == "skew"
        return
    robot = robokin.load(table)
    Ts = targets(robot, rng)
    got = packed.solve_batch(np.ascontiguousarray(Ts))
    assert_same_batch(got, numpy_batch(monkeypatch, s, Ts), exact=np.arange(40))


@pytest.mark.parametrize(("field", "kind"), [("alpha", "parallel"), ("a", "intersect")])
def test_batch_equals_the_numpy_solver_for_axes_1_2_parallel_or_meeting(field, kind, monkeypatch):
    """general_spherical_wrist with Pieper's two special cases (the equation in q3 alone)."""
    rng = np.random.default_rng(7)
    table = random_table(rng, "general_spherical_wrist")
    rows = list(table.rows)
    rows[0] = replace(rows[0], **{field: 0.0})
    table = table.with_rows(rows)
    s = solver_for(table)
    assert s.structure == "general_spherical_wrist" and s.position.kind == kind
    robot = robokin.load(table)
    Ts = np.ascontiguousarray(targets(robot, rng))
    got = compiled.compiled_for(s).solve_batch(Ts)
    assert got[1].sum() > len(Ts)
    assert_same_batch(got, numpy_batch(monkeypatch, s, Ts), exact=np.arange(40))


@pytest.mark.parametrize("name", ARMS)
def test_ik_all_equals_the_numpy_path(name, rng, monkeypatch, calls):
    robot = robokin.load(name)
    Ts = targets(robot, rng, n=30)
    q0s = rng.uniform(robot.lower, robot.upper, (len(Ts), robot.nq))
    for k, T in enumerate(Ts):
        exact = k < 30
        assert_same_solutions(robot.ik_all(T), numpy_ik_all(monkeypatch, robot, T), exact)
        q0 = q0s[k]
        assert_same_solutions(
            robokin.ik.ik_all(robot, T, q0=q0), numpy_ik_all(monkeypatch, robot, T, q0=q0), exact
        )
    assert calls[0] == 2 * len(Ts)


def test_ik_all_on_a_random_ur_type_and_a_list_target(rng, monkeypatch, calls):
    robot = robokin.load(random_table(rng, "ur_parallel"))
    T = robot.fk(rng.uniform(robot.lower, robot.upper))
    got = robot.ik_all(T.tolist())
    assert calls[0] == 1 and got
    assert all(label is not None for label in got.labels)
    assert_same_solutions(got, numpy_ik_all(monkeypatch, robot, T))


@pytest.mark.parametrize(
    "make",
    [
        lambda T: T,
        lambda T: np.asfortranarray(T),  # another layout: copied first
        lambda T: np.pad(T, 1)[1:-1, 1:-1],  # a strided view
        lambda T: (lambda R: (R.setflags(write=False), R)[1])(T.copy()),  # read-only
        lambda T: T.astype(np.longdouble),  # another dtype
        lambda T: T.view(np.matrix),  # a subclass
        lambda T: T.tolist(),
    ],
)
def test_the_single_calls_entry_takes_any_array_it_is_given(make, monkeypatch):
    """The compiled entry reads its arguments unchecked: every other T is made one first."""
    robot = robokin.load("puma560")
    T = robot.fk(np.array([0.3, -0.5, 0.4, 0.2, 0.6, -0.1]))
    given = make(T.copy())
    got = robot.ik_all(given)
    want = numpy_ik_all(monkeypatch, robot, np.array(given, dtype=float))
    assert len(got) == 2  # (the others are outside the limits)
    assert_same_solutions(got, want)
    assert np.array_equal(np.array(given, dtype=float), np.array(make(T.copy()), dtype=float))


def test_copies_and_free_joints_give_the_numpy_paths_answers(rng, monkeypatch, calls):
    robot = robokin.load("ur5")
    T = robot.fk(rng.uniform(-1, 1, 6))
    got = robokin.ik.ik_all(robot, T, copies=True)
    assert calls[0] == 1  # the batch kernel, for the one copy per branch
    want = numpy_ik_all(monkeypatch, robot, T, copies=True)
    assert len(got) > 8 and got.labels == want.labels
    assert np.abs(np.array(got) - np.array(want)).max() < 1e-9
    panda = robokin.load("panda")
    q = np.array([0.1, -0.3, 0.2, -2.0, 0.1, 1.8, 0.5])
    got = robokin.ik.ik_all(panda, panda.fk(q), free={6: 0.5})
    assert calls[0] == 1  # the held joint's solver is a reversed arm: no kernel
    assert_same_solutions(got, numpy_ik_all(monkeypatch, panda, panda.fk(q), free={6: 0.5}))


def test_the_numpy_engine_never_takes_the_kernel(rng, monkeypatch, calls):
    robot = robokin.load("ur5")
    T = robot.fk(rng.uniform(robot.lower, robot.upper))
    got = robokin.ik.ik_all(robot, T, engine="numpy")
    assert calls[0] == 0
    assert_same_solutions(got, numpy_ik_all(monkeypatch, robot, T))
    with pytest.raises(robokin.RobokinError, match="engine"):
        robokin.ik.ik_all(robot, T, engine="fortran")


def test_a_cold_cache_answers_with_numpy(rng, monkeypatch, calls):
    monkeypatch.setattr(all_solutions, "_READY", [])
    monkeypatch.setattr(compiled.jit, "cache_warm", lambda module, function: False)
    robot = robokin.load("puma560")
    T = robot.fk(rng.uniform(robot.lower, robot.upper))
    assert robot.ik_all(T)
    s = solver_for(robot)
    s.solve_batch(np.repeat(T[None], 10, axis=0))
    assert calls[0] == 0


@pytest.mark.parametrize(
    "change",
    [
        lambda T: T.__setitem__((0, 0), np.nan),
        lambda T: T.__setitem__((3, 3), 2.0),
        lambda T: T.__setitem__((0, 1), 0.3),
        lambda T: T.__setitem__((0, 3), 2e6),
        lambda T: T.__setitem__((slice(0, 3), 0), -T[:3, 0]),
    ],
)
def test_bad_targets_raise_the_numpy_paths_error(change, monkeypatch):
    robot = robokin.load("ur5")
    T = robot.fk(np.full(6, 0.3))
    change(T)
    with pytest.raises(TargetError) as fast:
        robot.ik_all(T)
    with pytest.raises(TargetError) as slow:
        numpy_ik_all(monkeypatch, robot, T)
    assert str(fast.value) == str(slow.value)


def test_a_changed_geometry_is_seen(rng, monkeypatch):
    """The comparison can fail: the kernel run on a wrong axis gives other answers."""
    robot = robokin.load("ur5")
    s = solver_for(robot)
    packed = compiled.compiled_for(s)
    Ts = np.ascontiguousarray(targets(robot, rng, n=10))
    from robokin.ik.analytic import _compiled_kernels as L

    wrong = compiled.CompiledClosedForm(s, packed.F.copy(), packed.flags)
    wrong.F[L.O_S + L.U_DELTA] += 1e-3  # the height of axes 5, 6 above axis 1, by 1 mm
    with pytest.raises(AssertionError):
        assert_same_batch(wrong.solve_batch(Ts), numpy_batch(monkeypatch, s, Ts), np.arange(10))


def test_the_kept_entry_is_not_pickled_and_threads_share_it(rng, calls):
    """robot.ik_all keeps its compiled entry on the robot: a pickled robot rebuilds it, and
    threads calling one robot at once (the kernel releases the GIL) get the serial answers."""
    import pickle
    from concurrent.futures import ThreadPoolExecutor

    robot = robokin.load("ur5")
    Ts = targets(robot, rng, n=60)[:60]
    serial = [robot.ik_all(T) for T in Ts]
    assert "_ik_all_one" in vars(robot) and calls[0] == len(Ts)
    again = pickle.loads(pickle.dumps(robot))
    assert "_ik_all_one" not in vars(again)
    for T, want in zip(Ts[:5], serial, strict=False):
        assert_same_solutions(again.ik_all(T), want)
    with ThreadPoolExecutor(max_workers=4) as pool:
        for _ in range(3):
            got = list(pool.map(robot.ik_all, Ts))
            for a, b in zip(got, serial, strict=True):
                assert_same_solutions(a, b)


def test_labels_read_later_name_the_solutions_then(rng, monkeypatch):
    """The single call names its branches when ``labels`` is first read, for the list then."""
    import copy
    import pickle

    robot = robokin.load("ur5")
    T = robot.fk(rng.uniform(-1, 1, 6))
    want = numpy_ik_all(monkeypatch, robot, T)
    got = robot.ik_all(T)
    assert got._labels is None  # not named yet: the call did not pay for it
    assert_same_solutions(got, want)
    popped = robot.ik_all(T)
    popped.pop(0)
    assert popped.labels == want.labels[1:]
    fresh = robot.ik_all(T)
    for back in (copy.copy(fresh), copy.deepcopy(fresh), pickle.loads(pickle.dumps(fresh))):
        assert type(back) is all_solutions.Solutions and back.labels == want.labels
        assert all(np.array_equal(x, y) for x, y in zip(back, fresh, strict=True))
    # the numpy labels answer when the label kernel's cache is cold
    cold = compiled.CompiledClosedForm(
        *(lambda p: (p.solver, p.F, p.flags))(compiled.compiled_for(solver_for(robot), robot))
    )
    monkeypatch.setattr(compiled, "ready", lambda rows, entry=compiled.ENTRY: False)
    qs = [q.copy() for q in want]
    assert cold.labeller()(qs) == want.labels


def test_threads_calling_one_robot_get_their_own_answers(rng, monkeypatch):
    """The single call's one buffer per robot is safe across threads (the kernel keeps the GIL)."""
    from concurrent.futures import ThreadPoolExecutor

    robot = robokin.load("ur5")
    Ts = robot.fk_batch(rng.uniform(robot.lower, robot.upper, (40, 6)))
    q0s = rng.uniform(robot.lower, robot.upper, (len(Ts), 6))
    want = [numpy_ik_all(monkeypatch, robot, T, q0=q0) for T, q0 in zip(Ts, q0s, strict=True)]
    want_plain = [numpy_ik_all(monkeypatch, robot, T) for T in Ts]

    def job(k):
        return robokin.ik.ik_all(robot, Ts[k], q0=q0s[k]), robot.ik_all(Ts[k])

    switch = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)  # threads switch between almost any two bytecodes
    try:
        with ThreadPoolExecutor(max_workers=4) as pool:
            got = list(pool.map(job, list(range(len(Ts))) * 5))
    finally:
        sys.setswitchinterval(switch)
    for k, (near, plain) in enumerate(got):
        k %= len(Ts)
        assert_same_solutions(near, want[k])
        assert_same_solutions(plain, want_plain[k])


def test_the_kernels_atan2_is_libms_to_rounding(rng):
    """_atan2 (through atan) against math.atan2: random pairs, the axes, signed zeros."""
    import math

    from robokin.ik.analytic._compiled_kernels import _atan2

    pairs = rng.uniform(-3, 3, (20_000, 2)).tolist()
    pairs += [(y, x) for y in (0.0, -0.0, 1.0, -1.0, 1e-300) for x in (0.0, -0.0, 1.0, -1.0)]
    pairs += [(1.0, 1.0), (-1.0, -1.0), (1e-300, -1.0), (-1e-300, -1.0), (2.0, 1e-300)]
    for y, x in pairs:
        got, want = _atan2(y, x), math.atan2(y, x)
        assert abs(got - want) <= 1e-15, (y, x, got, want)
        assert math.copysign(1.0, got) == math.copysign(1.0, want), (y, x, got, want)
