"""Every generated URDF: frames equal an independent DH product; every loader accepts it."""

from __future__ import annotations

import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
import zlib
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from conftest import pin_frames, random_q, random_table_dict, reference_frames

from robokin import catalog
from robokin.description import urdf_from_table, xacro_from_table
from robokin.dh import table_from_dict

ROOT = Path(__file__).resolve().parents[2]
N_RANDOM = 40


def random_tables():
    rng = np.random.default_rng(7)
    return [table_from_dict(random_table_dict(rng, name=f"rand{k}")) for k in range(N_RANDOM)]


def assert_frames_match(urdf, table, rng, samples=5):
    """Every frame of the URDF (in Pinocchio) equals the reference DH product."""
    for _ in range(samples):
        q = random_q(rng, table)
        expected = reference_frames(table, q)
        got = pin_frames(urdf, table, q)
        for name, T in expected.items():
            assert np.abs(got[name] - T).max() < 1e-12, name


TABLES = [catalog.load_table(n) for n in catalog.names()] + random_tables()
IDS = [t.name for t in TABLES]


@pytest.mark.parametrize("table", TABLES, ids=IDS)
@pytest.mark.slow
def test_every_frame_equals_independent_dh_product(table):
    rng = np.random.default_rng(zlib.crc32(table.name.encode()))
    assert_frames_match(urdf_from_table(table), table, rng)


@pytest.mark.parametrize("table", TABLES[:12], ids=IDS[:12])
@pytest.mark.slow
def test_structure_names_limits_visuals_inertials(table):
    root = ET.fromstring(urdf_from_table(table))
    assert root.get("name") == table.name
    links = {link.get("name"): link for link in root.findall("link")}
    joints = {j.get("name"): j for j in root.findall("joint")}
    assert {"base_link", "tool0"} <= set(links)
    assert {f"link_{i}" for i in range(table.n_rows + 1)} <= set(links)
    parents = {j.find("child").get("link") for j in joints.values()}
    assert "base_link" not in parents  # the root
    moving_below = set()
    for i, row in enumerate(table.rows, 1):
        joint = joints[f"joint_{i}"]
        assert joint.get("type") == row.joint
        if row.is_moving:
            limit = joint.find("limit")
            assert float(limit.get("lower")) == row.lower
            assert float(limit.get("upper")) == row.upper
            moving_below.add(joint.find("child").get("link"))
    # every link downstream of a moving joint has visuals and an inertial
    children = {}
    for j in joints.values():
        children.setdefault(j.find("parent").get("link"), []).append(j.find("child").get("link"))
    stack = list(moving_below)
    while stack:
        name = stack.pop()
        assert links[name].find("visual") is not None, name
        inertial = links[name].find("inertial")
        assert inertial is not None and float(inertial.find("mass").get("value")) > 0, name
        stack.extend(children.get(name, []))
    tool_colors = {v.find("material").get("name") for v in links["tool0"].findall("visual")}
    assert tool_colors == {"robokin_tool"}


@pytest.mark.parametrize("name", catalog.names())
@pytest.mark.slow
def test_loaders_accept_catalog_urdfs(name, tmp_path):
    urdf = urdf_from_table(catalog.load_table(name))
    path = tmp_path / f"{name}.urdf"
    path.write_text(urdf)
    check = shutil.which("check_urdf") or str(Path(sys.executable).parent / "check_urdf")
    result = subprocess.run([check, str(path)], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr

    import yourdfpy

    robot = yourdfpy.URDF.load(str(path), load_meshes=False)
    assert robot.validate()
    assert robot.base_link == "base_link"

    model = pin.buildModelFromUrdf(str(path))
    assert model.nq == len(catalog.load_table(name).moving_rows)
    visual = pin.buildGeomFromUrdfString(model, urdf, pin.GeometryType.VISUAL)
    assert visual.ngeoms > 0

    mujoco = pytest.importorskip("mujoco")
    mj = mujoco.MjModel.from_xml_string(urdf)
    assert mj.njnt == model.nq
    assert mj.ngeom == visual.ngeoms


@pytest.mark.slow
def test_yourdfpy_agrees_with_reference(tmp_path, rng):
    import yourdfpy

    for table in TABLES[:20]:
        path = tmp_path / f"{table.name}.urdf"
        path.write_text(urdf_from_table(table))
        robot = yourdfpy.URDF.load(str(path), load_meshes=False)
        q = random_q(rng, table)
        robot.update_cfg({f"joint_{i}": v for i, v in zip(table.moving_rows, q, strict=True)})
        expected = reference_frames(table, q)
        for name in ("tool0", f"link_{table.n_rows}"):
            got = robot.get_transform(name, "base_link")
            assert np.abs(got - expected[name]).max() < 1e-12


def test_mujoco_tool_site_matches(tmp_path, rng):
    mujoco = pytest.importorskip("mujoco")
    table = catalog.load_table("stanford")
    mj = mujoco.MjModel.from_xml_string(urdf_from_table(table))
    data = mujoco.MjData(mj)
    q = random_q(rng, table)
    data.qpos[:] = q
    mujoco.mj_kinematics(mj, data)
    body = mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_BODY, "tool0")
    expected = reference_frames(table, q)["tool0"]
    assert np.abs(data.xpos[body] - expected[:3, 3]).max() < 1e-9
    assert np.abs(data.xmat[body].reshape(3, 3) - expected[:3, :3]).max() < 1e-9


@pytest.mark.slow
def test_xacro_command_processes_committed_models(tmp_path):
    xacro_cmd = shutil.which("xacro") or str(Path(sys.executable).parent / "xacro")
    for name in ("stanford", "planar_3r_mdh"):
        out = subprocess.run(
            [xacro_cmd, str(ROOT / "xacro" / f"{name}.urdf.xacro")],
            capture_output=True,
            text=True,
            cwd=tmp_path,
        )
        assert out.returncode == 0, out.stderr
        assert ET.fromstring(out.stdout.encode()).get("name") == name
    # the self-contained form (robokin convert --xacro) processes anywhere too
    standalone = tmp_path / "alone.urdf.xacro"
    standalone.write_text(xacro_from_table(catalog.load_table("spherical")))
    out = subprocess.run([xacro_cmd, str(standalone)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr


@pytest.mark.slow
def test_committed_models_are_fresh():
    result = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "generate_models.py"), "--check"],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, "run scripts/generate_models.py:\n" + result.stdout


@pytest.mark.parametrize("table", TABLES[:20], ids=IDS[:20])
def test_no_text_reaches_xacro_evaluation(table):
    model = xacro_from_table(table, include="robokin_macros.xacro")
    assert "$" not in model  # no ${...} or $(...) in a model: only literal numbers and names


def _strip_banner(text):
    """Drop xacro's banner (it names the input file)."""
    return [ln for ln in text.splitlines() if not ln.startswith("<!-- |") and "=====" not in ln]


@pytest.mark.slow
def test_committed_urdf_equals_in_memory_conversion():
    for name in catalog.names():
        committed = (ROOT / "urdf" / f"{name}.urdf").read_text()
        fresh = urdf_from_table(catalog.load_table(name))
        assert _strip_banner(committed) == _strip_banner(fresh)


@pytest.mark.parametrize("convention", ["dh", "mdh"])
def test_near_gimbal_lock_origins_stay_exact(convention):
    """Rounded +-pi/2 (as in calibration reports) puts URDF origins next to pitch = pi/2."""
    table = table_from_dict(
        {
            "name": "near_lock",
            "convention": convention,
            "links": [
                {"alpha": -1.5707963, "a": 0.1, "d": 0.2, "theta": 1.5707963},
                {"alpha": 1.57079632679, "a": 0.3, "d": 0, "theta": -1.5707963, "joint": "fixed"},
                {
                    "alpha": -1.5707963,
                    "a": 0,
                    "d": 0.1,
                    "theta": 1.5707963267,
                    "sigma": 1,
                    "limits": [0, 0.5],
                },
            ],
            "tool": {"xyz": [0, 0, 0.1], "rpy": [0.3, 1.5707963, 0.2]},
        }
    )
    rng = np.random.default_rng(5)
    assert_frames_match(urdf_from_table(table), table, rng)
