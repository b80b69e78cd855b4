"""MJCF (MuJoCo's XML) from a robot's URDF, written body by body.

The URDF's kinematic tree is written directly (not through MuJoCo's URDF
import, which fuses fixed links unless told otherwise and knows no sites,
loops or actuators): every URDF
link becomes a body of the same name whose frame is the link frame, so
``link_i`` is still DH frame i and a site ``tool0`` marks the tool frame. A
URDF joint's origin is the child body's ``pos``/``quat`` (written as the
shortest text that reads back to the same double), its axis the MuJoCo
joint's axis, its ``<limit>`` the joint's ``range`` (a continuous joint has
none). Inertials keep their mass, centre of mass and full inertia (rotated
into the body frame). Visuals become geoms that never collide (``contype=0
conaffinity=0``; :mod:`robokin.export.mjcf_geoms`); collision geometry is
left out. A foreign URDF's mesh files
are confined as the viewer confines them (:mod:`robokin.viewer.assets`) and
copied beside the MJCF; MuJoCo cannot read COLLADA (``.dae``), so a link
whose visual is a ``.dae`` shows its collision mesh instead when that is an
STL or OBJ (else the visual is dropped, with one warning line).

A URDF ``<mimic>`` becomes an equality ``joint`` (follower = multiplier *
leader + offset). Closed chains: each ``<robokin_loop frame_a frame_b>`` becomes a site at
both frames' origins and an equality ``connect`` between the two sites
(stiff: see :data:`LOOP_SOLREF`), so MuJoCo keeps the loop closed; passive
joints (``<robokin_passive>``) get no actuator.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from robokin import names
from robokin.errors import DescriptionError, FrameNotFound
from robokin.export.mjcf_geoms import Geoms, Meshes, floats, num, nums, origin, place

LOOP_SOLREF = "0.002 1"  # [s, -]: time constant and damping ratio of the loop constraint
LOOP_SOLIMP = "0.9999 0.9999 0.001"  # impedance near 1: the loop holds to ~1e-8 m under load
TIMESTEP = 0.001  # [s]
INTEGRATOR = "Euler"  # the implicit ones let the stiff loop open by ~1e-5 m for a few ms
KP = 10000.0  # [N m/rad] or [N/m]: position actuator gain
KV = 300.0  # [N m s/rad] or [N s/m]: position actuator damping
WORLD = "world"  # a root link of this name is MuJoCo's worldbody itself
JOINT_TYPES = {"revolute": "hinge", "continuous": "hinge", "prismatic": "slide"}


class _Writer:
    def __init__(self, robot, frame: str, actuators: bool, meshes: Meshes, urdf_path):
        self.robot = robot
        self.frame = frame
        self.actuators = actuators
        self.meshes = meshes
        self.urdf_path = urdf_path
        self.source = robot.source or robot.name

    def fail(self, what: str, where: str = "URDF") -> DescriptionError:
        return DescriptionError(what, source=self.source, where=where)

    # ---------------------------------------------------------------- the URDF

    def read_urdf(self) -> ET.Element:
        from robokin.viewer.assets import confine_urdf

        text = self.robot.urdf
        if "filename" in text:
            text = confine_urdf(text, self.urdf_path, source=self.source)
        try:
            return ET.fromstring(text)
        except ET.ParseError as err:
            raise self.fail(f"not valid XML: {err}") from err

    def write(self) -> str:
        try:
            return self._write()
        except (ValueError, TypeError, AttributeError) as err:  # a URDF element robokin cannot use
            raise self.fail(f"cannot write the MJCF: {type(err).__name__}: {err}"[:240]) from err

    def _write(self) -> str:
        root = self.read_urdf()
        self.geoms = Geoms(root, self.meshes, self.urdf_path, self.source)
        links = {link.get("name"): link for link in root.findall("link")}
        children: dict[str, list[ET.Element]] = {}
        parents = set()
        for joint in root.findall("joint"):
            parent = joint.find("parent").get("link")
            child = joint.find("child").get("link")
            children.setdefault(parent, []).append(joint)
            parents.add(child)
        roots = [name for name in links if name not in parents]
        if len(roots) != 1:
            raise self.fail(f"expected one root link, found {len(roots)}: {roots[:5]}")
        if self.frame not in links:
            raise FrameNotFound(
                f"frame {self.frame!r} is not a link of the URDF (MJCF sites sit on links)",
                source=self.source,
                where="--frame",
            )
        self.links, self.children = links, children
        mujoco = ET.Element("mujoco", model=self.robot.name)
        compiler = ET.SubElement(mujoco, "compiler", angle="radian", autolimits="true")
        ET.SubElement(mujoco, "option", timestep=num(TIMESTEP), integrator=INTEGRATOR)
        default = ET.SubElement(mujoco, "default")
        ET.SubElement(
            ET.SubElement(default, "default", {"class": "visual"}),
            "geom",
            contype="0",
            conaffinity="0",
            group="1",
        )
        mujoco.append(self.geoms.asset)
        world = ET.SubElement(mujoco, "worldbody")
        self.body(world, roots[0], np.zeros(3), np.eye(3), None)
        self.loops(mujoco, root)
        if self.actuators:
            self.actuate(mujoco, root)
        self.geoms.finish(mujoco, compiler)
        ET.indent(mujoco, "  ")
        return ET.tostring(mujoco, encoding="unicode") + "\n"

    # ---------------------------------------------------------------- bodies

    def body(self, parent: ET.Element, name: str, xyz, R, joint: ET.Element | None) -> None:
        if name == WORLD:  # MuJoCo's own name for the world body: the link is the world
            body = parent
        else:
            body = ET.SubElement(parent, "body", name=name)
            place(body, xyz, R)
        link = self.links[name]
        if joint is not None and joint.get("type") != "fixed":
            self.joint(body, joint)
        if name != WORLD:
            self.inertial(body, link)
        for k, visual in enumerate(link.findall("visual")):
            self.geoms.visual(body, link, visual, k)
        if name == self.frame:
            ET.SubElement(body, "site", name=names.TOOL, size="0.01", rgba="0.85 0.1 0.1 1")
        for child_joint in self.children.get(name, []):
            child = child_joint.find("child").get("link")
            cxyz, cR = origin(child_joint, f"joint {child_joint.get('name')!r} origin")
            self.body(body, child, cxyz, cR, child_joint)

    def joint(self, body: ET.Element, joint: ET.Element) -> None:
        name, kind = joint.get("name"), joint.get("type")
        if kind not in JOINT_TYPES:
            raise self.fail(f"joint {name!r} of type {kind!r} has no MJCF form here", "joint")
        element = ET.SubElement(body, "joint", name=name, type=JOINT_TYPES[kind])
        axis_el = joint.find("axis")
        axis = floats(None if axis_el is None else axis_el.get("xyz"), 3, 0.0, name)
        if axis_el is None:
            axis = np.array([1.0, 0.0, 0.0])  # the URDF default
        element.set("axis", nums(axis))
        limit = joint.find("limit")
        if kind != "continuous" and limit is not None:
            lower = float(limit.get("lower", "0"))
            upper = float(limit.get("upper", "0"))
            if lower < upper:
                element.set("range", nums([lower, upper]))
        dynamics = joint.find("dynamics")
        if dynamics is not None and dynamics.get("damping"):
            element.set("damping", num(float(dynamics.get("damping"))))

    def inertial(self, body: ET.Element, link: ET.Element) -> None:
        inertial = link.find("inertial")
        if inertial is None:
            return
        mass_el = inertial.find("mass")
        mass = float(mass_el.get("value", "0")) if mass_el is not None else 0.0
        if not mass > 0.0:
            return
        xyz, R = origin(inertial, f"link {link.get('name')!r} inertial")
        el = inertial.find("inertia")
        get = (lambda key: float(el.get(key, "0"))) if el is not None else (lambda key: 0.0)
        ixx, iyy, izz = get("ixx"), get("iyy"), get("izz")
        ixy, ixz, iyz = get("ixy"), get("ixz"), get("iyz")
        inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        inertia = R @ inertia @ R.T
        ET.SubElement(
            body,
            "inertial",
            pos=nums(xyz),
            mass=num(mass),
            fullinertia=nums(
                [
                    inertia[0, 0],
                    inertia[1, 1],
                    inertia[2, 2],
                    inertia[0, 1],
                    inertia[0, 2],
                    inertia[1, 2],
                ]
            ),
        )

    # ---------------------------------------------------------------- loops, actuators

    def loops(self, mujoco: ET.Element, root: ET.Element) -> None:
        loops = root.findall(names.LOOP_TAG)
        mimics = [j for j in root.findall("joint") if j.find("mimic") is not None]
        if not loops and not mimics:
            return
        equality = ET.SubElement(mujoco, "equality")
        for joint in mimics:  # URDF <mimic>: q_follower = multiplier q_leader + offset
            mimic = joint.find("mimic")
            ET.SubElement(
                equality,
                "joint",
                name=f"{joint.get('name')}_mimic",
                joint1=joint.get("name"),
                joint2=mimic.get("joint"),
                polycoef=nums(
                    [float(mimic.get("offset", "0")), float(mimic.get("multiplier", "1")), 0, 0, 0]
                ),
            )
        bodies = {b.get("name"): b for b in mujoco.iter("body")}
        for k, loop in enumerate(loops, 1):
            sites = []
            for end in ("a", "b"):
                frame = loop.get(f"frame_{end}")
                if frame not in bodies:
                    raise self.fail(f"loop {k}: frame {frame!r} is not a link", names.LOOP_TAG)
                site = f"loop_{k}_{end}"
                ET.SubElement(bodies[frame], "site", name=site, size="0.005")
                sites.append(site)
            ET.SubElement(
                equality,
                "connect",
                name=f"loop_{k}",
                site1=sites[0],
                site2=sites[1],
                solref=LOOP_SOLREF,
                solimp=LOOP_SOLIMP,
            )

    def actuate(self, mujoco: ET.Element, root: ET.Element) -> None:
        joints = {j.get("name"): j for j in root.findall("joint")}
        actuator = ET.SubElement(mujoco, "actuator")
        for name in self.robot.active_joints:
            if joints.get(name) is None or joints[name].get("type") not in JOINT_TYPES:
                continue
            element = ET.SubElement(
                actuator, "position", name=f"{name}_position", joint=name, kp=num(KP), kv=num(KV)
            )
            if joints[name].get("type") != "continuous":
                element.set("inheritrange", "1")


def mjcf(
    robot,
    frame: str | None = None,
    actuators: bool = False,
    mesh_folder: str = "meshes",
    urdf_path: str | Path | None = None,
) -> str:
    """The MJCF text of a robot (see the module doc).

    Args:
        robot: A :class:`~robokin.kinematics.robot.Robot`.
        frame: The link that carries the ``tool0`` site (default: the robot's
            default frame, ``tool0`` for robokin's models).
        actuators: Add a position actuator on every active joint.
        mesh_folder: The ``meshdir`` mesh files are named in (relative to the MJCF).
        urdf_path: The URDF file (its folder resolves relative mesh paths);
            default: the robot's source when that is a URDF file.

    Returns:
        The MJCF text. Mesh files it names are listed by :func:`mjcf_files`.
    """
    return mjcf_files(robot, "model.xml", frame, actuators, mesh_folder, urdf_path)["model.xml"]


def mjcf_files(
    robot,
    name: str,
    frame: str | None = None,
    actuators: bool = False,
    mesh_folder: str | None = None,
    urdf_path: str | Path | None = None,
) -> dict[str, str | bytes]:
    """The files of an MJCF export: ``name`` (the MJCF) and its mesh files.

    Args:
        robot: A :class:`~robokin.kinematics.robot.Robot`.
        name: The MJCF file name (e.g. ``arm.xml``).
        frame: See :func:`mjcf`.
        actuators: See :func:`mjcf`.
        mesh_folder: Folder of the meshes beside the MJCF (default ``<stem>_meshes``).
        urdf_path: See :func:`mjcf`.

    Returns:
        Relative path -> content: the MJCF, and ``<mesh_folder>/<mesh>`` per mesh file.
    """
    from robokin.sources import is_urdf

    if urdf_path is None and robot.table is None and robot.source and is_urdf(robot.source):
        urdf_path = robot.source
    folder = mesh_folder or f"{Path(name).stem}_meshes"
    meshes = Meshes(folder)
    text = _Writer(robot, frame or robot.default_frame, actuators, meshes, urdf_path).write()
    files: dict[str, str | bytes] = {name: text}
    for path, file_name in meshes.files.items():
        files[f"{folder}/{file_name}"] = path.read_bytes()
    return files


def mjcf_export_files(
    robot, output: Path, frame: str | None = None, actuators: bool = False
) -> dict[str, str | bytes]:
    """The files of ``robokin export --format mjcf -o OUTPUT`` (relative to OUTPUT's folder)."""
    return mjcf_files(robot, Path(output).name, frame=frame, actuators=actuators)


__all__ = ["KP", "KV", "LOOP_SOLIMP", "LOOP_SOLREF", "mjcf", "mjcf_export_files", "mjcf_files"]
