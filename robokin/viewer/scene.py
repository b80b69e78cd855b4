"""The meshcat scene: arms, floor, camera and animations, written as HTML or served live.

A :class:`Scene` records meshcat commands in-process (:class:`SceneWindow`), so
the same scene can be written as a standalone page (:meth:`Scene.html`) or
served live (:mod:`robokin.viewer.server`). Every arm (:class:`ArmView`, see
:mod:`robokin.viewer.arm`) lives under ``/meshcat/robokin/<name>``; the floor is
``/meshcat/robokin/floor``. Each group can be hidden with the meshcat control
panel's scene tree.

The pieces live in their own modules: :mod:`robokin.viewer.arm` (one arm),
:mod:`robokin.viewer.visuals` (URDF visuals), :mod:`robokin.viewer.frames`
(triads), :mod:`robokin.viewer.labels` (text sprites), :mod:`robokin.viewer.camera`
(framing), :mod:`robokin.viewer.animation` and :mod:`robokin.viewer.catalog`
(:func:`catalog_scene`); the names other code uses are re-exported here.
"""

from __future__ import annotations

import functools
import io
import re
from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from robokin.kinematics.robot import RobotModel
from robokin.viewer._deps import require_meshcat
from robokin.viewer.animation import Animation
from robokin.viewer.arm import ROOT, ArmView
from robokin.viewer.camera import ASPECT, FOV_DEG, camera_from_points, camera_js
from robokin.viewer.catalog import catalog_scene
from robokin.viewer.frames import AXIS_COLORS, COINCIDENT, DH_FRAME
from robokin.viewer.labels import DECLUTTER_JS, LABEL_HEIGHT, TITLE_HEIGHT, label_png
from robokin.viewer.visuals import PRIMITIVES, default_package_dirs
from robokin.viewer.window import SceneWindow, page_from_messages

__all__ = [
    "ASPECT",
    "AXIS_COLORS",
    "COINCIDENT",
    "DH_FRAME",
    "FLOOR",
    "FOV_DEG",
    "LABEL_HEIGHT",
    "PRIMITIVES",
    "ROOT",
    "TITLE_HEIGHT",
    "ArmView",
    "Scene",
    "catalog_scene",
    "default_package_dirs",
    "label_png",
]

FLOOR = "floor"  # the scene's floor node, ``/meshcat/robokin/floor``


def floor_step(size: float) -> float:
    """The floor's grid step [m] for a floor ``size`` [m] across: at most 24 cells.

    0.05, 0.1, 0.25, 0.5, 1, then 2, 5, 10, 20, 50, ... (any size gets at most
    24 cells, so a huge arm cannot ask for millions of grid lines).
    """
    for step in (0.05, 0.1, 0.25, 0.5, 1.0):
        if size / step <= 24:
            return step
    decade = 10.0 ** np.floor(np.log10(size / 24.0))
    return float(next(m * decade for m in (1.0, 2.0, 5.0, 10.0) if size / (m * decade) <= 24))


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


class Scene:
    """A meshcat scene holding one or more arms, written as HTML or served live."""

    def __init__(self, title: str = "robokin viewer"):
        mc = require_meshcat()
        self.window = SceneWindow()
        self.vis = mc.Visualizer(window=self.window)
        self.title = title
        self.arms: list[ArmView] = []
        self.q_listeners: list = []  # called as f(arm, q) by ArmView.display (live teach panels)
        self.camera: tuple[np.ndarray, np.ndarray] | None = None  # (position, target)
        self.fov = FOV_DEG
        self.caption_text: str | None = None
        self._animation = None
        self.teach = True  # the teach panel on pages of a one-arm scene
        self.teach_note: str | None = None  # why an arm got no teach panel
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
        if not isinstance(robot, RobotModel):  # a name or a file
            from robokin.kinematics.factory import load  # the model: the viewer is below the facade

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
        anim = Animation(fps)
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
                [a.bounds_in_scene(a.valid(a.sample_q()) or [a.q]) for a in self.arms]
                or [np.zeros((1, 3))]
            )
        P = np.asarray(points, dtype=float).reshape(-1, 3)
        self.floor_points = P  # what it covers: draw_floor(scene.floor_points) repeats it
        lo, hi = P[:, :2].min(axis=0), P[:, :2].max(axis=0)
        size = max(float(np.max(hi - lo)), 0.3)
        step = floor_step(size)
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
        self.camera = camera_from_points(P, direction, margin=margin, fill=fill, fov=self.fov)

    def camera_js(self) -> str:
        """JavaScript that puts the camera where :meth:`frame_camera` chose (z up).

        It also keeps the labels apart on screen (:data:`labels.DECLUTTER_JS`).
        """
        if self.camera is None:
            self.frame_camera()
        return camera_js(self.camera, fov=self.fov) + DECLUTTER_JS

    def caption(self) -> str:
        """One line for the page's corner: ``caption_text`` if set, else the arms' names."""
        return self.caption_text or ", ".join(a.name for a in self.arms)

    def teach_js(self, live_ws: str | None = None) -> str:
        """The teach panel's JavaScript, or "" unless the scene has exactly one arm.

        "" too when ``self.teach`` is False, or for an arm with a joint the
        panel cannot drive (the reason is kept in ``teach_note``).

        Args:
            live_ws: The live server's jog websocket path (None: standalone page).
        """
        from robokin.viewer.teach import TeachNotSupported, teach_js, teach_spec

        self.teach_note = None
        if not self.teach or len(self.arms) != 1:
            return ""
        try:
            spec = teach_spec(self.arms[0])
        except TeachNotSupported as err:
            self.teach_note = str(err)
            return ""
        return teach_js(spec, live_ws=live_ws)

    def html(self, teach: bool | None = None) -> str:
        """The scene as one standalone HTML page (works from file://, no server).

        Args:
            teach: Add the teach panel (joint sliders, tool pose, ``#q=``) when
                the scene has one arm (default: ``self.teach``).
        """
        keep = self.teach
        if teach is not None:
            self.teach = teach
        try:
            extra = self.camera_js() + self.teach_js()
        finally:
            self.teach = keep
        return page_from_messages(
            self.window.messages(), title=self.title, caption=self.caption(), extra_js=extra
        )
