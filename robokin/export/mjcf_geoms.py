"""MJCF geometry: a URDF link's visuals as MuJoCo geoms, and the mesh files they need.

Visuals become geoms of class ``visual`` (``contype=0 conaffinity=0``: they
never collide). Mesh files are the ones :func:`robokin.viewer.assets.confine_urdf`
left in the URDF (inside the allowed folders, within the size budget); MuJoCo
cannot read COLLADA (``.dae``), so such a visual is replaced by the link's
STL/OBJ collision mesh (confined the same way) when it has one, else left out.
Also the number and placement helpers the MJCF writer shares.
"""

from __future__ import annotations

import os
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin

from robokin.errors import DescriptionError
from robokin.spatial import R_from_rpy

MESH_SUFFIXES = (".stl", ".obj", ".msh")  # what MuJoCo reads without plugins


def num(value: float) -> str:
    """A float as the shortest text that reads back to the same double."""
    value = float(value)
    if not np.isfinite(value):
        raise DescriptionError(f"non-finite value {value!r} cannot be written to MJCF")
    return "0" if value == 0.0 else repr(value)


def nums(values) -> str:
    """Floats separated by spaces."""
    return " ".join(num(v) for v in values)


def floats(text: str | None, n: int, default: float, where: str) -> np.ndarray:
    """``n`` finite floats from URDF attribute text (``default`` each when absent)."""
    if text is None:
        return np.full(n, default)
    try:
        values = np.array([float(v) for v in text.split()])
    except ValueError as err:
        raise DescriptionError(f"{where}: not numbers: {text[:60]!r}") from err
    if values.shape != (n,) or not np.all(np.isfinite(values)):
        raise DescriptionError(f"{where}: expected {n} finite numbers, got {text[:60]!r}")
    return values


def origin(element: ET.Element | None, where: str) -> tuple[np.ndarray, np.ndarray]:
    """(xyz, R) of a URDF ``<origin>`` (identity when absent)."""
    origin = None if element is None else element.find("origin")
    if origin is None:
        return np.zeros(3), np.eye(3)
    xyz = floats(origin.get("xyz"), 3, 0.0, where)
    rpy = floats(origin.get("rpy"), 3, 0.0, where)
    return xyz, R_from_rpy(*rpy)


def quat(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation matrix."""
    x, y, z, w = pin.Quaternion(np.asarray(R, dtype=float)).coeffs()
    return np.array([w, x, y, z])


def place(element: ET.Element, xyz: np.ndarray, R: np.ndarray) -> None:
    """Set an MJCF element's ``pos`` and ``quat`` (left out when zero / identity)."""
    if np.any(xyz != 0.0):
        element.set("pos", nums(xyz))
    if not np.array_equal(R, np.eye(3)):
        element.set("quat", nums(quat(R)))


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


class Geoms:
    """The visual geoms and mesh assets of one MJCF.

    Args:
        root: The (confined) URDF's ``<robot>`` element (its named materials).
        meshes: Where the mesh files go.
        urdf_path: The URDF file (relative collision mesh paths), or None.
        source: Names the robot in the warning line.
    """

    def __init__(self, root: ET.Element, meshes: Meshes, urdf_path, source: str):
        from robokin.viewer.assets import Budget

        self.materials = {
            m.get("name"): m.find("color").get("rgba")
            for m in root.findall("material")
            if m.find("color") is not None
        }
        self.meshes = meshes
        self.urdf_path = urdf_path
        self.source = source
        self.asset = ET.Element("asset")
        self.mesh_assets: dict[tuple[str, str | None], str] = {}
        self.budget = Budget()

    def finish(self, mujoco: ET.Element, compiler: ET.Element) -> None:
        """Drop an empty ``<asset>``, set ``meshdir``, warn about visuals left out."""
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

    def rgba(self, visual: ET.Element) -> str | None:
        """A visual's colour (inline or a named material), or None."""
        material = visual.find("material")
        if material is None:
            return None
        color = material.find("color")
        if color is not None and color.get("rgba"):
            return nums(floats(color.get("rgba"), 4, 1.0, "material rgba"))
        text = self.materials.get(material.get("name"))
        return nums(floats(text, 4, 1.0, "material rgba")) if text else None

    def visual(self, body: ET.Element, link: ET.Element, visual: ET.Element, k: int) -> None:
        """Append the geom of a link's ``k``-th ``<visual>`` to ``body`` (if MuJoCo can draw it)."""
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
            geom.set("size", nums(floats(shape.get("size"), 3, 0.0, "box size") / 2))
        elif shape.tag == "sphere":
            geom.set("type", "sphere")
            geom.set("size", num(float(shape.get("radius"))))
        elif shape.tag == "mesh":
            placed = self.mesh(geom, link, shape, visual)
            if placed is None:
                return
        else:
            return
        xyz, R = origin(placed, f"link {link.get('name')!r} visual")
        place(geom, xyz, R)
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
        scale_text = None if scale is None else nums(floats(scale, 3, 1.0, "mesh scale"))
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
                if not self.budget.take(real):
                    return None
                return real, shape.get("scale"), collision
        return None


__all__ = ["MESH_SUFFIXES", "Geoms", "Meshes", "floats", "num", "nums", "origin", "place", "quat"]
