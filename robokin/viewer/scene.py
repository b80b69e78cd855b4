"""The meshcat scene: arms (URDF visuals), DH frame triads, labels, points, animations.

A :class:`Scene` records meshcat commands in-process (:class:`SceneWindow`), so
the same scene can be written as a standalone page (:meth:`Scene.html`) or
served live (:mod:`robokin.viewer.server`). Every arm lives under
``/meshcat/robokin/<name>`` with the children ``visuals`` (Pinocchio's
MeshcatVisualizer nodes), ``frames/<frame>`` (a triad and a text label) and any
overlays (``points/<name>``, ``paths/<name>``); each group can be hidden with
the meshcat control panel's scene tree.

Configurations: :meth:`ArmView.display` takes the arm's q. ``q_map`` turns it
into the full Pinocchio q (for a closed chain: the active joints -> all joints
with the loop closed). By default the robot's own ``full_q(q)`` method is used
if it has one, else q must already be the model's q.
"""

from __future__ import annotations

import functools
import io
import re
from collections.abc import Callable, Iterable, Sequence

import numpy as np
import pinocchio as pin

from robokin.errors import DescriptionError, JointError
from robokin.viewer._deps import require_meshcat
from robokin.viewer.window import SceneWindow, page_from_messages

DH_FRAME = re.compile(r"^(link_\d+|tool0)$")
AXIS_COLORS = (0xE02020, 0x20B020, 0x2050E0)  # x red, y green, z blue
ROOT = "robokin"
FLOOR = "floor"  # the scene's floor node, ``/meshcat/robokin/floor``
FOV_DEG = 40.0  # vertical field of view the pages set (meshcat's default is 75)
ASPECT = 4.0 / 3.0  # the picture shape :meth:`Scene.frame_camera` frames for
LABEL_HEIGHT = 0.028  # frame labels: fraction of the picture height, at any zoom
TITLE_HEIGHT = 0.04  # catalog name labels
COINCIDENT = 0.2  # frames closer than this many axis lengths share one label


def default_package_dirs() -> list[str]:
    """Folders that ``package://`` URIs resolve against by default.

    example-robot-data's share folder (so its URDFs show their meshes), when
    that package is installed; Pinocchio adds ``ROS_PACKAGE_PATH`` itself.
    """
    from robokin.errors import DescriptionError
    from robokin.extract.example_robots import robots_dir

    try:
        return [str(robots_dir().parents[1])]
    except DescriptionError:
        return []


def _frame_sort_key(name: str):
    m = re.match(r"^link_(\d+)$", name)
    return (0, int(m.group(1))) if m else (1, 0)


def label_png(text: str, px: int = 64) -> tuple[bytes, float]:
    """A PNG of ``text`` (dark on a translucent white box); returns (png, width/height)."""
    from PIL import Image, ImageDraw, ImageFont

    try:
        font = ImageFont.load_default(size=int(px * 0.8))
    except TypeError:  # Pillow < 10.1: fixed-size bitmap font
        font = ImageFont.load_default()
    probe = ImageDraw.Draw(Image.new("RGBA", (1, 1)))
    left, top, right, bottom = probe.textbbox((0, 0), text, font=font)
    w, h = right - left + px // 3, px
    img = Image.new("RGBA", (w, h), (255, 255, 255, 0))
    draw = ImageDraw.Draw(img)
    draw.rounded_rectangle((0, 0, w - 1, h - 1), radius=px // 6, fill=(255, 255, 255, 190))
    draw.text(
        ((w - (right - left)) / 2 - left, (h - (bottom - top)) / 2 - top),
        text,
        fill=(20, 20, 20, 255),
        font=font,
    )
    buf = io.BytesIO()
    img.save(buf, format="PNG")
    return buf.getvalue(), w / h


def _sprite(png: bytes, width: float, height: float, screen: bool = False):
    """A camera-facing text sprite (three.js Sprite + SpriteMaterial).

    Args:
        png: The picture.
        width: Width [m], or with ``screen`` a fraction of the picture height
            (times 2 tan(fov/2), three.js' unit for such sprites).
        height: Height, in the same unit.
        screen: Keep the same size on screen whatever the zoom.
    """
    mg = require_meshcat().geometry

    class Sprite(mg.Object):
        def __init__(self):
            mg.SceneElement.__init__(self)

        def lower(self):
            data = {
                "metadata": {"version": 4.5, "type": "Object"},
                "geometries": [],
                "materials": [],
                "textures": [],
                "images": [],
            }
            texture = mg.ImageTexture(mg.PngImage(png))
            material = {
                "uuid": self.uuid + "-m",
                "type": "SpriteMaterial",
                "color": 0xFFFFFF,
                "transparent": True,
                "depthTest": False,
                "sizeAttenuation": not screen,
                "map": texture.lower_in_object(data),
            }
            data["materials"].append(material)
            data["object"] = {
                "uuid": self.uuid,
                "type": "Sprite",
                "material": material["uuid"],
                "renderOrder": 10,
                "matrix": list(np.diag([width, height, 1.0, 1.0]).flatten()),
            }
            return data

    return Sprite()


def _cylinder_along(axis: int, length: float, radius: float) -> np.ndarray:
    """Pose of a meshcat cylinder (along its y) laid along x/y/z, from 0 to length."""
    T = np.eye(4)
    if axis == 0:
        T[:3, :3] = [[0, 1, 0], [-1, 0, 0], [0, 0, 1]]  # y -> x
    elif axis == 2:
        T[:3, :3] = [[1, 0, 0], [0, 0, -1], [0, 1, 0]]  # y -> z
    T[axis, 3] = length / 2.0
    return T


@functools.lru_cache(maxsize=8)
def _floor_png(cells: int, px: int = 1024) -> bytes:
    """A floor texture: ``cells`` x ``cells`` grid, fading to transparent at the rim."""
    from PIL import Image, ImageDraw

    cell = px / cells
    img = Image.new("L", (px, px), 247)
    draw = ImageDraw.Draw(img)
    for k in range(cells + 1):
        v = round(k * cell)
        shade, width = (178, 3) if k % 5 == 0 else (214, 2)
        draw.line([(v, 0), (v, px)], fill=shade, width=width)
        draw.line([(0, v), (px, v)], fill=shade, width=width)
    y, x = np.mgrid[0:px, 0:px]
    r = np.hypot(x - px / 2, y - px / 2) / (px / 2)
    t = np.clip((r - 0.45) / 0.55, 0.0, 1.0)
    alpha = (235 * (1.0 - t * t * (3 - 2 * t))).astype(np.uint8)
    out = Image.merge("LA", (img, Image.fromarray(alpha)))
    buf = io.BytesIO()
    out.save(buf, format="PNG", compress_level=6)
    return buf.getvalue()


def _screen_size(fraction: float) -> float:
    """Sprite scale (screen-fixed sprites) for a height of ``fraction`` of the picture."""
    return fraction * 2.0 * np.tan(np.radians(FOV_DEG) / 2.0)


PRIMITIVES = ("Box", "Sphere", "Cylinder")


def _local_box(obj) -> tuple[np.ndarray, np.ndarray] | None:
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


def _color_int(rgba) -> int:
    return int(rgba[0] * 255) * 256**2 + int(rgba[1] * 255) * 256 + int(rgba[2] * 255)


def _load_primitives(vis, path: str, visual_model) -> bool:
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
        material.color = _color_int(o.meshColor)
        if float(o.meshColor[3]) != 1.0:
            material.transparent = True
            material.opacity = float(o.meshColor[3])
        vis[f"{path}/visuals/{o.name}"].set_object(shape, material)
    return True


class ArmView:
    """One arm in a :class:`Scene`.

    Attributes:
        robot: The :class:`robokin.kinematics.Robot` (or any object with
            ``model``, ``urdf``, ``name``).
        name: Node name in the scene (``/meshcat/robokin/<name>``).
        offset: (4, 4) pose of the arm's ``base_link`` in the scene.
        frames: Frame names drawn as triads.
        axis_length: Triad length [m].
    """

    def __init__(
        self,
        scene: Scene,
        robot,
        name: str,
        offset=None,
        frames=None,
        labels: bool = True,
        show_frames: bool = True,
        package_dirs=None,
        q_map: Callable | None = None,
    ):
        mc = require_meshcat()
        self.scene, self.robot, self.name = scene, robot, name
        self.model = robot.model
        self.data = self.model.createData()
        self.path = f"{ROOT}/{name}"
        self.offset = np.eye(4) if offset is None else np.asarray(offset, dtype=float)
        self.q_map = q_map if q_map is not None else getattr(robot, "full_q", None)
        kwargs = {"package_dirs": [*(package_dirs or []), *default_package_dirs()]}
        try:
            self.visual_model = pin.buildGeomFromUrdfString(
                self.model, robot.urdf, pin.GeometryType.VISUAL, **kwargs
            )
        except Exception as err:  # missing meshes / package:// without package_dirs
            raise DescriptionError(
                f"cannot load the visual geometry: {err}", source=getattr(robot, "source", None)
            ) from err
        self.visual_data = self.visual_model.createData()
        self._scales = [np.append(o.meshScale, 1.0) for o in self.visual_model.geometryObjects]
        self._visual_ids = {
            name: k for k, name in enumerate(o.name for o in self.visual_model.geometryObjects)
        }
        if not _load_primitives(scene.vis, self.path, self.visual_model):
            # meshes or exotic shapes: Pinocchio's loader (slow to import: ~2 s)
            from pinocchio.visualize import MeshcatVisualizer

            self.viz = MeshcatVisualizer(
                self.model, None, self.visual_model, data=self.data, visual_data=self.visual_data
            )
            self.viz.initViewer(viewer=scene.vis)
            self.viz.loadViewerModel(rootNodeName=self.path)
        scene.vis[self.path].set_transform(self.offset)

        names = [f.name for f in self.model.frames]
        if frames is None:
            frames = sorted((n for n in names if DH_FRAME.match(n)), key=_frame_sort_key)
            if not frames:  # a foreign URDF: its links
                frames = [
                    f.name
                    for f in self.model.frames
                    if f.type == pin.FrameType.BODY and f.name != "universe"
                ]
        self.frames = list(frames)
        self.frame_ids = [self.model.getFrameId(f) for f in self.frames]
        q0 = self.home()
        P = self._origins(q0)
        reach = float(np.max(np.linalg.norm(P - P[:1], axis=1))) if len(P) else 0.5
        self.axis_length = float(np.clip(0.12 * max(reach, 0.2), 0.03, 0.15))
        self.label_groups = self._label_groups() if labels else []
        if self.frames:
            self._draw_frames(mc, labels)
            self.show_frames(show_frames)
        self.display(q0)

    # configurations -------------------------------------------------------------
    @property
    def nq(self) -> int:
        """Number of joint values :meth:`display` takes."""
        return int(getattr(self.robot, "nq", self.model.nq))

    def limits(self) -> tuple[np.ndarray, np.ndarray]:
        """Joint ranges (lower, upper) for sweeps, infinite ones clipped to [-pi, pi]."""
        lower = np.asarray(getattr(self.robot, "lower", self.model.lowerPositionLimit), float)
        upper = np.asarray(getattr(self.robot, "upper", self.model.upperPositionLimit), float)
        lower = np.where(np.isfinite(lower) & (lower > -1e3), lower, -np.pi)
        upper = np.where(np.isfinite(upper) & (upper < 1e3), upper, np.pi)
        return lower, upper

    def home(self) -> np.ndarray:
        """Zero, clipped into the joint limits."""
        lower, upper = self.limits()
        return np.clip(np.zeros(self.nq), lower, upper)

    def full_q(self, q) -> np.ndarray:
        """The Pinocchio q for the arm's q (via ``q_map`` for closed chains)."""
        q = np.asarray(q, dtype=float).reshape(-1)
        if self.q_map is not None:
            q = np.asarray(self.q_map(q), dtype=float).reshape(-1)
        if q.shape != (self.model.nq,):
            raise JointError(
                f"expected {self.model.nq} joint values, got {q.size}",
                source=getattr(self.robot, "source", None),
            )
        if not np.all(np.isfinite(q)):
            raise JointError(
                f"joint values must be finite, got {q.tolist()}",
                source=getattr(self.robot, "source", None),
            )
        return q

    def sample_q(self, n: int = 8, seed: int = 0) -> list[np.ndarray]:
        """Home, plus ``n`` seeded random configurations within the limits."""
        lower, upper = self.limits()
        rng = np.random.default_rng(seed)
        return [self.home()] + [rng.uniform(lower, upper) for _ in range(n)]

    def _valid(self, qs) -> list[np.ndarray]:
        """The configurations of ``qs`` that ``full_q`` accepts (closed chains may not)."""
        out = []
        for q in qs:
            try:
                self.full_q(q)
            except Exception:  # a loop that cannot close there
                continue
            out.append(q)
        return out

    def _label_groups(self) -> list[list[str]]:
        """Frames whose origins coincide (within COINCIDENT axis lengths) at every sample q."""
        qs = self._valid(self.sample_q(6, seed=1)) or [self.home()]
        P = np.stack([self._origins(q) for q in qs])  # (S, n, 3)
        tol = COINCIDENT * self.axis_length
        groups: list[list[int]] = []
        for k in range(len(self.frames)):
            for g in groups:
                if np.max(np.linalg.norm(P[:, k] - P[:, g[0]], axis=1)) < tol:
                    g.append(k)
                    break
            else:
                groups.append([k])
        return [[self.frames[k] for k in g] for g in groups]

    def bounds_points(self, q) -> np.ndarray:
        """(M, 3) points bounding the arm at q, in the arm's base [m].

        The frame origins and the corners of every visual's bounding box.
        """
        q = self.full_q(q)
        pin.framesForwardKinematics(self.model, self.data, q)
        pin.updateGeometryPlacements(self.model, self.data, self.visual_model, self.visual_data)
        pts = [self.data.oMf[i].translation for i in self.frame_ids]
        signs = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1).T
        for k, obj in enumerate(self.visual_model.geometryObjects):
            box = _local_box(obj)
            if box is None:
                continue
            lo, hi = box
            corners = (lo + hi) / 2 + signs * (hi - lo) / 2
            M = self.visual_data.oMg[k]
            pts.extend(corners @ M.rotation.T + M.translation)
        return np.array(pts, dtype=float).reshape(-1, 3)

    def bounds_in_scene(self, qs) -> np.ndarray:
        """:meth:`bounds_points` at each q of ``qs``, stacked, in scene coordinates [m]."""
        P = np.vstack([self.bounds_points(q) for q in qs])
        return P @ self.offset[:3, :3].T + self.offset[:3, 3]

    def _origins(self, q) -> np.ndarray:
        pin.framesForwardKinematics(self.model, self.data, self.full_q(q))
        return np.array([self.data.oMf[i].translation for i in self.frame_ids]).reshape(-1, 3)

    def node_paths(self) -> list[str]:
        """The animated nodes (relative to the arm), in :meth:`transforms_batch` order."""
        return [f"visuals/{o.name}" for o in self.visual_model.geometryObjects] + [
            f"frames/{name}" for name in self.frames
        ]

    def transforms_batch(self, Q) -> np.ndarray:
        """(N, K, 4, 4) transforms of the :meth:`node_paths` in the arm's base, per q of Q."""
        Q = np.atleast_2d(np.asarray(Q, dtype=float))
        nv = len(self.visual_model.geometryObjects)
        out = np.empty((len(Q), nv + len(self.frames), 4, 4))
        model, data, vmodel, vdata = self.model, self.data, self.visual_model, self.visual_data
        for n, q in enumerate(Q):
            pin.framesForwardKinematics(model, data, self.full_q(q))
            pin.updateGeometryPlacements(model, data, vmodel, vdata)
            for k in range(nv):
                out[n, k] = vdata.oMg[k].homogeneous
            for k, fid in enumerate(self.frame_ids):
                out[n, nv + k] = data.oMf[fid].homogeneous
        if nv:  # meshcat scales a mesh by its transform's columns
            out[:, :nv] *= np.array(self._scales)[None, :, None, :]
        return out

    def transforms(self, q) -> dict[str, np.ndarray]:
        """Node path (relative to the arm) -> (4, 4) transform in the arm's base, at q."""
        T = self.transforms_batch(q)[0]
        return dict(zip(self.node_paths(), T, strict=True))

    def display(self, q) -> None:
        """Show the arm at q (live: every browser connected to the server updates)."""
        for rel, T in self.transforms(q).items():
            self.scene.vis[f"{self.path}/{rel}"].set_transform(T)
        self.q = np.asarray(q, dtype=float).reshape(-1)

    def origins_in_scene(self, q) -> np.ndarray:
        """(n, 3) origins of the drawn frames in scene coordinates [m]."""
        P = self._origins(q)
        return P @ self.offset[:3, :3].T + self.offset[:3, 3]

    # drawing ----------------------------------------------------------------
    def _draw_frames(self, mc, labels: bool) -> None:
        mg = mc.geometry
        L, r = self.axis_length, self.axis_length * 0.05
        for name in self.frames:
            node = self.scene.vis[f"{self.path}/frames/{name}"]
            for axis, color in enumerate(AXIS_COLORS):
                part = node["xyz"[axis]]
                part.set_object(mg.Cylinder(L, r), mg.MeshLambertMaterial(color=color))
                part.set_transform(_cylinder_along(axis, L, r))
        if not labels:
            return
        h = _screen_size(LABEL_HEIGHT)
        for group in self.label_groups:  # one label per place: "link_3, link_4, link_5"
            png, aspect = label_png(", ".join(group))
            sprite = self.scene.vis[f"{self.path}/frames/{group[0]}/label"]
            sprite.set_object(_sprite(png, h * aspect, h, screen=True))
            sprite.set_transform(pin.SE3(np.eye(3), np.array([0.3, 0.3, 0.45]) * L).homogeneous)

    def show_frames(self, visible: bool = True) -> None:
        """Show or hide every triad and label of this arm."""
        self.scene.vis[f"{self.path}/frames"].set_property("visible", bool(visible))

    def show_labels(self, visible: bool = True) -> None:
        """Show or hide the frame labels only."""
        for group in self.label_groups:
            self.scene.vis[f"{self.path}/frames/{group[0]}/label"].set_property(
                "visible", bool(visible)
            )

    def add_points(
        self, points, name: str = "workspace", color=(0.2, 0.5, 0.9), size: float | None = None
    ) -> None:
        """Overlay a point cloud (N, 3) given in the arm's base frame [m].

        Args:
            points: (N, 3) positions, e.g. sampled tool0 positions.
            name: Overlay node name (``points/<name>``).
            color: RGB in [0, 1], one for all or (N, 3).
            size: Point size [m]; default from the arm's size.
        """
        mg = require_meshcat().geometry
        P = np.asarray(points, dtype=float)
        if P.ndim != 2 or P.shape[1] != 3 or len(P) == 0:
            raise ValueError(f"points must be a non-empty (N, 3) array, got shape {P.shape}")
        C = np.broadcast_to(np.asarray(color, dtype=float), P.shape)
        size = 0.06 * self.axis_length if size is None else size
        self.scene.vis[f"{self.path}/points/{name}"].set_object(
            mg.PointCloud(P.T.astype(np.float32), C.T.astype(np.float32), size=size)
        )

    def add_path(self, points, name: str = "tool_path", color: int = 0xD02090) -> None:
        """Draw a polyline through (N, 3) points in the arm's base frame [m]."""
        mg = require_meshcat().geometry
        P = np.asarray(points, dtype=float).reshape(-1, 3)
        self.scene.vis[f"{self.path}/paths/{name}"].set_object(
            mg.Line(mg.PointsGeometry(P.T.astype(np.float32)), mg.LineBasicMaterial(color=color))
        )

    def sweep_q(self, seconds_per_joint: float = 2.0, fps: int = 30) -> np.ndarray:
        """Configurations (N, nq): each joint in turn home -> lower -> upper -> home."""
        lower, upper = self.limits()
        home = self.home()
        rows = []
        steps = max(int(seconds_per_joint * fps / 3), 2)
        for j in range(self.nq):
            for a, b in ((home[j], lower[j]), (lower[j], upper[j]), (upper[j], home[j])):
                for t in np.linspace(0.0, 1.0, steps, endpoint=False):
                    q = home.copy()
                    q[j] = a + t * (b - a)
                    rows.append(q)
        rows.append(home.copy())
        return np.array(rows)


class _Animation:
    """A meshcat ``set_animation`` payload with compact tracks.

    meshcat's own :class:`meshcat.animation.Animation` writes every key as a
    ``{"time", "value"}`` map of float64s. Here each node's track is two float32
    arrays (three.js' ``times`` / ``values`` form, which ``AnimationClip.parse``
    reads too), and keys that linear interpolation reproduces are dropped (a
    node standing still keeps only the ends of its rest).
    """

    def __init__(self, fps: int):
        self.fps = fps
        self.clips: list[dict] = []

    def add(self, path: str, T: np.ndarray, tol: float = 1e-6) -> None:
        """Animate node ``path`` through transforms T (N, 4, 4), one per frame."""
        import umsgpack

        p = T[:, :3, 3]
        quat = _quaternions(T[:, :3, :3])  # (x, y, z, w), three.js order
        tracks = []
        for name, kind, V in ((".position", "vector3", p), (".quaternion", "quaternion", quat)):
            keep = _needed_keys(V, tol)
            tracks.append(
                {
                    "name": name,
                    "type": kind,
                    "times": umsgpack.Ext(0x17, np.flatnonzero(keep).astype(np.float32).tobytes()),
                    "values": umsgpack.Ext(0x17, V[keep].astype(np.float32).tobytes()),
                }
            )
        self.clips.append(
            {"path": path, "clip": {"fps": self.fps, "name": "default", "tracks": tracks}}
        )

    def lower(self) -> list[dict]:
        return self.clips


def _quaternions(R: np.ndarray) -> np.ndarray:
    """(N, 4) unit quaternions (x, y, z, w) of rotations R (N, 3, 3), sign-continuous."""
    q = np.array([pin.Quaternion(r).coeffs() for r in R]).reshape(-1, 4)
    for k in range(1, len(q)):  # no flips between neighbours: interpolation stays short
        if q[k] @ q[k - 1] < 0:
            q[k] = -q[k]
    return q


def _needed_keys(V: np.ndarray, tol: float) -> np.ndarray:
    """Keys of V (N, m) not reproduced (within tol) by interpolating their neighbours."""
    keep = np.ones(len(V), dtype=bool)
    if len(V) > 2:
        mid = 0.5 * (V[:-2] + V[2:])
        keep[1:-1] = np.max(np.abs(V[1:-1] - mid), axis=1) > tol
        # an interior key also stays where the motion starts or stops
        still = np.max(np.abs(np.diff(V, axis=0)), axis=1) <= tol
        keep[1:-1] |= still[:-1] != still[1:]
    return keep


class Scene:
    """A meshcat scene holding one or more arms, written as HTML or served live."""

    def __init__(self, title: str = "robokin viewer"):
        mc = require_meshcat()
        self.window = SceneWindow()
        self.vis = mc.Visualizer(window=self.window)
        self.title = title
        self.arms: list[ArmView] = []
        self.camera: tuple[np.ndarray, np.ndarray] | None = None  # (position, target)
        self.fov = FOV_DEG
        self.caption_text: str | None = None
        self._animation = None
        self.vis["/Background"].set_property("top_color", [0.95, 0.96, 0.97])
        self.vis["/Background"].set_property("bottom_color", [0.80, 0.82, 0.86])
        # meshcat's 20 m grid and 0.5 m axes: replaced by a floor sized to the arms
        self.vis["/Grid"].set_property("visible", False)
        self.vis["/Axes"].set_property("visible", False)

    def add_robot(self, robot, name: str | None = None, offset=None, **kwargs) -> ArmView:
        """Add an arm (a Robot, or anything :func:`robokin.load` accepts).

        Keyword arguments go to :class:`ArmView` (``frames``, ``labels``,
        ``show_frames``, ``package_dirs``, ``q_map``).
        """
        if not hasattr(robot, "model"):
            from robokin import load

            robot = load(robot)
        name = name or re.sub(r"[^A-Za-z0-9_]", "_", str(robot.name)) or "robot"
        if name == FLOOR or any(a.name == name for a in self.arms):
            name = f"{name}_{len(self.arms)}"
        if offset is not None and np.shape(offset) == (3,):
            T = np.eye(4)
            T[:3, 3] = offset
            offset = T
        arm = ArmView(self, robot, name, offset=offset, **kwargs)
        self.arms.append(arm)
        return arm

    def animate(
        self, motions: dict[ArmView, np.ndarray] | Sequence, fps: int = 30, repetitions: int = 1000
    ) -> None:
        """Play configurations as a meshcat animation (works in the static page too).

        Args:
            motions: ``{arm: Q (N, nq)}``; a bare Q array animates the first arm.
            fps: Frames per second of Q's rows.
            repetitions: How many times the clip loops.
        """
        if not isinstance(motions, dict):
            motions = {self.arms[0]: np.asarray(motions, dtype=float)}
        anim = _Animation(fps)
        for arm, Q in motions.items():
            T = arm.transforms_batch(Q)
            for k, rel in enumerate(arm.node_paths()):
                anim.add(self.vis[f"{arm.path}/{rel}"].path.lower(), T[:, k])
        self._animation = anim
        self.vis.set_animation(anim, play=True, repetitions=repetitions)

    def _bounds(self) -> np.ndarray:
        """Points bounding every arm at its displayed q, in scene coordinates [m]."""
        pts = [a.bounds_in_scene([a.q]) for a in self.arms]
        return np.vstack([p for p in pts if len(p)] or [np.zeros((1, 3))])

    def draw_floor(self, points=None, margin: float = 0.35) -> None:
        """A light floor with a grid at z = 0 under the arms (``/meshcat/robokin/floor``).

        One textured square: grid lines every 5, 10, 25, 50 or 100 cm (a darker
        line every fifth), fading out towards the edges.

        Args:
            points: (M, 3) scene points to cover (default: every arm over sample
                configurations, so the floor reaches as far as the arms do).
            margin: Extra floor around them, as a fraction of their size.
        """
        mg = require_meshcat().geometry
        if points is None:
            points = np.vstack(
                [a.bounds_in_scene(a._valid(a.sample_q()) or [a.q]) for a in self.arms]
                or [np.zeros((1, 3))]
            )
        P = np.asarray(points, dtype=float).reshape(-1, 3)
        self.floor_points = P  # what it covers: draw_floor(scene.floor_points) repeats it
        lo, hi = P[:, :2].min(axis=0), P[:, :2].max(axis=0)
        size = max(float(np.max(hi - lo)), 0.3)
        step = next((s for s in (0.05, 0.1, 0.25, 0.5, 1.0) if size / s <= 24), 2.0)
        centre = np.round((lo + hi) / 2.0 / step) * step
        half = np.ceil(size * (0.5 + margin) / step) * step
        png = _floor_png(int(round(2 * half / step)))
        node = self.vis[f"{ROOT}/{FLOOR}"]
        material = mg.MeshBasicMaterial(
            map=mg.ImageTexture(mg.PngImage(png)), transparent=True, depthWrite=False
        )
        node.set_object(mg.Box([2 * half, 2 * half, 1e-4]), material)
        # a little below z = 0: no flicker against base plates resting on it
        depth = 0.004 * size
        node.set_transform(pin.SE3(np.eye(3), np.array([*centre, -depth])).homogeneous)
        self.floor = (centre - half, centre + half, step)

    def frame_camera(
        self, direction=(1.0, 0.75, 0.55), margin: float = 1.0, fill: float = 0.65, points=None
    ) -> None:
        """Aim the camera (z up) from ``direction`` so the arms fill ``fill`` of the picture.

        Args:
            direction: From the arms towards the camera (scene axes).
            margin: > 1 backs off, < 1 comes closer.
            fill: Fraction of the picture's height (and width, for a 4:3 picture)
                the arms' bounds take.
            points: (M, 3) scene points to frame (default: every arm's frames and
                visuals at its displayed q). The floor is drawn if it is not yet.
        """
        P = self._bounds() if points is None else np.asarray(points, float).reshape(-1, 3)
        P = np.vstack([P[P[:, 2] >= 0.0], [[*P[:, :2].mean(axis=0), 0.0]]])  # above the floor
        if not hasattr(self, "floor"):
            self.draw_floor()
        d = np.asarray(direction, dtype=float)
        d /= np.linalg.norm(d)
        f = -d
        r = np.cross(f, [0.0, 0.0, 1.0])
        r /= np.linalg.norm(r)
        u = np.cross(r, f)
        tan = np.tan(np.radians(self.fov) / 2.0)
        target = (P.min(axis=0) + P.max(axis=0)) / 2.0
        size = max(float(np.linalg.norm(P.max(axis=0) - P.min(axis=0))), 0.1)

        def ndc(dist, t):
            c = t + d * dist
            D = P - c
            z = np.maximum(D @ f, 1e-9)
            return (D @ r) / (z * tan * ASPECT), (D @ u) / (z * tan)

        dist = 2.0 * size
        for _ in range(4):  # distance for the fill, then centre the picture on the bounds
            a, b = 0.05 * size, 20.0 * size
            for _ in range(50):
                dist = 0.5 * (a + b)
                x, y = ndc(dist, target)
                extent = max((x.max() - x.min()) / 2.0, (y.max() - y.min()) / 2.0)
                a, b = (dist, b) if extent > fill else (a, dist)
            x, y = ndc(dist, target)
            cx, cy = (x.max() + x.min()) / 2.0, (y.max() + y.min()) / 2.0
            depth = float(np.mean((P - (target + d * dist)) @ f))
            target = target + r * cx * depth * tan * ASPECT + u * cy * depth * tan
        self.camera = (target + d * dist * margin, target)

    def camera_js(self) -> str:
        """JavaScript that puts the camera where :meth:`frame_camera` chose (z up)."""
        if self.camera is None:
            self.frame_camera()
        (px, py, pz), (tx, ty, tz) = self.camera
        dist = float(np.linalg.norm(np.subtract(*self.camera)))
        # meshcat's scene root turns its z-up world into three.js' y-up one and the
        # camera rig undoes that, so the camera works in three.js coordinates:
        # (x, y, z) world -> (x, z, -y).
        return f"""
viewer.camera.fov = {self.fov:.3f};
viewer.camera.near = {max(dist / 200.0, 0.001):.5f};
viewer.camera.far = {max(dist * 50.0, 10.0):.3f};
viewer.camera.updateProjectionMatrix();
viewer.camera.position.set({px:.5f}, {pz:.5f}, {-py:.5f});
viewer.controls.target.set({tx:.5f}, {tz:.5f}, {-ty:.5f});
viewer.controls.update();
viewer.set_dirty();
"""

    def caption(self) -> str:
        """One line for the page's corner: ``caption_text`` if set, else the arms' names."""
        return self.caption_text or ", ".join(a.name for a in self.arms)

    def html(self) -> str:
        """The scene as one standalone HTML page (works from file://, no server)."""
        return page_from_messages(
            self.window.messages(),
            title=self.title,
            caption=self.caption(),
            extra_js=self.camera_js(),
        )


def catalog_scene(robots: Iterable, columns: int | None = None, **kwargs) -> Scene:
    """Every arm on a grid, each at its home q, with its name on the floor in front of it.

    Cells are as wide as the arms in them reach (the bounds of their frames and
    visuals over seeded sample configurations), so no two arms can overlap.

    Args:
        robots: Robots or sources (catalog names, table or URDF paths).
        columns: Arms per row (default about sqrt(n)).
        **kwargs: For :meth:`Scene.add_robot`; frame labels default to off here.
    """
    kwargs.setdefault("labels", False)
    scene = Scene(title="robokin catalog")
    arms = [scene.add_robot(r, **kwargs) for r in robots]
    if not arms:
        raise ValueError("catalog_scene needs at least one robot")
    columns = columns or int(np.ceil(np.sqrt(len(arms))))
    reach, top = [], []
    for arm in arms:
        P = np.vstack([arm.bounds_points(q) for q in arm._valid(arm.sample_q()) or [arm.q]])
        reach.append(max(float(np.max(np.linalg.norm(P[:, :2], axis=1))), 0.1))
        top.append(float(arm.bounds_points(arm.q)[:, 2].max()))
    gap = 0.2 * float(np.median(reach))
    # small arms in the front rows, big ones behind; in a row, neighbours are
    # R_i + gap + R_j apart and a row is as deep as its biggest arm's reach
    order = sorted(range(len(arms)), key=lambda k: (reach[k], arms[k].name))
    xy = np.zeros((len(arms), 2))
    x = 0.0
    for first in range(0, len(order), columns):
        row = order[first : first + columns]
        depth = max(max(2 * reach[k], top[k]) for k in row) + gap  # tall arms: deeper
        x -= depth / 2
        y = 0.0
        for n, k in enumerate(row):
            y += reach[k] if n == 0 else reach[row[n - 1]] + gap + reach[k]
            xy[k] = x, y
        xy[row, 1] -= (y + reach[row[-1]] - reach[row[0]]) / 2  # centre the row
        x -= depth / 2
    h = _screen_size(TITLE_HEIGHT)
    for k, arm in enumerate(arms):
        arm.offset = np.eye(4)
        arm.offset[:2, 3] = xy[k]
        scene.vis[arm.path].set_transform(arm.offset)
        png, aspect = label_png(arm.name, px=72)
        title = scene.vis[f"{arm.path}/title"]
        title.set_object(_sprite(png, h * aspect, h, screen=True))
        title.set_transform(pin.SE3(np.eye(3), np.array([0.75 * reach[k], 0.0, 0.0])).homogeneous)
    scene.arm_reach = dict(zip((a.name for a in arms), reach, strict=True))
    scene.caption_text = f"robokin catalog: {len(arms)} arms at their home configuration"
    scene.frame_camera(direction=(1.0, 0.12, 1.15), fill=0.85)
    return scene
