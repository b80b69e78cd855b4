"""MJCF export: MuJoCo loads it, and its frames are robokin's frames."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest
from mujoco_setup import mujoco, random_q, set_qpos

import robokin
from robokin import catalog
from robokin.export import export, mjcf
from robokin.extract.example_robots import urdf_path

FOREIGN = [
    ("ur_description/urdf/ur10_robot.urdf", "tool0"),
    ("panda_description/urdf/panda.urdf", "panda_hand"),
]


def load_export(robot, tmp_path, frame=None, actuators=False):
    written = export(robot, "mjcf", tmp_path / "arm.xml", frame=frame, actuators=actuators)
    assert written[0] == tmp_path / "arm.xml"
    return mujoco.MjModel.from_xml_path(str(tmp_path / "arm.xml")), written


def assert_site_follows_fk(model, robot, frame, seed=0):
    data = mujoco.MjData(model)
    site = model.site("tool0").id
    worst = 0.0
    for q in random_q(robot, np.random.default_rng(seed), 50):
        set_qpos(model, data, robot, q)
        mujoco.mj_kinematics(model, data)
        T = robot.fk(q, frame)
        worst = max(
            worst,
            np.abs(data.site_xpos[site] - T[:3, 3]).max(),
            np.abs(data.site_xmat[site].reshape(3, 3) - T[:3, :3]).max(),
        )
    assert worst < 1e-9


@pytest.mark.parametrize("name", catalog.names())
def test_catalog_arm_tool0_site_and_dh_frames_equal_fk(name, tmp_path):
    robot = robokin.load(name)
    model, _ = load_export(robot, tmp_path, actuators=True)
    assert_site_follows_fk(model, robot, "tool0")
    # every URDF link is a body of the same name, at robokin's frame (link_i = DH frame i)
    links = [link.get("name") for link in ET.fromstring(robot.urdf).iter("link")]
    data = mujoco.MjData(model)
    q = random_q(robot, np.random.default_rng(1), 1)[0]
    set_qpos(model, data, robot, q)
    mujoco.mj_kinematics(model, data)
    frames = robot.frames(q, links)
    for link in links:
        body = model.body(link).id
        np.testing.assert_allclose(data.xpos[body], frames[link][:3, 3], atol=1e-12)
        np.testing.assert_allclose(data.xmat[body].reshape(3, 3), frames[link][:3, :3], atol=1e-12)
    # joint ranges are the table's limits; actuators only on the active joints
    for name_, lower, upper in zip(robot.active_joints, robot.lower, robot.upper, strict=True):
        np.testing.assert_array_equal(model.joint(name_).range, [lower, upper])
    driven = {model.joint(model.actuator(k).trnid[0]).name for k in range(model.nu)}
    assert driven == set(robot.active_joints)


@pytest.mark.parametrize(("relative", "frame"), FOREIGN)
@pytest.mark.slow
def test_foreign_urdf_frame_and_meshes(relative, frame, tmp_path, capsys):
    robot = robokin.load(str(urdf_path(relative)))
    model, written = load_export(robot, tmp_path, frame=frame)
    assert_site_follows_fk(model, robot, frame)
    meshes = [p for p in written if p.parent == tmp_path / "arm_meshes"]
    assert model.nmesh == len(meshes) > 0  # copied beside the MJCF, every one used
    assert all(p.stat().st_size > 0 for p in meshes)


def test_mjcf_text_api_matches_the_written_file(tmp_path):
    robot = robokin.load("stanford")
    text = mjcf(robot)
    export(robot, "mjcf", tmp_path / "arm.xml")
    assert (tmp_path / "arm.xml").read_text() == text
    model = mujoco.MjModel.from_xml_string(text)
    assert model.nu == 0  # actuators are optional
    assert "meshdir" not in text


def test_mesh_outside_the_allowed_folders_is_not_copied(tmp_path, capsys):
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "secret.stl").write_bytes(b"solid x\nendsolid x\n")
    (tmp_path / "robot").mkdir()
    urdf = tmp_path / "robot" / "arm.urdf"
    link = (
        '<link name="{n}"><visual><geometry><mesh filename="{f}"/></geometry></visual>'
        '<inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01"'
        ' ixy="0" ixz="0" iyz="0"/></inertial></link>'
    )
    urdf.write_text(
        '<robot name="arm">'
        + link.format(n="base", f="../outside/secret.stl")
        + link.format(n="tip", f=str(outside / "secret.stl"))
        + '<joint name="j" type="revolute"><parent link="base"/><child link="tip"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        "</robot>"
    )
    out = tmp_path / "out"
    out.mkdir()
    written = export(robokin.load(str(urdf)), "mjcf", out / "arm.xml")
    assert written == [out / "arm.xml"]
    assert "secret" not in (out / "arm.xml").read_text()
    assert "skipped 2 mesh" in capsys.readouterr().err


def loaded_parallelogram(tmp_path):
    robot = robokin.load("parallelogram")
    model, _ = load_export(robot, tmp_path, actuators=True)
    return robot, model


@pytest.mark.parametrize("gravity", [(0, 0, -9.81), (0, -9.81, 0), (-9.81, 0, 0)])
@pytest.mark.slow
def test_parallelogram_stays_closed_under_gravity(gravity, tmp_path):
    """2 s under gravity (as exported: -z, normal to the arm's plane; and in its plane)."""
    robot, model = loaded_parallelogram(tmp_path)
    model.opt.gravity[:] = gravity
    a, b = model.site("loop_1_a").id, model.site("loop_1_b").id
    active = [model.joint(n).qposadr[0] for n in robot.active_joints]
    passive = [model.joint(n).qposadr[0] for n in robot.passive_joints]
    for q in random_q(robot, np.random.default_rng(2), 3):
        data = mujoco.MjData(model)
        set_qpos(model, data, robot, q)
        data.ctrl[:] = q  # the actuators hold still
        worst = 0.0
        while data.time < 2.0:
            mujoco.mj_step(model, data)
            worst = max(worst, np.linalg.norm(data.site_xpos[a] - data.site_xpos[b]))
        assert worst < 1e-6
        q_sim = data.qpos[active]
        assert np.abs(q_sim - q).max() < 1e-2  # held (a stiff servo sags a little)
        np.testing.assert_allclose(data.qpos[passive], robot.q_passive(q_sim), atol=1e-6)
        assert np.abs(data.qvel).max() < 1e-6  # at rest


def test_parallelogram_without_the_loop_constraint_falls_open(tmp_path):
    """The check above can fail: with the equality removed the loop opens under gravity."""
    robot, model = loaded_parallelogram(tmp_path)
    model.eq_active0[:] = 0
    model.opt.gravity[:] = (0, -9.81, 0)
    data = mujoco.MjData(model)
    q = np.zeros(robot.nq)
    set_qpos(model, data, robot, q)
    data.ctrl[:] = q
    while data.time < 0.5:
        mujoco.mj_step(model, data)
    a, b = model.site("loop_1_a").id, model.site("loop_1_b").id
    assert np.linalg.norm(data.site_xpos[a] - data.site_xpos[b]) > 1e-3


@pytest.mark.slow
def test_mimic_joint_becomes_a_joint_equality(tmp_path):
    robot = robokin.load(str(urdf_path("panda_description/urdf/panda.urdf")))
    model, _ = load_export(robot, tmp_path, frame="panda_hand")
    assert model.neq == 1 and model.eq_type[0] == mujoco.mjtEq.mjEQ_JOINT
    follower, leader = model.eq_obj1id[0], model.eq_obj2id[0]
    assert model.joint(follower).name == "panda_finger_joint2"
    assert model.joint(leader).name == "panda_finger_joint1"
    np.testing.assert_array_equal(model.eq_data[0, :5], [0, 1, 0, 0, 0])


def test_closed_chain_urdf_file_keeps_its_loop(tmp_path):
    """A URDF robokin wrote (no table) still carries the loop into the MJCF."""
    from robokin.description.urdf import urdf_from_table

    robot = robokin.load("parallelogram")
    (tmp_path / "par.urdf").write_text(urdf_from_table(robot.table))
    from_file = robokin.load(str(tmp_path / "par.urdf"))
    out = tmp_path / "out"
    out.mkdir()
    model, _ = load_export(from_file, out, actuators=True)
    assert model.neq == 1 and model.eq_type[0] == mujoco.mjtEq.mjEQ_CONNECT
    assert model.nu == 2  # the two active joints only
    assert_site_follows_fk(model, robot, "tool0")
