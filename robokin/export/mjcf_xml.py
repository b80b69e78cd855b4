"""MJCF (MuJoCo's XML) from a robot's URDF, written body by body.

The URDF's kinematic tree is written directly (no MuJoCo URDF import, which
fuses fixed links and rounds nothing but renames nothing either): every URDF
link becomes a body of the same name whose frame is the link frame, so
``link_i`` is still DH frame i and a site ``tool0`` marks the tool frame. A
URDF joint's origin is the child body's ``pos``/``quat`` (written as the
shortest text that reads back to the same double), its axis the MuJoCo
joint's axis, its ``<limit>`` the joint's ``range`` (a continuous joint has
none). Inertials keep their mass, centre of mass and full inertia (rotated
into the body frame). Visuals become geoms that never collide (``contype=0
conaffinity=0``); collision geometry is left out. A foreign URDF's mesh files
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

import os
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin

from robokin import names
from robokin.errors import DescriptionError, FrameNotFound
from robokin.spatial import R_from_rpy

MESH_SUFFIXES = (".stl", ".obj", ".msh")  # what MuJoCo reads without plugins
LOOP_SOLREF = "0.002 1"  # [s, -]: time constant and damping ratio of the loop constraint
LOOP_SOLIMP = "0.9999 0.9999 0.001"  # impedance near 1: the loop holds to ~1e-8 m under load
TIMESTEP = 0.001  # [s]
INTEGRATOR = "Euler"  # the implicit ones let the stiff loop open by ~1e-5 m for a few ms
KP = 10000.0  # [N m/rad] or [N/m]: position actuator gain
KV = 300.0  # [N m s/rad] or [N s/m]: position actuator damping
WORLD = "world"  # a root link of this name is MuJoCo's worldbody itself
JOINT_TYPES = {"revolute": "hinge", "continuous": "hinge", "prismatic": "slide"}


def num(value: float) -> str:
    """A float as the shortest text that reads back to the same double."""
    value = float(value)
    if not np.isfinite(value):
        raise DescriptionError(f"non-finite value {value!r} cannot be written to MJCF")
    return "0" if value == 0.0 else repr(value)


def nums(values) -> str:
    """Floats separated by spaces."""
    return " ".join(num(v) for v in values)


def _floats(text: str | None, n: int, default: float, where: str) -> np.ndarray:
    if text is None:
        return np.full(n, default)
    try:
        values = np.array([float(v) for v in text.split()])
    except ValueError as err:
        raise DescriptionError(f"{where}: not numbers: {text[:60]!r}") from err
    if values.shape != (n,) or not np.all(np.isfinite(values)):
        raise DescriptionError(f"{where}: expected {n} finite numbers, got {text[:60]!r}")
    return values


def _origin(element: ET.Element | None, where: str) -> tuple[np.ndarray, np.ndarray]:
    """(xyz, R) of a URDF ``<origin>`` (identity when absent)."""
    origin = None if element is None else element.find("origin")
    if origin is None:
        return np.zeros(3), np.eye(3)
    xyz = _floats(origin.get("xyz"), 3, 0.0, where)
    rpy = _floats(origin.get("rpy"), 3, 0.0, where)
    return xyz, R_from_rpy(*rpy)


def _quat(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation matrix."""
    x, y, z, w = pin.Quaternion(np.asarray(R, dtype=float)).coeffs()
    return np.array([w, x, y, z])


def _place(element: ET.Element, xyz: np.ndarray, R: np.ndarray) -> None:
    if np.any(xyz != 0.0):
        element.set("pos", nums(xyz))
    if not np.array_equal(R, np.eye(3)):
        element.set("quat", nums(_quat(R)))


@dataclass
class Meshes:
    """Mesh files an MJCF refers to: source path -> file name in the mesh folder."""

    folder: str
    files: dict[Path, str] = field(default_factory=dict)
    skipped: list[str] = field(default_factory=list)

    def name(self, path: Path) -> str:
        """The asset/file name of a mesh (unique within the folder)."""
        if path not in self.files:
            stem, suffix = path.stem, path.suffix.lower()
            taken = set(self.files.values())
            name, k = f"{stem}{suffix}", 1
            while name in taken:
                k += 1
                name = f"{stem}_{k}{suffix}"
            self.files[path] = name
        return self.files[path]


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
        self.mesh_assets: dict[tuple[str, str | None], str] = {}
        root = self.read_urdf()
        self.materials = {
            m.get("name"): m.find("color").get("rgba")
            for m in root.findall("material")
            if m.find("color") is not None
        }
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
        self.asset = ET.Element("asset")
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
        mujoco.append(self.asset)
        world = ET.SubElement(mujoco, "worldbody")
        self.body(world, roots[0], np.zeros(3), np.eye(3), None)
        self.loops(mujoco, root)
        if self.actuators:
            self.actuate(mujoco, root)
        if len(self.asset) == 0:
            mujoco.remove(self.asset)
        if self.meshes.files:
            compiler.set("meshdir", self.meshes.folder)
        if self.meshes.skipped:
            shown = ", ".join(repr(s[-60:]) for s in self.meshes.skipped[:3])
            print(
                f"robokin: warning: {self.source}: {len(self.meshes.skipped)} visual mesh(es) "
                f"MuJoCo cannot read and without an STL/OBJ collision mesh left out: {shown}",
                file=sys.stderr,
            )
        ET.indent(mujoco, "  ")
        return ET.tostring(mujoco, encoding="unicode") + "\n"

    # ---------------------------------------------------------------- bodies

    def body(self, parent: ET.Element, name: str, xyz, R, joint: ET.Element | None) -> None:
        if name == WORLD:  # MuJoCo's own name for the world body: the link is the world
            body = parent
        else:
            body = ET.SubElement(parent, "body", name=name)
            _place(body, xyz, R)
        link = self.links[name]
        if joint is not None and joint.get("type") != "fixed":
            self.joint(body, joint)
        if name != WORLD:
            self.inertial(body, link)
        for k, visual in enumerate(link.findall("visual")):
            self.visual(body, link, visual, k)
        if name == self.frame:
            ET.SubElement(body, "site", name=names.TOOL, size="0.01", rgba="0.85 0.1 0.1 1")
        for child_joint in self.children.get(name, []):
            child = child_joint.find("child").get("link")
            cxyz, cR = _origin(child_joint, f"joint {child_joint.get('name')!r} origin")
            self.body(body, child, cxyz, cR, child_joint)

    def joint(self, body: ET.Element, joint: ET.Element) -> None:
        name, kind = joint.get("name"), joint.get("type")
        if kind not in JOINT_TYPES:
            raise self.fail(f"joint {name!r} of type {kind!r} has no MJCF form here", "joint")
        element = ET.SubElement(body, "joint", name=name, type=JOINT_TYPES[kind])
        axis_el = joint.find("axis")
        axis = _floats(None if axis_el is None else axis_el.get("xyz"), 3, 0.0, name)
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
        xyz, R = _origin(inertial, f"link {link.get('name')!r} inertial")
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

    # ---------------------------------------------------------------- visuals

    def rgba(self, visual: ET.Element) -> str | None:
        material = visual.find("material")
        if material is None:
            return None
        color = material.find("color")
        if color is not None and color.get("rgba"):
            return nums(_floats(color.get("rgba"), 4, 1.0, "material rgba"))
        text = self.materials.get(material.get("name"))
        return nums(_floats(text, 4, 1.0, "material rgba")) if text else None

    def visual(self, body: ET.Element, link: ET.Element, visual: ET.Element, k: int) -> None:
        geometry = visual.find("geometry")
        shape = geometry[0] if geometry is not None and len(geometry) else None
        if shape is None:
            return
        geom = ET.Element("geom", {"class": "visual", "name": f"{link.get('name')}_visual_{k}"})
        placed = visual  # the element whose <origin> places the geom
        if shape.tag == "cylinder":
            radius, length = float(shape.get("radius")), float(shape.get("length"))
            geom.set("type", "cylinder")
            geom.set("size", nums([radius, length / 2]))
        elif shape.tag == "box":
            geom.set("type", "box")
            geom.set("size", nums(_floats(shape.get("size"), 3, 0.0, "box size") / 2))
        elif shape.tag == "sphere":
            geom.set("type", "sphere")
            geom.set("size", num(float(shape.get("radius"))))
        elif shape.tag == "mesh":
            placed = self.mesh(geom, link, shape, visual)
            if placed is None:
                return
        else:
            return
        xyz, R = _origin(placed, f"link {link.get('name')!r} visual")
        _place(geom, xyz, R)
        rgba = self.rgba(visual)
        if rgba is not None:
            geom.set("rgba", rgba)
        body.append(geom)

    def mesh(
        self, geom: ET.Element, link: ET.Element, shape: ET.Element, visual: ET.Element
    ) -> ET.Element | None:
        """Fill a mesh geom; returns the element whose origin places it (None: left out)."""
        path = Path(shape.get("filename", ""))
        scale = shape.get("scale")
        if path.suffix.lower() not in MESH_SUFFIXES:
            replacement = self.collision_mesh(link)
            if replacement is None:
                self.meshes.skipped.append(str(path))
                return None
            path, scale, visual = replacement
        name = self.meshes.name(path)
        scale_text = None if scale is None else nums(_floats(scale, 3, 1.0, "mesh scale"))
        key = (name, scale_text)
        if key not in self.mesh_assets:  # one asset per (file, scale)
            asset_name = f"mesh_{name.rsplit('.', 1)[0]}"
            if any(n == name for n, _ in self.mesh_assets):
                asset_name += f"_scaled{len(self.mesh_assets)}"
            self.mesh_assets[key] = asset_name
            mesh = ET.SubElement(self.asset, "mesh", name=asset_name, file=name)
            if scale_text is not None:
                mesh.set("scale", scale_text)
        asset_name = self.mesh_assets[key]
        geom.set("type", "mesh")
        geom.set("mesh", asset_name)
        return visual

    def collision_mesh(self, link: ET.Element) -> tuple[Path, str | None, ET.Element] | None:
        """The link's first STL/OBJ collision mesh (confined), for a visual MuJoCo cannot read."""
        from robokin.viewer.assets import allowed_folders, resolve

        allowed = allowed_folders(self.urdf_path)
        base = Path(os.path.realpath(self.urdf_path)).parent if self.urdf_path else None
        for collision in link.findall("collision"):
            shape = collision.find("geometry/mesh")
            if shape is None:
                continue
            real = resolve(shape.get("filename", ""), allowed, base)
            if real is not None and real.suffix.lower() in MESH_SUFFIXES:
                return real, shape.get("scale"), collision
        return None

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
