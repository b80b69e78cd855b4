"""Closed chains: the notes' parallelogram arm (eq 69) and a four-bar linkage."""

from __future__ import annotations

import math
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from conftest import reference_frames

import robokin
from robokin import catalog
from robokin.description import urdf_from_table
from robokin.dh import table_from_dict
from robokin.errors import ConvergenceError, SingularityError
from robokin.kinematics import LoopClosure

ROOT = Path(__file__).resolve().parents[2]
FOURBAR = ROOT / "tests" / "data" / "fourbar.yaml"


def wrap(x):
    return (np.asarray(x) + np.pi) % (2 * np.pi) - np.pi


def eq69(a1pp, a4, t1p, t1pp):
    """The notes' T_4^0 of the parallelogram arm, eq (69)."""
    c1p, s1p, c1pp, s1pp = math.cos(t1p), math.sin(t1p), math.cos(t1pp), math.sin(t1pp)
    return np.array(
        [
            [-c1p, s1p, 0, a1pp * c1pp - a4 * c1p],
            [-s1p, -c1p, 0, a1pp * s1pp - a4 * s1p],
            [0, 0, 1, 0],
            [0, 0, 0, 1],
        ]
    )


def parallelogram_dict(a1p, a1pp, a4, t1p, t1pp, name="pgram"):
    """A parallelogram (a3' = a1', a2' = a1'') with its reference at (t1p, t1pp)."""
    t2p = t1pp - t1p
    return {
        "name": name,
        "convention": "dh",
        "links": [
            {"name": "1'", "alpha": 0, "a": a1p, "d": 0, "theta": t1p, "limits": [-1, 1]},
            {"name": "2'", "alpha": 0, "a": a1pp, "d": 0, "theta": t2p, "passive": True},
            {"name": "3'", "alpha": 0, "a": a1p, "d": 0, "theta": math.pi - t2p, "passive": True},
            {
                "name": "1''",
                "parent": "base",
                "alpha": 0,
                "a": a1pp,
                "d": 0,
                "theta": t1pp,
                "limits": [-1, 1],
            },
            {
                "name": "4",
                "parent": "3'",
                "alpha": 0,
                "a": a4,
                "d": 0,
                "theta": 0,
                "joint": "fixed",
            },
        ],
        "loops": [{"frames": ["3'", "1''"]}],
    }


def moving_values(robot, q_full):
    """Joint values of every moving row, in row order, from the full Pinocchio q."""
    m = robot.model
    return [q_full[m.idx_qs[m.getJointId(f"joint_{i}")]] for i in robot.table.moving_rows]


def check_parallelogram(robot, Q):
    table = robot.table
    a1pp, a4 = table.rows[3].a, table.rows[4].a
    for q in Q:
        t1p, t1pp = table.rows[0].theta + q[0], table.rows[3].theta + q[1]
        np.testing.assert_allclose(robot.fk(q), eq69(a1pp, a4, t1p, t1pp), atol=1e-12)
        full = robot.full_q(np.asarray(q, float))
        qm = moving_values(robot, full)  # rows 1', 2', 3', 1''
        t2p, t3p = table.rows[1].theta + qm[1], table.rows[2].theta + qm[2]
        assert abs(wrap(t2p - (t1pp - t1p))) < 1e-12  # notes: theta_2' = theta_1'' - theta_1'
        assert abs(wrap(t3p - (math.pi - t2p))) < 1e-12  # theta_3' = pi - theta_2'
        frames = reference_frames(table, qm)  # an independent DH product
        closure = frames["link_3"][:3, 3] - frames["link_4"][:3, 3]
        assert np.linalg.norm(closure) < 1e-12
        assert np.linalg.norm(robot.closure_error(full)) < 1e-12


def test_catalog_parallelogram_matches_eq69(rng):
    robot = robokin.load("parallelogram")
    assert robot.is_closed_chain and isinstance(robot.qmap, LoopClosure)
    assert robot.nq == 2 and robot.joint_names == ["joint_1", "joint_4"]
    assert robot.passive_joints == ["joint_2", "joint_3"]
    Q = rng.uniform(robot.lower, robot.upper, (25, 2))
    check_parallelogram(robot, np.vstack([np.zeros(2), robot.lower, robot.upper, Q]))


def test_catalog_reference_is_the_documented_assembly():
    robot = robokin.load("parallelogram")
    np.testing.assert_allclose(robot.fk([0, 0])[:3, 3], [0.6, 0.5, 0], atol=1e-15)
    np.testing.assert_allclose(robot.q_passive([0, 0]), [0, 0], atol=1e-15)
    np.testing.assert_allclose(robot.q_passive([0.3, -0.2]), [-0.5, 0.5], atol=1e-12)


@pytest.mark.parametrize(
    "dims",
    [(0.3, 0.8, 0.4, 0.4, 1.9), (1.0, 0.25, 0.7, -2.5, 0.3), (0.05, 2.0, 1.5, 2.0, 0.2)],
)
def test_other_parallelograms_match_eq69(dims, rng):
    robot = robokin.load(table_from_dict(parallelogram_dict(*dims)))
    Q = rng.uniform(-1, 1, (20, 2))
    # keep away from the collinear (singular) assemblies theta_1'' - theta_1' = 0 or pi
    t = dims[4] - dims[3] + Q[:, 1] - Q[:, 0]
    Q = Q[np.abs(np.sin(t)) > 0.2]
    assert len(Q) >= 5
    check_parallelogram(robot, Q)


def fd_jacobian(robot, q, frame, h=1e-6):
    """Central differences of the closed-chain FK: [d p / dq; omega per dq] in world axes."""
    J = np.zeros((6, len(q)))
    for k in range(len(q)):
        dq = np.zeros(len(q))
        dq[k] = h
        Tp, Tm = robot.fk(q + dq, frame), robot.fk(q - dq, frame)
        J[:3, k] = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
        J[3:, k] = pin.log3(Tp[:3, :3] @ Tm[:3, :3].T) / (2 * h)
    return J


@pytest.mark.parametrize("source", ["parallelogram", str(FOURBAR)])
@pytest.mark.slow
def test_jacobian_matches_finite_differences(source, rng):
    robot = robokin.load(source)
    lower, upper = robot.lower, robot.upper
    for q in rng.uniform(lower, upper, (8, robot.nq)):
        for frame in ("tool0", "link_2", "link_4"):
            J_fd = fd_jacobian(robot, q, frame)
            J = robot.jacobian(q, frame, "local_world_aligned")
            assert J.shape == (6, robot.nq)
            np.testing.assert_allclose(J, J_fd, atol=1e-7)
            # the other references, from the LWA one (independent formulas)
            T = robot.fk(q, frame)
            R, p = T[:3, :3], T[:3, 3]
            local = np.vstack([R.T @ J_fd[:3], R.T @ J_fd[3:]])
            np.testing.assert_allclose(robot.jacobian(q, frame, "local"), local, atol=1e-7)
            world_v = J_fd[:3] - np.cross(J_fd[3:].T, p).T
            np.testing.assert_allclose(
                robot.jacobian(q, frame, "world"), np.vstack([world_v, J_fd[3:]]), atol=1e-7
            )


@pytest.mark.parametrize("source", ["parallelogram", str(FOURBAR), "puma560"])
def test_fk_jacobian_is_fk_and_jacobian_from_one_loop_solve(source, rng):
    robot = robokin.load(source)
    for q in rng.uniform(robot.lower, robot.upper, (6, robot.nq)):
        for frame, reference in (("tool0", "local_world_aligned"), ("link_2", "world")):
            T, J = robot.fk_jacobian(q, frame, reference)
            assert np.array_equal(T, robot.fk(q, frame))  # the same numbers, not just close
            assert np.array_equal(J, robot.jacobian(q, frame, reference))
    if robot.is_closed_chain:
        calls = []
        solve = robot.closure.solve
        robot.closure.solve = lambda *a, **k: calls.append(1) or solve(*a, **k)
        robot.fk_jacobian(q)
        assert len(calls) == 1  # fk then jacobian would solve the loops twice
    with pytest.raises(robokin.RobokinError, match="unknown reference"):
        robot.fk_jacobian(q, reference="body")


def test_jacobian_eliminates_passive_velocities(rng):
    robot = robokin.load("parallelogram")
    q = rng.uniform(robot.lower, robot.upper)
    full = robot.full_q(q)
    X = robot.closure.passive_map(full)  # dq_p / dq_a
    h = 1e-6
    for k in range(2):
        dq = np.zeros(2)
        dq[k] = h
        fd = (robot.q_passive(q + dq) - robot.q_passive(q - dq)) / (2 * h)
        np.testing.assert_allclose(X[:, k], fd, atol=1e-8)
    # parallelogram: q_2' = q_1'' - q_1', q_3' = q_1' - q_1''
    np.testing.assert_allclose(X, [[-1, 1], [1, -1]], atol=1e-12)


def test_singular_assembly_jacobian_raises():
    # theta_1'' - theta_1' = 0 at q = 0: crank collinear with the upper arm
    robot = robokin.load(table_from_dict(parallelogram_dict(0.3, 0.8, 0.4, 0.5, 1.0)))
    q = np.array([0.25, -0.25])  # theta_1' = theta_1'' = 0.75
    np.testing.assert_allclose(robot.fk(q), eq69(0.8, 0.4, 0.75, 0.75), atol=1e-9)
    with pytest.raises(SingularityError, match="singular assembly"):
        robot.jacobian(q)


def test_links_too_short_gives_convergence_error():
    data = parallelogram_dict(0.2, 0.5, 0.6, math.pi, math.pi / 2)
    data["links"][2]["a"] = 0.01  # a3' far too short to reach o_1''
    robot = robokin.load(table_from_dict(data, source="short.yaml"))
    with pytest.raises(ConvergenceError) as info:
        robot.fk([0, 0])
    message = str(info.value)
    assert message.startswith("short.yaml: loop 1 (frames 3' and 1''")
    assert "cannot close" in message and "closure residual" in message


def fourbar_analytic(crank, r1=0.6, r2=0.2, r3=0.7, r4=0.5, upper=True):
    """Circle intersection: the coupler tip P of the four-bar for a crank angle."""
    B = np.array([r2 * math.cos(crank), r2 * math.sin(crank)])
    O4 = np.array([r1, 0.0])
    d = np.linalg.norm(O4 - B)
    u = (O4 - B) / d
    x = (d * d + r3 * r3 - r4 * r4) / (2 * d)
    h = math.sqrt(r3 * r3 - x * x)
    n = np.array([-u[1], u[0]])
    P = B + x * u + (h if upper else -h) * n
    coupler = math.atan2(*(P - B)[::-1])
    rocker = math.atan2(*(P - O4)[::-1])
    return P, coupler, rocker


@pytest.mark.slow
def test_fourbar_matches_circle_intersection():
    robot = robokin.load(str(FOURBAR))
    table = robot.table
    assert robot.nq == 1
    for crank in np.linspace(-math.pi, math.pi, 37):
        P, coupler, rocker = fourbar_analytic(crank)
        T = robot.fk([crank])
        np.testing.assert_allclose(T[:3, 3], [*P, 0], atol=1e-12)
        full = robot.full_q(np.array([crank]))
        qm = moving_values(robot, full)  # crank, coupler, rocker
        assert abs(wrap(crank + table.rows[1].theta + qm[1] - coupler)) < 1e-12
        assert abs(wrap(table.rows[3].theta + qm[2] - rocker)) < 1e-12
        frames = reference_frames(table, qm)
        assert np.linalg.norm(frames["link_2"][:3, 3] - frames["link_4"][:3, 3]) < 1e-12
        assert np.linalg.norm(robot.closure_error(full)) < 1e-12


@pytest.mark.slow
def test_fourbar_branch_follows_the_start():
    robot = robokin.load(str(FOURBAR))
    table = robot.table
    # a closed assembly on the lower branch at crank 0.3, as a full Pinocchio q
    P, coupler, rocker = fourbar_analytic(0.3, upper=False)
    start = np.zeros(robot.model.nq)
    m = robot.model
    start[m.idx_qs[m.getJointId("joint_1")]] = 0.3
    start[m.idx_qs[m.getJointId("joint_2")]] = coupler - 0.3 - table.rows[1].theta
    start[m.idx_qs[m.getJointId("joint_4")]] = rocker - table.rows[3].theta
    assert np.linalg.norm(robot.closure_error(start)) < 1e-12
    Q = np.linspace(0.3, 0.3 + 2 * math.pi, 40)[:, None]
    Q = wrap(Q)
    previous = start
    for q in Q:
        previous = robot.full_q(q, start=previous)
        np.testing.assert_allclose(robot.fk(q)[:3, 3], [*fourbar_analytic(q[0])[0], 0], atol=1e-12)
        lower = fourbar_analytic(q[0], upper=False)[0]
        pin.forwardKinematics(m, robot.data, previous)
        tip = pin.updateFramePlacement(m, robot.data, robot.frame_id("tool0")).translation
        np.testing.assert_allclose(tip, [*lower, 0], atol=1e-12)
    # fk_batch: as a path (continuous) from the reference, or row by row: the upper branch
    upper = np.array([[*fourbar_analytic(q[0])[0], 0] for q in Q])
    np.testing.assert_allclose(robot.fk_batch(Q)[:, :3, 3], upper, atol=1e-12)
    np.testing.assert_allclose(robot.fk_batch(Q, continuous=True)[:, :3, 3], upper, atol=1e-12)


def fourbar_dict(r1, r2, r3, r4, crank0, limits=(-math.pi, math.pi)):
    """A four-bar table with its reference (q = 0) at crank angle crank0, upper branch."""
    _, coupler, rocker = fourbar_analytic(crank0, r1, r2, r3, r4)
    return {
        "name": "fourbar_inline",
        "convention": "dh",
        "links": [
            {"name": "crank", "alpha": 0, "a": r2, "d": 0, "theta": crank0, "limits": list(limits)},
            {
                "name": "coupler",
                "alpha": 0,
                "a": r3,
                "d": 0,
                "theta": coupler - crank0,
                "passive": True,
            },
            {
                "name": "ground",
                "parent": "base",
                "alpha": 0,
                "a": r1,
                "d": 0,
                "theta": 0,
                "joint": "fixed",
            },
            {
                "name": "rocker",
                "parent": "ground",
                "alpha": 0,
                "a": r4,
                "d": 0,
                "theta": rocker,
                "passive": True,
            },
        ],
        "loops": [{"frames": ["coupler", "rocker"]}],
    }


@pytest.mark.slow
def test_non_grashof_fourbar_closes_only_in_its_range():
    # ground 0.6, crank 0.5, coupler 0.4, rocker 0.3: the loop closes while
    # |O4 - B| <= 0.7, i.e. |crank| <= acos(0.2) = 1.369 rad; reference crank = pi/3
    dims = (0.6, 0.5, 0.4, 0.3)
    robot = robokin.load(table_from_dict(fourbar_dict(*dims, math.pi / 3), source="nongrashof"))
    for crank in (0.5, 1.0, 1.3, 1.36):
        T = robot.fk([crank - math.pi / 3])
        np.testing.assert_allclose(T[:3, 3], [*fourbar_analytic(crank, *dims)[0], 0], atol=1e-12)
    for crank in (1.4, math.pi):
        with pytest.raises(ConvergenceError) as info:
            robot.fk([crank - math.pi / 3])
        message = str(info.value)
        assert message.startswith("nongrashof: loop 1 (frames coupler and rocker")
        assert "cannot close" in message and "closure residual" in message


def test_inline_fourbar_of_other_dimensions(rng):
    # a crank-rocker of other dimensions, reference at a random crank angle
    dims = (1.0, 0.3, 1.1, 0.8)
    crank0 = float(rng.uniform(-math.pi, math.pi))
    robot = robokin.load(table_from_dict(fourbar_dict(*dims, crank0)))
    for q in rng.uniform(-math.pi, math.pi, 15):
        T = robot.fk([q])
        np.testing.assert_allclose(
            T[:3, 3], [*fourbar_analytic(crank0 + q, *dims)[0], 0], atol=1e-12
        )
        assert np.linalg.norm(robot.closure_error(robot.full_q(np.array([q])))) < 1e-12


@pytest.mark.slow
def test_urdf_round_trip_is_the_same_closed_chain(tmp_path, rng):
    for source in ("parallelogram", str(FOURBAR)):
        robot = robokin.load(source)
        path = tmp_path / f"{robot.name}.urdf"
        path.write_text(urdf_from_table(robot.table))
        back = robokin.load(path)
        assert back.is_closed_chain and back.table is None
        assert back.nq == robot.nq and back.joint_names == robot.joint_names
        assert back.passive_joints == robot.passive_joints
        np.testing.assert_allclose(back.lower, robot.lower)
        np.testing.assert_allclose(back.upper, robot.upper)
        for q in rng.uniform(robot.lower, robot.upper, (10, robot.nq)):
            np.testing.assert_allclose(back.fk(q), robot.fk(q), atol=1e-12)
            np.testing.assert_allclose(back.jacobian(q), robot.jacobian(q), atol=1e-10)


def test_committed_urdf_records_the_loop():
    text = (ROOT / "urdf" / "parallelogram.urdf").read_text()
    assert '<robokin_loop frame_a="link_3" frame_b="link_4"/>' in text
    assert '<robokin_passive joint="joint_2"/>' in text
    assert '<robokin_passive joint="joint_3"/>' in text
    robot = robokin.load(ROOT / "urdf" / "parallelogram.urdf")
    np.testing.assert_allclose(
        robot.fk([0.1, 0.2]), robokin.load("parallelogram").fk([0.1, 0.2]), atol=1e-12
    )


@pytest.mark.slow
def test_standard_parsers_accept_the_closed_chain_urdf(tmp_path):
    path = ROOT / "urdf" / "parallelogram.urdf"
    yourdfpy = pytest.importorskip("yourdfpy")
    urdf = yourdfpy.URDF.load(str(path), load_meshes=False)
    q = [0.3, -0.5]
    robot = robokin.load("parallelogram")
    qp = robot.q_passive(q)
    urdf.update_cfg({"joint_1": q[0], "joint_2": qp[0], "joint_3": qp[1], "joint_4": q[1]})
    np.testing.assert_allclose(urdf.get_transform("tool0", "base_link"), robot.fk(q), atol=1e-9)
    mujoco = pytest.importorskip("mujoco")
    model = mujoco.MjModel.from_xml_string(path.read_text())
    assert model.njnt == 4
    model = pin.buildModelFromUrdf(str(path))
    assert model.nq == 4
    check = shutil.which("check_urdf")
    if check is None:
        pytest.skip("check_urdf not installed")
    result = subprocess.run([check, str(path)], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr


def test_xacro_writes_only_robokin_names():
    from robokin.description import xacro_from_table

    text = xacro_from_table(catalog.load_table("parallelogram"), include="robokin_macros.xacro")
    assert '<xacro:robokin_loop frame_a="link_3" frame_b="link_4"/>' in text
    assert '<xacro:robokin_passive joint="joint_2"/>' in text
    assert "'" not in text  # no row label (1', 3', 1'') reaches the xacro


def test_cli_fk_and_jacobian_take_the_active_joints(capsys):
    import json

    from robokin.cli.main import main

    assert main(["fk", "parallelogram", "--q", "0.1,-0.2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    np.testing.assert_allclose(
        out["T"], eq69(0.5, 0.6, math.pi + 0.1, math.pi / 2 - 0.2), atol=1e-12
    )
    urdf = str(ROOT / "urdf" / "parallelogram.urdf")
    assert main(["jacobian", urdf, "--q", "0.1,-0.2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    robot = robokin.load("parallelogram")
    np.testing.assert_allclose(
        out["J"], fd_jacobian(robot, np.array([0.1, -0.2]), "tool0"), atol=1e-7
    )
    assert main(["fk", "parallelogram", "--q", "0.1,-0.2,0.3"]) == 2
    assert "expected 2 joint values" in capsys.readouterr().err
