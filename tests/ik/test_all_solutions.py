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


def same_mod_2pi(a, b, tol=1e-7):
    d = np.mod(np.asarray(a) - np.asarray(b) + np.pi, 2 * np.pi) - np.pi
    return bool(np.abs(d).max() < tol)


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


analytic = pytest.importorskip("robokin.ik.analytic", reason="closed-form solvers")


@pytest.mark.parametrize("name", ["planar_2r", "puma560", "ur5", "stanford", "anthropomorphic_6r"])
def test_every_closed_form_solution_hits_the_target_and_contains_the_generator(name):
    robot = robokin.load(name)
    rng = np.random.default_rng(21)
    task = "planar" if name == "planar_2r" else "pose"
    for q in robot.lower + rng.random((5, robot.nq)) * (robot.upper - robot.lower):
        T = robot.fk(q)
        sols = robot.ik_all(T, task=task)
        assert any(same_mod_2pi(s, q, 1e-6) for s in sols)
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


def test_ur5_gives_distinct_configurations_and_copies_on_request():
    robot = robokin.load("ur5")  # limits +-2 pi: 2^6 copies of each configuration
    rng = np.random.default_rng(31)
    for q in robot.lower + rng.random((4, 6)) * (robot.upper - robot.lower):
        T = robot.fk(q)
        sols = robot.ik_all(T)
        assert isinstance(sols, list) and 1 <= len(sols) <= 8
        assert all(np.abs(s).max() <= np.pi for s in sols)  # the copy in [-pi, pi]
        for i, a in enumerate(sols):
            assert not any(same_mod_2pi(a, b) for b in sols[i + 1 :])
        assert any(same_mod_2pi(s, q, 1e-6) for s in sols)
        every = all_solutions.ik_all(robot, T, copies=True)
        assert len(every) == 64 * len(sols) and len(every.labels) == len(every)
        for s, lab in zip(every, every.labels, strict=True):
            assert np.all((s >= robot.lower) & (s <= robot.upper))
            k = [j for j, a in enumerate(sols) if same_mod_2pi(a, s)]
            assert len(k) == 1 and sols.labels[k[0]] == lab


def test_q0_picks_the_nearest_copy_and_sorts_by_distance():
    robot = robokin.load("ur5")
    q = np.array([4.0, -1.0, 1.2, -4.5, 0.9, 5.0])  # angles outside [-pi, pi]
    T = robot.fk(q)
    plain = robot.ik_all(T)
    assert not any(np.abs(s - q).max() < 1e-6 for s in plain)  # its copy in [-pi, pi] instead
    near = all_solutions.ik_all(robot, T, q0=q)
    assert np.abs(near[0] - q).max() < 1e-6
    d = [np.linalg.norm(s - q) for s in near]
    assert d == sorted(d) and len(near) == len(plain)
    for s in near:  # each the copy nearest q0, joint by joint, among those in the limits
        for k in (-1, 1):
            other = s + 2 * np.pi * k
            inside = (other >= robot.lower) & (other <= robot.upper)
            assert np.all(~inside | (np.abs(other - q) >= np.abs(s - q)))


def test_planar_2r_elbow_labels_follow_the_reference():
    robot = robokin.load("planar_2r")  # axes along +z: elbow up is q2 < 0
    rng = np.random.default_rng(32)
    for q in rng.uniform(-3, 3, (10, 2)):
        sols = robot.ik_all(robot.fk(q), task="planar")
        for s, lab in zip(sols, sols.labels, strict=True):
            ref = [r for r in two_r_reference(*robot.fk(q)[:2, 3], 0.5, 0.3) if same_mod_2pi(r, s)]
            assert lab == ("up" if np.sin(ref[0][1]) < 0 else "down")


@pytest.mark.parametrize("name", ["puma560", "anthropomorphic_6r", "ur5"])
def test_six_axis_labels_name_each_branch_once(name):
    robot = robokin.load(name)
    rng = np.random.default_rng(33)
    for q in robot.lower + rng.random((20, 6)) * (robot.upper - robot.lower):
        sols = robot.ik_all(robot.fk(q))
        assert len(set(sols.labels)) == len(sols)
        for lab in sols.labels:
            shoulder, elbow, wrist = lab.split("-")
            assert shoulder in ("left", "right") and elbow in ("up", "down")
            assert wrist in ("flip", "noflip")


def test_puma_wrist_partner_has_the_other_wrist_label():
    robot = robokin.load("anthropomorphic_6r")  # no joint limits in the way of the partner
    rng = np.random.default_rng(34)
    for q in robot.lower + rng.random((10, 6)) * (robot.upper - robot.lower):
        sols = robot.ik_all(robot.fk(q))
        for s, lab in zip(sols, sols.labels, strict=True):
            partner = s + np.array([0, 0, 0, np.pi, 0, np.pi])
            partner[4] = -s[4]  # the other wrist of perpendicular axes 4, 5, 6
            k = [j for j, a in enumerate(sols) if same_mod_2pi(a, partner, 1e-6)]
            if k:
                other = sols.labels[k[0]]
                assert other[: other.rindex("-")] == lab[: lab.rindex("-")] and other != lab


def test_a_urdf_gets_the_closed_form_of_its_extracted_table():
    from robokin.extract import table_from_urdf
    from robokin.extract.example_robots import robots_dir

    path = robots_dir() / "ur_description/urdf/ur10_robot.urdf"
    urdf = robokin.load(str(path))
    table = robokin.load(table_from_urdf(path, base="world", tip="tool0"))
    assert all_solutions.solver_of(urdf).structure == "ur_parallel"
    rng = np.random.default_rng(35)
    for q in rng.uniform(-3, 3, (5, 6)):
        T = urdf.fk(q)
        assert np.abs(table.fk(q) - T).max() < 1e-12  # the same arm, the same q
        a, b = urdf.ik_all(T), table.ik_all(T)
        assert 1 <= len(a) <= 8 and len(a) == len(b) and a.labels == b.labels
        assert all(np.abs(x - y).max() < 1e-9 for x, y in zip(a, b, strict=True))
        assert any(same_mod_2pi(x, q, 1e-6) for x in a)
        for x in a:
            assert np.abs(urdf.fk(x) - T).max() < 1e-9


@pytest.mark.parametrize("q5", [1e-7, -1e-7, 3e-8, np.pi - 1e-7, -np.pi + 5e-8])
def test_ur5_near_the_wrist_singularity_keeps_its_solutions(q5):
    robot = robokin.load("ur5")
    rng = np.random.default_rng(36)
    for q in rng.uniform(-np.pi, np.pi, (20, 6)):
        q[4] = q5
        T = robot.fk(q)
        sols = robot.ik_all(T)
        # q6 is ill-conditioned there (|dq6| ~ 1e-16 / |sin q5|): 1e-6 is what T fixes
        assert any(same_mod_2pi(s, q, 1e-6) for s in sols)
        for s in sols:
            assert np.abs(robot.fk(s) - T).max() < 1e-10


def test_panda_free_joint_sweep_holds_the_joint_exactly():
    robot = robokin.load("panda")
    rng = np.random.default_rng(37)
    for q in robot.lower + rng.random((6, 7)) * (robot.upper - robot.lower):
        T = robot.fk(q)
        for value in (q[6], q[6] + 0.05):  # the generator's value, and a nearby one
            sols = all_solutions.ik_all(robot, T, free={6: value})
            if value == q[6]:
                assert any(np.abs(s - q).max() < 1e-9 for s in sols)
            for s in sols:
                assert s[6] == value  # held exactly, not solved for
                assert np.all((s >= robot.lower) & (s <= robot.upper))
                assert np.abs(robot.fk(s) - T).max() < 1e-10
    with pytest.raises(robokin.NotSupported):
        robot.ik_all(robot.fk(q))  # no closed form for all 7
    with pytest.raises(robokin.NotSupported):
        all_solutions.ik_all(robot, robot.fk(q), free={5: 0.1, 6: 0.2})
    with pytest.raises(robokin.JointError):
        all_solutions.ik_all(robot, robot.fk(q), free={7: 0.1})


def _representatives_by_hand(revolute, lower, upper, Q, q0):
    """Row by row, joint by joint: every 2 pi copy inside the limits listed, then chosen."""
    out = Q.copy()
    for r, i in np.ndindex(Q.shape):
        lo, hi = lower[i], upper[i]
        if not (revolute[i] and hi - lo > 2 * np.pi):
            continue
        copies = [
            min(max(Q[r, i] + 2 * np.pi * k, lo), hi)
            for k in range(-10, 11)  # ascending: min() keeps the first of a tie
            if lo - 1e-10 <= Q[r, i] + 2 * np.pi * k <= hi + 1e-10
        ]
        if q0 is not None:
            out[r, i] = min(copies, key=lambda c: abs(c - q0[i]))
        else:
            pool = [c for c in copies if abs(c) <= np.pi + 1e-12] or copies
            out[r, i] = min(pool, key=lambda c: abs(c - 0.5 * (lo + hi)))
    return out


def test_representatives_equal_the_copies_chosen_by_hand(rng):
    lower = np.array([-2 * np.pi, -3 * np.pi, -np.pi, -1.0, 0.5, -2.5 * np.pi])
    upper = np.array([2 * np.pi, np.pi, 2.5 * np.pi, 1.0, 0.5 + 7.0, 4 * np.pi])
    revolute = np.array([True, True, True, True, True, False])
    Q = rng.uniform(lower - 1.0, upper + 1.0, (200, 6))
    Q[:20, 0] = np.pi  # ties: both ends of [-2 pi, 2 pi] hold a copy
    for q0 in (None, rng.uniform(-7, 7, 6)):
        got = all_solutions.representatives(revolute, lower, upper, Q, q0)
        want = _representatives_by_hand(revolute, lower, upper, Q, q0)
        assert np.array_equal(got, want)
