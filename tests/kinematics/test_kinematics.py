"""Robot: FK against an independent DH product, Jacobians against finite differences,
operational space, batch FK against per-call FK, error cases, and the fk/jacobian commands."""

from __future__ import annotations

import importlib.metadata
import json
import math
import warnings
import zlib

import numpy as np
import pytest
from conftest import reference_frames as reference_fk

import robokin
from robokin import catalog
from robokin.cli.main import main as cli_main
from robokin.dh.parse import table_from_dict
from robokin.errors import (
    FrameNotFound,
    JointError,
    OptionalDependencyError,
    RobokinError,
    SingularityError,
)
from robokin.kinematics import (
    PRISMATIC,
    REV_X,
    REV_Y,
    REV_Z,
    REVOLUTE,
    JointLimitWarning,
    ReferenceNotFound,
    RepresentationNotFound,
    engines,
)
from robokin.robot import Robot

OPEN_ARMS = [n for n in catalog.names() if not catalog.load_table(n).is_closed_chain]


# ----------------------------------------------------------------- independent references
# reference_fk: the tests' own DH product (tests/conftest.py), not robokin.dh's


def log_SO3(R):
    """Rotation vector of R (angle < pi)."""
    cos = np.clip((np.trace(R) - 1) / 2, -1.0, 1.0)
    angle = math.acos(cos)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) / 2
    return w if angle < 1e-12 else w * angle / math.sin(angle)


def fd_jacobians(robot, q, frame, h=1e-6):
    """Central differences of fk: the three geometric references, rows [v; omega]."""
    n = len(q)
    J = {r: np.zeros((6, n)) for r in ("world", "local", "local_world_aligned")}
    T0 = robot.fk(q, frame)
    R0, p0 = T0[:3, :3], T0[:3, 3]
    for k in range(n):
        dq = np.zeros(n)
        dq[k] = h
        Tp, Tm = robot.fk(q + dq, frame), robot.fk(q - dq, frame)
        v = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)  # d/dt of the frame origin, world axes
        w = log_SO3(Tp[:3, :3] @ Tm[:3, :3].T) / (2 * h)  # angular velocity, world axes
        w_local = log_SO3(Tm[:3, :3].T @ Tp[:3, :3]) / (2 * h)
        J["local_world_aligned"][:, k] = np.r_[v, w]
        J["local"][:, k] = np.r_[R0.T @ v, w_local]
        # spatial velocity: velocity of the body point at the world origin
        J["world"][:, k] = np.r_[v - np.cross(w, p0), w]
    return J


def zyz_ref(R):
    theta = math.atan2(math.hypot(R[0, 2], R[1, 2]), R[2, 2])
    return np.array([math.atan2(R[1, 2], R[0, 2]), theta, math.atan2(R[2, 1], -R[2, 0])])


def rpy_ref(R):
    return np.array(
        [
            math.atan2(R[2, 1], R[2, 2]),
            math.atan2(-R[2, 0], math.hypot(R[0, 0], R[1, 0])),
            math.atan2(R[1, 0], R[0, 0]),
        ]
    )


def wrap(x):
    return (np.asarray(x) + np.pi) % (2 * np.pi) - np.pi


def sample_q(robot, rng, margin=1e-3):
    lo = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
    hi = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
    return rng.uniform(lo + margin, hi - margin)


def random_table(rng, n=None):
    """A random open chain in SI: both conventions, revolute/prismatic/fixed, offsets."""
    n = int(rng.integers(1, 7)) if n is None else n
    links = []
    for _ in range(n):
        kind = str(rng.choice(["revolute", "prismatic", "fixed"], p=[0.55, 0.3, 0.15]))
        row = {
            "alpha": float(rng.choice([0.0, math.pi / 2, -math.pi / 2, rng.uniform(-3, 3)])),
            "a": float(rng.uniform(-0.5, 0.5)),
            "d": float(rng.uniform(-0.5, 0.5)),
            "theta": float(rng.uniform(-math.pi, math.pi)),
            "joint": kind,
        }
        if kind == "prismatic":
            lo = float(rng.uniform(-0.4, 0.2))
            row["limits"] = [lo, lo + float(rng.uniform(0.1, 0.6))]
        links.append(row)
    data = {"name": "rand", "convention": str(rng.choice(["dh", "mdh"])), "links": links}
    if rng.random() < 0.7:
        data["base"] = {
            "xyz": rng.uniform(-0.3, 0.3, 3).tolist(),
            "rpy": rng.uniform(-3, 3, 3).tolist(),
        }
    if rng.random() < 0.7:
        data["tool"] = {
            "xyz": rng.uniform(-0.2, 0.2, 3).tolist(),
            "rpy": rng.uniform(-3, 3, 3).tolist(),
        }
    return table_from_dict(data, source="random")


def tree_table():
    """Rows 1 and 2 hang on the base, row 3 on row 1: Pinocchio orders joints 1, 3, 2."""
    return table_from_dict(
        {
            "name": "tree",
            "convention": "dh",
            "links": [
                {"name": "a", "alpha": 0.3, "a": 0.4, "d": 0.1, "theta": 0.2},
                {
                    "name": "b",
                    "parent": "base",
                    "alpha": -0.5,
                    "a": 0.2,
                    "d": 0.05,
                    "theta": -0.4,
                    "joint": "prismatic",
                    "limits": [-0.2, 0.3],
                },
                {"name": "c", "parent": "a", "alpha": 1.1, "a": 0.3, "d": -0.1, "theta": 0.7},
            ],
            "tool": {"xyz": [0.05, 0, 0.1], "rpy": [0.1, 0.2, 0.3]},
        },
        source="tree",
    )


def erd_urdf(name):
    dist = importlib.metadata.distribution("example-robot-data")
    for f in dist.files:
        if str(f).endswith(f"/urdf/{name}") and "/robots/" in str(f):
            return str(dist.locate_file(f))
    raise AssertionError(f"example-robot-data has no {name}")


@pytest.fixture(scope="module")
def robots():
    cache = {}

    def get(name):
        if name not in cache:
            cache[name] = robokin.load(name)
        return cache[name]

    return get


# ----------------------------------------------------------------- forward kinematics


@pytest.mark.parametrize("name", OPEN_ARMS)
def test_fk_catalog_matches_dh_product(name, robots):
    robot = robots(name)
    rng = np.random.default_rng(zlib.crc32(name.encode()))
    for _ in range(5):
        q = sample_q(robot, rng)
        ref = reference_fk(robot.table, q)
        np.testing.assert_allclose(robot.fk(q), ref["tool0"], atol=1e-12)
        got = robot.frames(q)
        for frame, T in ref.items():
            np.testing.assert_allclose(got[frame], T, atol=1e-12, err_msg=frame)
            np.testing.assert_allclose(robot.fk(q, frame), T, atol=1e-12, err_msg=frame)


def test_fk_random_tables_match_dh_product():
    rng = np.random.default_rng(7)
    conventions, kinds = set(), set()
    for _ in range(12):
        table = random_table(rng)
        robot = Robot.from_table(table)
        conventions.add(table.convention)
        kinds.update(r.joint for r in table.rows)
        assert robot.nq == table.nq
        for _ in range(3):
            q = sample_q(robot, rng)
            ref = reference_fk(table, q)
            for frame in ("tool0", f"link_{table.n_rows}", "link_0"):
                np.testing.assert_allclose(robot.fk(q, frame), ref[frame], atol=1e-12)
    assert conventions == {"dh", "mdh"} and kinds == {"revolute", "prismatic", "fixed"}


def test_tree_maps_q_by_joint_name():
    table = tree_table()
    robot = Robot.from_table(table)
    order = [robot.model.names[j] for j in range(1, robot.model.njoints)]
    assert order != robot.joint_names == ["joint_1", "joint_2", "joint_3"]  # really a tree
    rng = np.random.default_rng(3)
    q = sample_q(robot, rng)
    ref = reference_fk(table, q)
    for frame in ("link_1", "link_2", "link_3", "tool0"):
        np.testing.assert_allclose(robot.fk(q, frame), ref[frame], atol=1e-12)
    J = robot.jacobian(q, "link_2")  # link_2 moves with joint_2 only
    assert np.abs(J[:, [0, 2]]).max() == 0 and np.abs(J[:, 1]).max() > 0.5


def test_foreign_urdf_loads_and_is_pinocchio():
    import pinocchio as pin

    path = erd_urdf("ur5_robot.urdf")
    robot = robokin.load(path)
    assert robot.table is None and robot.nq == 6 and robot.default_frame == "tool0"
    model = pin.buildModelFromUrdf(path)
    data = model.createData()
    q = sample_q(robot, np.random.default_rng(5))
    pin.framesForwardKinematics(model, data, q)
    np.testing.assert_allclose(
        robot.fk(q), data.oMf[model.getFrameId("tool0")].homogeneous, atol=1e-14
    )


def test_continuous_joints_take_one_angle():
    robot = robokin.load(erd_urdf("double_pendulum_continuous.urdf"))
    assert robot.model.nq == 2 * robot.nq and np.all(np.isinf(robot.upper))
    q = np.array([0.4, -1.3])
    full = robot.full_q(q)
    np.testing.assert_allclose(full, [math.cos(0.4), math.sin(0.4), math.cos(-1.3), math.sin(-1.3)])
    frame = robot.default_frame
    J = robot.jacobian(q, frame)
    assert J.shape == (6, 2)
    np.testing.assert_allclose(J, fd_jacobians(robot, q, frame)["local_world_aligned"], atol=1e-7)


# ----------------------------------------------------------------- Jacobians


def check_all_jacobians(robot, q, frame="tool0"):
    fd = fd_jacobians(robot, q, frame)
    for reference, J_fd in fd.items():
        J = robot.jacobian(q, frame, reference)
        assert J.shape == (6, robot.nq)
        np.testing.assert_allclose(J, J_fd, atol=1e-7, err_msg=reference)


def check_analytic(robot, q, representation, frame="tool0", h=1e-6):
    angles = zyz_ref if representation == "zyz" else rpy_ref

    def x_p_omega(qq):
        T = robot.fk(qq, frame)
        return np.r_[T[:3, 3], angles(T[:3, :3])]

    JA = robot.analytic_jacobian(q, frame, representation)
    fd = np.zeros((6, robot.nq))
    for k in range(robot.nq):
        dq = np.zeros(robot.nq)
        dq[k] = h
        diff = x_p_omega(q + dq) - x_p_omega(q - dq)
        diff[3:] = wrap(diff[3:])
        fd[:, k] = diff / (2 * h)
    np.testing.assert_allclose(JA, fd, atol=1e-6, err_msg=representation)
    notes = robot.analytic_jacobian(q, frame, representation, order="omega_p")
    np.testing.assert_array_equal(notes, np.vstack([JA[3:], JA[:3]]))
    x = robot.operational(q, frame, representation)
    np.testing.assert_allclose(
        x, np.r_[angles(robot.fk(q, frame)[:3, :3]), robot.fk(q, frame)[:3, 3]], atol=1e-12
    )


def regular_q(robot, rng, frame="tool0", zyz=True):
    """A q away from the representation singularities (|sin theta|, |cos pitch| > 0.2)."""
    for _ in range(200):
        q = sample_q(robot, rng, margin=1e-2)
        R = robot.fk(q, frame)[:3, :3]
        if (not zyz or math.hypot(R[0, 2], R[1, 2]) > 0.2) and math.hypot(R[0, 0], R[1, 0]) > 0.2:
            return q
    pytest.fail("no regular configuration found")


@pytest.mark.parametrize("name", OPEN_ARMS)
def test_jacobians_match_finite_differences(name, robots):
    robot = robots(name)
    rng = np.random.default_rng(zlib.crc32(name.encode()))
    planar = name.startswith("planar")  # z_tool stays along z_0: ZYZ theta = 0 everywhere
    q = regular_q(robot, rng, zyz=not planar)
    check_all_jacobians(robot, q)
    check_all_jacobians(robot, q, frame=f"link_{max(1, robot.table.n_rows - 1)}")
    check_analytic(robot, q, "rpy")
    if planar:
        with pytest.raises(SingularityError):
            robot.analytic_jacobian(q, representation="zyz")
    else:
        check_analytic(robot, q, "zyz")


def test_jacobians_random_tables_and_ur5():
    rng = np.random.default_rng(11)
    robots_ = [Robot.from_table(random_table(rng, n=int(rng.integers(2, 7)))) for _ in range(5)]
    robots_ += [Robot.from_table(tree_table()), robokin.load(erd_urdf("ur5_robot.urdf"))]
    for robot in robots_:
        q = regular_q(robot, rng)
        check_all_jacobians(robot, q)
        check_analytic(robot, q, "zyz")
        check_analytic(robot, q, "rpy")


def test_single_joint_jacobian_shape():
    table = table_from_dict(
        {
            "name": "one",
            "convention": "dh",
            "links": [{"alpha": 0.2, "a": 0.5, "d": 0.1, "theta": 0}],
        }
    )
    robot = Robot.from_table(table)
    assert robot.model.nv == 1
    for reference in ("world", "local", "local_world_aligned"):
        assert robot.jacobian([0.3], "tool0", reference).shape == (6, 1)
    check_all_jacobians(robot, np.array([0.3]))


# ----------------------------------------------------------------- representation singularities


def test_zyz_singularity_refuses_analytic_jacobian(robots):
    robot = robots("stanford")
    q = np.array([0.4, 0.0, 0.5, 0.0, 0.0, 0.0])  # tool0 = Rz(0.4): theta = 0
    with pytest.raises(SingularityError, match="theta"):
        robot.analytic_jacobian(q, representation="zyz")
    x = robot.operational(q, representation="zyz")
    assert x[0] == 0.0 and abs(x[1]) < 1e-12  # documented convention: phi = 0
    np.testing.assert_allclose(x[2], 0.4, atol=1e-12)  # psi carries the rotation
    np.testing.assert_allclose(x[3:], robot.fk(q)[:3, 3], atol=1e-15)
    robot.analytic_jacobian(q, representation="rpy")  # pitch = 0: fine


def test_zyz_theta_pi_and_rpy_singularity():
    from robokin.kinematics.opspace import R_from_angles

    # tool flipped about y: zyz theta = pi; tool pitched by pi/2: rpy pitch = pi/2 (any q)
    flip = table_from_dict(
        {
            "name": "flip",
            "convention": "dh",
            "links": [{"alpha": 0, "a": 0.3, "d": 0, "theta": 0}],
            "tool": {"xyz": [0, 0, 0], "rpy": [0, math.pi, 0]},
        }
    )
    robot = Robot.from_table(flip)
    with pytest.raises(SingularityError):
        robot.analytic_jacobian([0.7], representation="zyz")
    x = robot.operational([0.7], representation="zyz")
    assert x[0] == 0.0 and abs(x[1] - math.pi) < 1e-12
    np.testing.assert_allclose(R_from_angles(x[:3], "zyz"), robot.fk([0.7])[:3, :3], atol=1e-12)
    pitched = table_from_dict(
        {
            "name": "pitched",
            "convention": "dh",
            "links": [{"alpha": 0, "a": 0.3, "d": 0, "theta": 0}],
            "tool": {"xyz": [0, 0, 0], "rpy": [0, math.pi / 2, 0]},
        }
    )
    robot = Robot.from_table(pitched)
    with pytest.raises(SingularityError, match="pitch"):
        robot.analytic_jacobian([0.7], representation="rpy")
    x = robot.operational([0.7], representation="rpy")
    assert x[2] == 0.0 and abs(x[1] - math.pi / 2) < 1e-9
    np.testing.assert_allclose(R_from_angles(x[:3], "rpy"), robot.fk([0.7])[:3, :3], atol=1e-9)
    robot.analytic_jacobian([0.7], representation="zyz")  # zyz is regular there


# ----------------------------------------------------------------- batch FK


@pytest.mark.parametrize("engine", ["numba", "numpy", "pinocchio"])
@pytest.mark.slow
def test_fk_batch_equals_per_call(engine, robots):
    rng = np.random.default_rng(13)
    cases = [robots(n) for n in OPEN_ARMS] + [
        Robot.from_table(tree_table()),
        Robot.from_table(random_table(rng, n=5)),
        robots(erd_urdf("ur5_robot.urdf")),
        robots(erd_urdf("double_pendulum_continuous.urdf")),
    ]
    for robot in cases:
        Q = np.array([sample_q(robot, rng) for _ in range(40)])
        frames = {robot.default_frame, robot.frame_names[len(robot.frame_names) // 2]}
        for frame in frames:
            out = robot.fk_batch(Q, frame, engine=engine, chunk=16)
            assert out.shape == (40, 4, 4)
            ref = np.array([robot.fk(q, frame) for q in Q])
            np.testing.assert_allclose(out, ref, atol=1e-12, rtol=0, err_msg=f"{robot} {frame}")


@pytest.mark.parametrize("engine", ["numba", "numpy"])
def test_fk_batch_angles_of_any_size(engine, robots):
    """Continuous joints: multiples of pi/2, tiny and huge angles (libm beyond 1e5 rad)."""
    robot = robots(erd_urdf("double_pendulum_continuous.urdf"))
    k = np.arange(-8, 9) * (math.pi / 2)
    values = np.r_[k, k + 1e-9, k - 1e-9, 1e-300, -0.0, 9.9e4, 1.2e5, -3e6, 1e15]
    Q = np.c_[values, values[::-1]]
    out = robot.fk_batch(Q, robot.default_frame, engine=engine)
    ref = robot.fk_batch(Q, robot.default_frame, engine="pinocchio")
    np.testing.assert_allclose(out, ref, atol=1e-12, rtol=0)


def test_fk_batch_edge_cases(robots):
    robot = robots("stanford")
    assert robot.fk_batch(np.zeros((0, 6))).shape == (0, 4, 4)
    Q = np.tile([0.1, 0.2, 0.5, 0.3, 0.4, 0.5], (3, 1))
    Q[1, 2] = 0.1  # out of joint_3's limits [0.3, 1.0]
    with pytest.warns(JointLimitWarning, match="1 of 3"):
        robot.fk_batch(Q)
    with pytest.raises(JointError, match="limits"):
        robot.fk_batch(Q, strict=True)
    Q[2, 4] = np.nan
    with pytest.raises(JointError, match="row 2"):
        robot.fk_batch(Q)
    for bad in (np.zeros((3, 5)), np.zeros(6), [["a"] * 6]):
        with pytest.raises(JointError):
            robot.fk_batch(bad)
    with pytest.raises(RobokinError, match="engine"):
        robot.fk_batch(Q[:1], engine="cuda")


def test_fk_batch_auto_engine_large_batch(robots):
    robot = robots("puma560" if "puma560" in OPEN_ARMS else "anthropomorphic_6r")
    Q = np.random.default_rng(2).uniform(robot.lower, robot.upper, (3000, robot.nq))
    np.testing.assert_allclose(
        robot.fk_batch(Q, "link_4"),
        robot.fk_batch(Q, "link_4", engine="pinocchio"),
        atol=1e-12,
        rtol=0,
    )


def test_fk_batch_without_numba(monkeypatch, robots):
    robot = robots("anthropomorphic_6r")
    monkeypatch.setattr(engines, "numba_available", lambda: False)
    Q = np.random.default_rng(1).uniform(-3, 3, (50, 6))
    np.testing.assert_allclose(robot.fk_batch(Q), robot.fk_batch(Q, engine="pinocchio"), atol=1e-12)
    with pytest.raises(OptionalDependencyError, match="robokin\\[fast\\]"):
        robot.fk_batch(Q, engine="numba")


# ----------------------------------------------------------------- errors


def test_joint_vector_errors(robots):
    robot = robots("stanford")
    good = np.array([0.1, 0.2, 0.5, 0.3, 0.4, 0.5])
    for bad in (
        [0.1] * 5,
        [0.1] * 7,
        [0.1, 0.2, np.nan, 0, 0, 0],
        [np.inf, 0, 0.5, 0, 0, 0],
        ["x", 0, 0.5, 0, 0, 0],
    ):
        for call in (
            robot.fk,
            robot.jacobian,
            robot.operational,
            robot.analytic_jacobian,
            robot.frames,
        ):
            with pytest.raises(JointError):
                call(bad)
    low = good.copy()
    low[2] = 0.1
    with pytest.warns(JointLimitWarning, match="joint_3"):
        robot.fk(low)
    with pytest.raises(JointError, match="joint_3"):
        robot.fk(low, strict=True)
    strict = Robot.load("stanford", strict=True)
    with pytest.raises(JointError):
        strict.jacobian(low)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        robot.fk(good)
        robot.fk(list(good))  # lists are fine
        robot.fk(np.r_[robot.lower[:1], good[1:]])  # exactly on a limit is inside


def test_fast_path_still_checks():
    robot = Robot.load("stanford")
    good = np.array([0.1, 0.2, 0.5, 0.3, 0.4, 0.5])
    ref = [robot.fk(good + 0.01 * k) for k in range(5)]
    np.testing.assert_allclose(ref[4], reference_fk(robot.table, good + 0.04)["tool0"], atol=1e-12)
    for call in (robot.fk, robot.jacobian):
        with pytest.raises(JointError):
            call(np.r_[good[:5], np.nan])
        with pytest.warns(JointLimitWarning, match="joint_3"):
            call(np.r_[good[:2], 1.5, good[3:]])
        with pytest.raises(JointError):
            call(np.r_[good[:2], 1.5, good[3:]], strict=True)


def test_frame_reference_representation_errors(robots):
    robot = robots("planar_2r")
    with pytest.raises(FrameNotFound, match="tool0") as info:
        robot.fk([0, 0], "nope")
    assert "link_2" in str(info.value)
    with pytest.raises(FrameNotFound):
        robot.fk_batch(np.zeros((2, 2)), "nope")
    with pytest.raises(ReferenceNotFound, match="local_world_aligned") as info:
        robot.jacobian([0, 0], "tool0", "global")
    assert isinstance(info.value, RobokinError) and not isinstance(info.value, ValueError)
    with pytest.raises(RepresentationNotFound, match="zyz"):
        robot.operational([0, 0], representation="xyz")
    with pytest.raises(RepresentationNotFound):
        robot.analytic_jacobian([0, 0], representation="quat")


# ----------------------------------------------------------------- command line


def run_cli(capsys, *argv):
    code = cli_main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_fk_json(capsys, robots):
    code, out, err = run_cli(capsys, "fk", "stanford", "--q", "-0.5,0.2,0.5,0.3,-0.4,1", "--json")
    assert code == 0 and err == ""
    obj = json.loads(out)
    assert set(obj) == {"frame", "q", "T", "x"} and set(obj["x"]) == {"p", "rpy", "zyz"}
    q = np.array([-0.5, 0.2, 0.5, 0.3, -0.4, 1])
    T = robots("stanford").fk(q)
    np.testing.assert_allclose(obj["T"], T, atol=1e-15)
    np.testing.assert_allclose(obj["x"]["p"], T[:3, 3], atol=1e-15)
    np.testing.assert_allclose(obj["x"]["rpy"], rpy_ref(T[:3, :3]), atol=1e-12)
    np.testing.assert_allclose(obj["x"]["zyz"], zyz_ref(T[:3, :3]), atol=1e-12)
    assert obj["frame"] == "tool0" and obj["q"] == q.tolist()
    code, out, _ = run_cli(
        capsys, "fk", "stanford", "--q", "-0.5,0.2,0.5,0.3,-0.4,1", "--frame", "link_2"
    )
    assert code == 0 and "link_2" in out and "zyz" in out


@pytest.mark.slow
def test_cli_jacobian_json(capsys, robots):
    q = np.array([0.3, -0.2, 0.6, 0.1, 0.5, -0.7])
    text = ",".join(map(str, q))
    for reference in ("world", "local", "local_world_aligned"):
        code, out, _ = run_cli(
            capsys, "jacobian", "stanford", "--q", text, "--reference", reference, "--json"
        )
        obj = json.loads(out)
        assert code == 0 and obj["reference"] == reference and obj["frame"] == "tool0"
        np.testing.assert_allclose(obj["J"], robots("stanford").jacobian(q, "tool0", reference))
    for rep in ("zyz", "rpy"):
        code, out, _ = run_cli(
            capsys, "jacobian", "stanford", "--q", text, "--analytic", rep, "--json"
        )
        obj = json.loads(out)
        np.testing.assert_allclose(obj["J"], robots("stanford").analytic_jacobian(q, "tool0", rep))
    code, out, _ = run_cli(capsys, "jacobian", erd_urdf("ur5_robot.urdf"), "--q", text)
    assert code == 0 and "shoulder_pan_joint" in out


@pytest.mark.parametrize(
    "argv, what",
    [
        (["fk", "stanford", "--q", "0,0,0.5"], "expected 6"),
        (["fk", "stanford", "--q", "0,0,0.5,0,0,nan"], "not finite"),
        (["fk", "stanford", "--q", "0,0,0.5,0,0,0", "--frame", "hand"], "no frame"),
        (["fk", "stanford", "--q", "0,0,0.1,0,0,0", "--strict"], "limits"),
        (["fk", "no_such_arm", "--q", "0"], "catalog"),
        (["fk", "/nonexistent/robot.urdf", "--q", "0"], "no such file"),
        (["jacobian", "stanford", "--q", "0,0,0.5,0,0,0", "--reference", "base"], "valid"),
        (["jacobian", "stanford", "--q", "0,0,0.5,0,0,0", "--analytic", "zyz"], "singular"),
        (["jacobian", "stanford", "--q", "0.1,0.2,0.5,0.3,0.4,0.5", "--analytic", "xyz"], "zyz"),
        (
            [
                "jacobian",
                "stanford",
                "--q",
                "0.1,0.2,0.5,0.3,0.4,0.5",
                "--analytic",
                "zyz",
                "--reference",
                "world",
            ],
            "local_world_aligned",
        ),
    ],
)
@pytest.mark.slow
def test_cli_errors_exit_2_one_line(capsys, argv, what):
    code, out, err = run_cli(capsys, *argv)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("robokin: error: ") and what in err


def test_cli_limit_warning_is_one_line(capsys):
    code, out, err = run_cli(capsys, "fk", "stanford", "--q", "0,0,0.1,0,0,0", "--json")
    assert code == 0 and json.loads(out)["q"][2] == 0.1
    assert err.count("\n") == 1 and err.startswith("robokin: warning: ") and "joint_3" in err


def _axes_urdf() -> str:
    """A chain with every joint kind the batch kernels know: +x, +y, +z, -z, any axis, prismatic."""
    joints = [
        ("revolute", "1 0 0"),
        ("revolute", "0 1 0"),
        ("revolute", "0.6 0 0.8"),
        ("prismatic", "0 0.6 0.8"),
        ("revolute", "0 0 -1"),
        ("revolute", "0 0 1"),
    ]
    links = "".join(f'<link name="link_{i}"/>' for i in range(len(joints) + 1))
    body = "".join(
        f'<joint name="joint_{i + 1}" type="{kind}"><parent link="link_{i}"/>'
        f'<child link="link_{i + 1}"/><origin xyz="0.1 {0.05 * i} 0.2" rpy="0.3 -0.2 {0.1 * i}"/>'
        f'<axis xyz="{axis}"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>'
        for i, (kind, axis) in enumerate(joints)
    )
    return f'<robot name="axes">{links}{body}</robot>'


@pytest.mark.parametrize("engine", ["numba", "numpy"])
def test_fk_batch_many_blocks_every_joint_kind(engine, tmp_path):
    """Several tiles of the compiled kernel (and a partial last block), each kind of joint,
    bad rows in different blocks: poses equal Pinocchio's, counts equal the row count."""
    path = tmp_path / "axes.urdf"
    path.write_text(_axes_urdf())
    robot = robokin.load(str(path))
    rng = np.random.default_rng(21)
    N = 5000
    Q = rng.uniform(robot.lower, robot.upper, (N, robot.nq))
    outside = [0, 127, 128, 2047, 2048, 4999]
    Q[outside, 3] = 2.5  # beyond the prismatic joint's upper limit
    with pytest.warns(JointLimitWarning, match=f"{len(outside)} of {N}"):
        out = robot.fk_batch(Q, engine=engine)
    assert sorted(set(robot.chain().kind)) == [REVOLUTE, PRISMATIC, REV_X, REV_Y, REV_Z]
    with pytest.warns(JointLimitWarning):
        ref = robot.fk_batch(Q, engine="pinocchio")
    np.testing.assert_allclose(out, ref, atol=1e-12, rtol=0)
    Q[3001, 1] = np.nan
    with pytest.raises(JointError, match="row 3001"):
        robot.fk_batch(Q, engine=engine)


@pytest.mark.slow
def test_batch_check_counts_compiled_equal_numpy(monkeypatch):
    """JointMap.count_bad: the compiled count equals the numpy one (NaN, inf, out of limits)."""
    from robokin import jit
    from robokin.kinematics.joints import COMPILED_CHECK_MIN

    monkeypatch.setattr(jit, "cache_warm", lambda module, function: True)  # compiled from N
    robot = robokin.load("stanford")
    rng = np.random.default_rng(31)
    N = max(COMPILED_CHECK_MIN, 1000) + 333
    Q = rng.uniform(robot.lower, robot.upper, (N, robot.nq))
    out_rows = rng.choice(N, 40, replace=False)
    Q[out_rows, 2] = 5.0  # outside joint_3's limits
    bad = rng.choice(N, 25, replace=False)
    Q[bad[:10], 0] = np.nan
    Q[bad[10:], 4] = -np.inf
    Q[bad[:5], 2] = 5.0  # out of limits and NaN: counted once, as NaN
    compiled = robot.joints.count_bad(Q)
    monkeypatch.setattr(engines, "numba_available", lambda: False)
    assert robot.joints.count_bad(Q) == compiled
    assert compiled == (25, len(set(out_rows) - set(bad)))
