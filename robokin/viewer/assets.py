"""Mesh and texture files of a URDF, confined to the folders a user allows.

The viewer embeds mesh and texture bytes in its page, so a URDF must not be
able to name any file on the machine. :func:`confine_urdf` rewrites the URDF's
``<mesh filename>`` and ``<texture filename>`` to absolute paths of files
inside the allowed folders (:class:`AllowedFolders`: the URDF's own folder,
the ``--package-dir`` folders, ``ROS_PACKAGE_PATH``, example-robot-data's
share folder, and the ROS package holding the URDF: a ``package.xml`` in the
URDF's folder or its parent, in a folder only this user or root can write),
after resolving ``..``
and symbolic links; every other reference is removed before Pinocchio,
assimp or meshcat see it, with one warning line. A COLLADA file's texture
images (``<image><init_from>``) get the same treatment: one outside the
folders, or one that is not an image (PNG, JPEG, GIF, BMP, WebP), is dropped
from a sanitised copy of the file, which is what the viewer then loads.
Files past MAX_MESH_TOTAL_BYTES in all (each reference counted) are skipped too.
"""

from __future__ import annotations

import atexit
import os
import shutil
import stat
import sys
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

from robokin.errors import RobokinError
from robokin.limits import MAX_MESH_BYTES, MAX_MESH_TOTAL_BYTES
from robokin.textfile import read_bytes

IMAGE_MAGIC = (b"\x89PNG\r\n\x1a\n", b"\xff\xd8\xff", b"GIF87a", b"GIF89a", b"BM")
PACKAGE_XML_LEVELS = 2  # the URDF's folder and its parent (<pkg>/urdf/robot.urdf)
_TEMP: list[str] = []  # folders of sanitised COLLADA copies, removed at exit


@dataclass
class AllowedFolders:
    """The folders mesh and texture files may come from (real paths).

    Attributes:
        folders: Every allowed folder (files anywhere below them are allowed).
        package_dirs: Folders holding ROS packages: ``package://P/x`` is
            ``<dir>/P/x`` (or ``<dir>/x`` when the folder is package P).
        packages: Package name -> its folder (the ROS package of the URDF).
    """

    folders: list[Path] = field(default_factory=list)
    package_dirs: list[Path] = field(default_factory=list)
    packages: dict[str, Path] = field(default_factory=dict)

    def add_folder(self, folder: str | Path) -> None:
        """Allow a folder (ignored if it does not exist)."""
        real = Path(os.path.realpath(folder))
        if real.is_dir() and real not in self.folders:
            self.folders.append(real)

    def add_package_dir(self, folder: str | Path) -> None:
        """Allow a folder of packages (ignored if it does not exist)."""
        real = Path(os.path.realpath(folder))
        if real.is_dir():
            self.add_folder(real)
            if real not in self.package_dirs:
                self.package_dirs.append(real)

    def contains(self, path: Path) -> bool:
        """Whether a real path lies inside an allowed folder."""
        return any(path == f or f in path.parents for f in self.folders)


class Budget:
    """Bytes of mesh and texture files still allowed for one URDF (MAX_MESH_TOTAL_BYTES)."""

    def __init__(self, total: int | None = None):
        self.left = MAX_MESH_TOTAL_BYTES if total is None else total

    def take(self, path: Path) -> bool:
        """Charge a file's size; False (nothing charged) if it does not fit."""
        size = os.stat(path).st_size
        if size > self.left:
            return False
        self.left -= size
        return True


def _package_name(folder: Path) -> str:
    try:
        root = ET.fromstring(read_bytes(folder / "package.xml", RobokinError, 1_000_000))
        name = (root.findtext("name") or "").strip()
    except (RobokinError, ET.ParseError):
        name = ""
    return name or folder.name


def trusted_package_root(folder: Path) -> bool:
    """Whether a folder holding a ``package.xml`` may be a URDF's package root.

    Not when anyone else could have put the ``package.xml`` there: the folder
    must not be writable by others (``/tmp`` is) and the folder and the file
    must belong to this user or root.
    """
    try:
        info, xml = os.stat(folder), os.stat(folder / "package.xml")
    except OSError:
        return False
    owners = {0, os.getuid()}
    return not info.st_mode & stat.S_IWOTH and info.st_uid in owners and xml.st_uid in owners


def allowed_folders(urdf_path: str | Path | None, package_dirs=None) -> AllowedFolders:
    """The folders a URDF's meshes may come from.

    Args:
        urdf_path: The URDF file (its folder is allowed), or None (generated URDF).
        package_dirs: ``--package-dir`` folders.
    """
    from robokin.viewer.visuals import default_package_dirs

    allowed = AllowedFolders()
    for folder in [*(package_dirs or []), *default_package_dirs()]:
        allowed.add_package_dir(folder)
    for folder in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep):
        if folder:
            allowed.add_package_dir(folder)
    if urdf_path is not None:
        here = Path(os.path.realpath(urdf_path)).parent
        allowed.add_folder(here)
        for folder in [here, *list(here.parents)[: PACKAGE_XML_LEVELS - 1]]:
            if (folder / "package.xml").is_file() and trusted_package_root(folder):
                allowed.add_folder(folder)
                allowed.packages.setdefault(_package_name(folder), folder)
                break
    return allowed


def _candidates(uri: str, allowed: AllowedFolders, base: Path | None) -> list[Path]:
    """Where a URI may point, in the order Pinocchio would look."""
    if uri.startswith("package://"):
        package, _, rest = uri[len("package://") :].partition("/")
        if package in ("", ".", "..") or not rest:
            return []
        out = [allowed.packages[package] / rest] if package in allowed.packages else []
        for folder in allowed.package_dirs:
            out.append(folder / package / rest)
            if folder.name == package:
                out.append(folder / rest)
        return out
    if uri.startswith("file://"):
        uri = uri[len("file://") :]
    elif "://" in uri:
        return []  # http:// and the like: never fetched
    path = Path(uri)
    if path.is_absolute():
        return [path]
    return [base / path] if base is not None else []


def resolve(
    uri: str, allowed: AllowedFolders, base: Path | None, image: bool = False
) -> Path | None:
    """The real path of an allowed, readable, regular file that URI names, or None.

    Args:
        uri: ``package://``, ``file://``, absolute or relative (to ``base``) path.
        allowed: The allowed folders.
        base: Folder relative paths start from (the URDF's or COLLADA file's).
        image: Also require the file to start like an image (PNG, JPEG, GIF, BMP, WebP).
    """
    for candidate in _candidates(uri.strip(), allowed, base):
        if not os.path.lexists(candidate):
            continue
        real = Path(os.path.realpath(candidate))
        if not allowed.contains(real):
            return None
        try:
            st = os.stat(real)
        except OSError:
            return None
        if not stat.S_ISREG(st.st_mode) or st.st_size > MAX_MESH_BYTES:
            return None
        if image:
            try:
                with open(real, "rb") as handle:
                    head = handle.read(16)
            except OSError:
                return None
            webp = head[:4] == b"RIFF" and head[8:12] == b"WEBP"
            if not (webp or any(head.startswith(m) for m in IMAGE_MAGIC)):
                return None
        return real
    return None


def _local(tag: str) -> str:
    return tag.rsplit("}", 1)[-1]


def _temp_folder() -> Path:
    if not _TEMP:
        _TEMP.append(tempfile.mkdtemp(prefix="robokin-assets-"))
        atexit.register(shutil.rmtree, _TEMP[0], True)
    return Path(_TEMP[0])


def sanitised_collada(
    path: Path, allowed: AllowedFolders, skipped: list[str], budget: Budget | None = None
) -> Path | None:
    """A COLLADA file whose texture images are all allowed images.

    Returns ``path`` itself when every ``<image>`` is fine, a sanitised copy
    (bad images removed, kept ones as absolute paths) otherwise, or None when
    the file is not XML or declares entities. Dropped names go to ``skipped``.
    """
    try:
        raw = read_bytes(path, RobokinError, MAX_MESH_BYTES)
    except RobokinError:
        skipped.append(str(path))
        return None
    if b"<!ENTITY" in raw:
        skipped.append(str(path))
        return None
    try:
        root = ET.fromstring(raw)
    except ET.ParseError:
        skipped.append(str(path))
        return None
    parents = {child: parent for parent in root.iter() for child in parent}
    changed = False
    for image in [el for el in root.iter() if _local(el.tag) == "image"]:
        for init in [el for el in image.iter() if _local(el.tag) in ("init_from", "ref")]:
            text = (init.text or "").strip()
            if not text:
                continue
            real = resolve(text, allowed, path.parent, image=True)
            if real is not None and budget is not None and not budget.take(real):
                real = None
            if real is None:
                skipped.append(text)
                parents[image].remove(image)
                changed = True
                break
            init.text = str(real)
    if not changed:
        return path
    if root.tag.startswith("{"):
        ET.register_namespace("", root.tag[1:].split("}", 1)[0])
    fd, copy = tempfile.mkstemp(dir=_temp_folder(), prefix=f"{path.stem}-", suffix=path.suffix)
    with os.fdopen(fd, "wb") as handle:
        handle.write(ET.tostring(root, encoding="utf-8", xml_declaration=True))
    return Path(copy)


def confine_urdf(
    urdf: str, urdf_path: str | Path | None = None, package_dirs=None, source: str | None = None
) -> str:
    """The URDF with every mesh and texture reference confined (see the module doc).

    Args:
        urdf: The URDF text.
        urdf_path: Its file (relative paths and the URDF's folder), or None.
        package_dirs: ``--package-dir`` folders.
        source: Name for the warning line (default: ``urdf_path``).

    Returns:
        The text unchanged if it names no file, else a URDF whose ``<visual>``
        meshes and textures are absolute paths of allowed files; a visual
        whose mesh is not allowed is removed. One warning line on stderr
        names what was skipped.
    """
    if "filename" not in urdf:
        return urdf
    try:
        root = ET.fromstring(urdf)
    except ET.ParseError:
        return urdf  # the model was built from this text, so this does not happen
    allowed = allowed_folders(urdf_path, package_dirs)
    base = Path(os.path.realpath(urdf_path)).parent if urdf_path is not None else None
    skipped: list[str] = []
    budget = Budget()
    for link in root.iter("link"):
        for visual in list(link.findall("visual")):
            mesh = visual.find("geometry/mesh")
            if mesh is not None:
                uri = mesh.get("filename", "")
                real = resolve(uri, allowed, base)
                if real is not None and not budget.take(real):
                    real = None
                if real is not None and real.suffix.lower() == ".dae":
                    real = sanitised_collada(real, allowed, skipped, budget)
                elif real is None:
                    skipped.append(uri)
                if real is None:
                    link.remove(visual)
                    continue
                mesh.set("filename", str(real))
            for texture in visual.iter("texture"):
                uri = texture.get("filename", "")
                real = resolve(uri, allowed, base, image=True)
                if real is None:
                    skipped.append(uri)
                    texture.attrib.pop("filename", None)
                else:
                    texture.set("filename", str(real))
    for material in root.findall("material"):
        for texture in material.findall("texture"):
            if resolve(texture.get("filename", ""), allowed, base, image=True) is None:
                skipped.append(texture.get("filename", ""))
                material.remove(texture)
    if skipped:
        shown = ", ".join(repr(s[:80]) for s in skipped[:3]) + (" ..." if len(skipped) > 3 else "")
        print(
            f"robokin: warning: {source or urdf_path or 'URDF'}: skipped {len(skipped)} mesh or "
            f"texture file(s) outside the allowed folders, missing or not usable: {shown}",
            file=sys.stderr,
        )
    return ET.tostring(root, encoding="unicode")
