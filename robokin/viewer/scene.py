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


def _sprite(png: bytes, width: float, height: float):
    """A camera-facing text sprite (three.js Sprite + SpriteMaterial) of the given size [m]."""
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
        kwargs = {} if package_dirs is None else {"package_dirs": list(package_dirs)}
        try:
            self.visual_model = pin.buildGeomFromUrdfString(
                self.model, robot.urdf, pin.GeometryType.VISUAL, **kwargs
            )
        except Exception as err:  # missing meshes / package:// without package_dirs
            raise DescriptionError(
                f"cannot load the visual geometry: {err}", source=getattr(robot, "source", None)
            ) from err
        self.visual_data = self.visual_model.createData()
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

    def _origins(self, q) -> np.ndarray:
        pin.framesForwardKinematics(self.model, self.data, self.full_q(q))
        return np.array([self.data.oMf[i].translation for i in self.frame_ids]).reshape(-1, 3)

    def transforms(self, q) -> dict[str, np.ndarray]:
        """Node path (relative to the arm) -> (4, 4) transform in the arm's base, at q."""
        from pinocchio.visualize.meshcat_visualizer import applyScalingOnHomegeneousTransform

        q = self.full_q(q)
        pin.framesForwardKinematics(self.model, self.data, q)
        pin.updateGeometryPlacements(self.model, self.data, self.visual_model, self.visual_data)
        out = {}
        for k, obj in enumerate(self.visual_model.geometryObjects):
            T = applyScalingOnHomegeneousTransform(
                self.visual_data.oMg[k].homogeneous, obj.meshScale
            )
            out[f"visuals/{obj.name}"] = T
        for name, fid in zip(self.frames, self.frame_ids, strict=True):
            out[f"frames/{name}"] = self.data.oMf[fid].homogeneous.copy()
        return out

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
            if labels:
                png, aspect = label_png(name)
                h = 0.35 * L
                sprite = node["label"]
                sprite.set_object(_sprite(png, h * aspect, h))
                sprite.set_transform(
                    pin.SE3(np.eye(3), np.array([0.25, 0.25, 0.3]) * L).homogeneous
                )

    def show_frames(self, visible: bool = True) -> None:
        """Show or hide every triad and label of this arm."""
        self.scene.vis[f"{self.path}/frames"].set_property("visible", bool(visible))

    def show_labels(self, visible: bool = True) -> None:
        """Show or hide the frame labels only."""
        for name in self.frames:
            self.scene.vis[f"{self.path}/frames/{name}/label"].set_property(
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


class Scene:
    """A meshcat scene holding one or more arms, written as HTML or served live."""

    def __init__(self, title: str = "robokin viewer"):
        mc = require_meshcat()
        self.window = SceneWindow()
        self.vis = mc.Visualizer(window=self.window)
        self.title = title
        self.arms: list[ArmView] = []
        self.camera: tuple[np.ndarray, np.ndarray] | None = None  # (position, target)
        self._animation = None
        self.vis["/Background"].set_property("top_color", [0.93, 0.94, 0.96])
        self.vis["/Background"].set_property("bottom_color", [0.78, 0.80, 0.84])

    def add_robot(self, robot, name: str | None = None, offset=None, **kwargs) -> ArmView:
        """Add an arm (a Robot, or anything :func:`robokin.load` accepts).

        Keyword arguments go to :class:`ArmView` (``frames``, ``labels``,
        ``show_frames``, ``package_dirs``, ``q_map``).
        """
        if not hasattr(robot, "model"):
            from robokin import load

            robot = load(robot)
        name = name or re.sub(r"[^A-Za-z0-9_]", "_", str(robot.name)) or "robot"
        if any(a.name == name for a in self.arms):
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
        mc = require_meshcat()
        if not isinstance(motions, dict):
            motions = {self.arms[0]: np.asarray(motions, dtype=float)}
        anim = mc.animation.Animation(default_framerate=fps)
        for arm, Q in motions.items():
            Q = np.atleast_2d(np.asarray(Q, dtype=float))
            for k, q in enumerate(Q):
                with anim.at_frame(self.vis, k) as frame:
                    for rel, T in arm.transforms(q).items():
                        frame[f"{arm.path}/{rel}"].set_transform(T)
        self._animation = anim
        self.vis.set_animation(anim, play=True, repetitions=repetitions)

    def frame_camera(self, direction=(1.0, 0.75, 0.55), margin: float = 1.0) -> None:
        """Aim the camera at the arms' frames (at their displayed q) from ``direction``."""
        pts = [a.origins_in_scene(a.q) for a in self.arms]
        P = np.vstack([p for p in pts if len(p)] or [np.zeros((1, 3))])
        lo, hi = P.min(axis=0), P.max(axis=0)
        pad = max((a.axis_length for a in self.arms), default=0.1)
        lo, hi = lo - pad, hi + pad
        lo[2] = min(lo[2], 0.0)
        target = (lo + hi) / 2.0
        radius = max(float(np.linalg.norm(hi - lo)) / 2.0, 0.25)
        d = np.asarray(direction, dtype=float)
        # 75 deg vertical field of view: a sphere of that radius fits at ~1.7 radii
        self.camera = (target + d / np.linalg.norm(d) * 1.9 * radius * margin, target)

    def camera_js(self) -> str:
        """JavaScript that puts the camera where :meth:`frame_camera` chose (z up)."""
        if self.camera is None:
            self.frame_camera()
        (px, py, pz), (tx, ty, tz) = self.camera
        # meshcat's scene root turns its z-up world into three.js' y-up one and the
        # camera rig undoes that, so the camera works in three.js coordinates:
        # (x, y, z) world -> (x, z, -y).
        return f"""
viewer.camera.position.set({px:.5f}, {pz:.5f}, {-py:.5f});
viewer.controls.target.set({tx:.5f}, {tz:.5f}, {-ty:.5f});
viewer.controls.update();
viewer.set_dirty();
"""

    def caption(self) -> str:
        """One line naming the arms."""
        return ", ".join(a.name for a in self.arms)

    def html(self) -> str:
        """The scene as one standalone HTML page (works from file://, no server)."""
        return page_from_messages(
            self.window.messages(),
            title=self.title,
            caption=self.caption(),
            extra_js=self.camera_js(),
        )


def catalog_scene(robots: Iterable, columns: int | None = None, **kwargs) -> Scene:
    """Every arm side by side on a grid, each at its home q, with its name above it.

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
    boxes = []
    for arm in arms:
        P = arm.origins_in_scene(arm.q)
        boxes.append((P.min(axis=0), P.max(axis=0)))
    cell = max(max(float(np.max(hi[:2] - lo[:2])) for lo, hi in boxes), 0.4) + 0.4
    for k, (arm, (lo, hi)) in enumerate(zip(arms, boxes, strict=True)):
        row, col = divmod(k, columns)
        centre = (lo[:2] + hi[:2]) / 2.0
        arm.offset = np.eye(4)
        arm.offset[:2, 3] = np.array([-row * cell, col * cell]) - centre
        scene.vis[arm.path].set_transform(arm.offset)
        png, aspect = label_png(arm.name)
        h = 0.08 * cell
        title = scene.vis[f"{arm.path}/title"]
        title.set_object(_sprite(png, h * aspect, h))
        title.set_transform(
            pin.SE3(np.eye(3), np.array([*centre, hi[2] + 0.6 * h + 0.1])).homogeneous
        )
    scene.frame_camera(direction=(1.0, 0.5, 0.8))
    return scene
