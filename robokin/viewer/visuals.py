"""An arm's URDF visuals: the geometry model, and meshcat objects for its shapes.

:func:`visual_model_from_urdf` builds Pinocchio's visual geometry model
(``package://`` URIs resolve against :func:`default_package_dirs` too; every
mesh and texture is confined to the allowed folders by
:mod:`robokin.viewer.assets` first);
:func:`load_visuals` puts it in the scene under ``<path>/visuals``: boxes,
spheres and cylinders directly (:func:`load_primitives`, quick), anything else
(meshes) through Pinocchio's MeshcatVisualizer. :func:`local_box` gives a
visual's bounding box for framing the camera.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin

from robokin.errors import DescriptionError
from robokin.viewer._deps import require_meshcat


def default_package_dirs() -> list[str]:
    """Folders that ``package://`` URIs resolve against by default.

    example-robot-data's share folder (so its URDFs show their meshes), when
    that package is installed; Pinocchio adds ``ROS_PACKAGE_PATH`` itself.
    """
    from robokin.extract.example_robots import robots_dir

    try:
        return [str(robots_dir().parents[1])]
    except DescriptionError:
        return []


def visual_model_from_urdf(model, urdf: str, package_dirs=None, source=None):
    """Pinocchio's visual geometry model of ``urdf`` for ``model``.

    Args:
        model: The arm's ``pinocchio.Model``.
        urdf: The URDF text.
        package_dirs: Folders ``package://`` URIs resolve against, before
            :func:`default_package_dirs`.
        source: Where the arm came from (for error messages).

    Raises:
        DescriptionError: A mesh is missing or cannot be read.
    """
    from robokin.description.model_io import captured_stderr, summary_from_stderr
    from robokin.viewer.assets import confine_urdf

    urdf = confine_urdf(urdf, _urdf_file(source), package_dirs, source=source)  # issue 16
    kwargs = {"package_dirs": [*(package_dirs or []), *default_package_dirs()]}
    with captured_stderr() as captured:
        try:
            geometry = pin.buildGeomFromUrdfString(model, urdf, pin.GeometryType.VISUAL, **kwargs)
        except Exception as err:  # an unreadable mesh
            failure = err
        else:
            failure = None
    if failure is not None:
        what = summary_from_stderr(str(failure), captured[0])
        raise DescriptionError(
            f"cannot load the visual geometry: {what}", source=source
        ) from failure
    if "could not parse visual" in captured[0].lower():  # urdfdom dropped it (a NaN size...)
        what = summary_from_stderr(captured[0], "a visual element")
        raise DescriptionError(f"cannot read a visual: {what}", source=source)
    check_visuals(geometry, source=source)
    return geometry


def _sizes(obj) -> dict[str, np.ndarray]:
    """The numbers that size and place one visual [m, or 1 for a scale]."""
    g = obj.geometry
    kind = type(g).__name__
    sizes = {"origin": np.asarray(obj.placement.homogeneous, dtype=float)}
    if kind == "Box":
        sizes["box size"] = 2.0 * np.asarray(g.halfSide, dtype=float)
    elif kind == "Sphere":
        sizes["sphere radius"] = np.array([float(g.radius)])
    elif kind == "Cylinder":
        sizes["cylinder size"] = np.array([float(g.radius), 2.0 * float(g.halfLength)])
    else:
        sizes["mesh scale"] = np.asarray(obj.meshScale, dtype=float)
        box = local_box(obj)
        if box is not None:
            sizes["mesh extent"] = np.concatenate(box)
    return sizes


def check_visuals(visual_model, source=None) -> None:
    """Refuse visuals whose size or origin is not finite or larger than MAX_VISUAL_SIZE.

    A page cannot draw a box of 1e30 m (the camera and the floor overflow), and
    a NaN origin draws nothing anywhere: either is an error in the URDF.

    Raises:
        DescriptionError: Naming the visual and the bad number.
    """
    from robokin.limits import MAX_VISUAL_SIZE

    for obj in visual_model.geometryObjects:
        for what, values in _sizes(obj).items():
            finite = np.isfinite(values)
            if np.all(finite) and np.max(np.abs(values), initial=0.0) <= MAX_VISUAL_SIZE:
                continue
            if np.all(finite):
                worst, limit = np.max(np.abs(values)), f"larger than {MAX_VISUAL_SIZE:g} m"
            else:
                worst, limit = values[~finite].flat[0], "not finite"
            raise DescriptionError(
                f"visual {obj.name[:80]!r}: {what} {float(worst):g} is {limit}", source=source
            )


def _urdf_file(source) -> Path | None:
    """The URDF file a robot came from (its folder is allowed for meshes), or None."""
    from robokin.sources import is_urdf

    if source is None or not is_urdf(source):
        return None
    path = Path(str(source))
    return path if path.is_file() else None


PRIMITIVES = ("Box", "Sphere", "Cylinder")


def local_box(obj) -> tuple[np.ndarray, np.ndarray] | None:
    """(lower, upper) corners of a geometry's box in its own frame [m], or None."""
    geom = obj.geometry
    try:
        geom.computeLocalAABB()
        box = geom.aabb_local
        lo, hi = np.array(box.min_, dtype=float), np.array(box.max_, dtype=float)
    except Exception:  # no bounding box for this kind of geometry
        return None
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        return None
    scale = np.asarray(obj.meshScale, dtype=float)
    return np.minimum(lo * scale, hi * scale), np.maximum(lo * scale, hi * scale)


def color_int(rgba) -> int:
    """The 0xRRGGBB integer of an RGBA colour with components in [0, 1]."""
    return int(rgba[0] * 255) * 256**2 + int(rgba[1] * 255) * 256 + int(rgba[2] * 255)


def load_primitives(vis, path: str, visual_model) -> bool:
    """Draw boxes, spheres and cylinders as Pinocchio's MeshcatVisualizer does.

    Returns False (drawing nothing) if any visual is something else (a mesh...).
    """
    objs = visual_model.geometryObjects
    if any(type(o.geometry).__name__ not in PRIMITIVES for o in objs):
        return False
    mg = require_meshcat().geometry
    cylinder_z = np.array([[1.0, 0, 0, 0], [0, 0, -1.0, 0], [0, 1.0, 0, 0], [0, 0, 0, 1.0]])

    class ZCylinder(mg.Cylinder):  # meshcat cylinders run along y, URDF ones along z
        def intrinsic_transform(self):
            return cylinder_z

    for o in objs:
        g = o.geometry
        kind = type(g).__name__
        if kind == "Box":
            shape = mg.Box([float(v) for v in 2.0 * np.asarray(g.halfSide)])
        elif kind == "Sphere":
            shape = mg.Sphere(float(g.radius))
        else:
            shape = ZCylinder(2.0 * float(g.halfLength), float(g.radius))
        material = mg.MeshPhongMaterial()
        material.color = color_int(o.meshColor)
        if float(o.meshColor[3]) != 1.0:
            material.transparent = True
            material.opacity = float(o.meshColor[3])
        vis[f"{path}/visuals/{o.name}"].set_object(shape, material)
    return True


def load_visuals(vis, path: str, model, data, visual_model, visual_data):
    """Put the visuals under ``<path>/visuals``; returns Pinocchio's visualizer if it was used.

    Args:
        vis: The scene's ``meshcat.Visualizer``.
        path: The arm's node path (``robokin/<name>``).
        model: The arm's ``pinocchio.Model``.
        data: Its ``pinocchio.Data``.
        visual_model: Its visual ``pinocchio.GeometryModel``.
        visual_data: The visual model's ``pinocchio.GeometryData``.

    Returns:
        None if every visual is a primitive (drawn by :func:`load_primitives`),
        else the ``MeshcatVisualizer`` that loaded them.
    """
    if load_primitives(vis, path, visual_model):
        return None
    # meshes or exotic shapes: Pinocchio's loader (slow to import: ~2 s)
    from pinocchio.visualize import MeshcatVisualizer

    viz = MeshcatVisualizer(model, None, visual_model, data=data, visual_data=visual_data)
    viz.initViewer(viewer=vis)
    viz.loadViewerModel(rootNodeName=path)
    return viz
