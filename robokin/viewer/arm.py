"""One arm in a scene: its visuals, frame triads and labels, configurations, overlays.

An :class:`ArmView` lives under ``/meshcat/robokin/<name>`` with the children
``visuals`` (the URDF visuals, :mod:`robokin.viewer.visuals`),
``frames/<frame>`` (a triad and a text label, :mod:`robokin.viewer.frames`)
and any overlays (``points/<name>``, ``paths/<name>``).

Configurations: :meth:`ArmView.display` takes the arm's q. ``q_map`` turns it
into the full Pinocchio q (for a closed chain: the active joints -> all joints
with the loop closed). By default the robot's own ``full_q(q)`` method is used
if it has one, else q must already be the model's q.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from robokin.errors import JointError, RobokinError
from robokin.viewer._deps import require_meshcat
from robokin.viewer.frames import COINCIDENT, coincident_groups, default_frames, draw_triad
from robokin.viewer.labels import LABEL_HEIGHT, label_png, screen_size, text_sprite
from robokin.viewer.visuals import load_visuals, local_box, visual_model_from_urdf

if TYPE_CHECKING:
    from robokin.viewer.scene import Scene

ROOT = "robokin"  # every arm's node: ``/meshcat/robokin/<name>``


class ArmView:
    """One arm in a :class:`Scene`.

    Attributes:
        robot: The :class:`robokin.kinematics.robot.RobotModel` (or any object with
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
        self.q_map = q_map if q_map is not None else robot.full_q
        self.visual_model = visual_model_from_urdf(
            self.model, robot.urdf, package_dirs, source=robot.source
        )
        self.visual_data = self.visual_model.createData()
        #: Per visual, (4,) column scales of its node transform (meshcat scales a mesh by them).
        self.scales = [np.append(o.meshScale, 1.0) for o in self.visual_model.geometryObjects]
        self._visual_ids = {
            name: k for k, name in enumerate(o.name for o in self.visual_model.geometryObjects)
        }
        viz = load_visuals(
            scene.vis, self.path, self.model, self.data, self.visual_model, self.visual_data
        )
        if viz is not None:
            self.viz = viz
        scene.vis[self.path].set_transform(self.offset)

        if frames is None:
            frames = default_frames(self.model)
        self.frames = list(frames)
        self.frame_ids = [self.robot.frame_id(f) for f in self.frames]  # first frame of a name
        q0 = self.home()
        P = self.origins(q0)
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
        return int(self.robot.nq)

    def limits(self) -> tuple[np.ndarray, np.ndarray]:
        """Joint ranges (lower, upper) a page draws (sweeps, sliders, framing).

        A limit beyond MAX_DRAWN_RANGE (or infinite) is drawn as -pi or pi; a
        pair with lower > upper (the loader warned) is drawn in order.
        """
        from robokin.limits import MAX_DRAWN_RANGE

        lower = np.asarray(self.robot.lower, float)
        upper = np.asarray(self.robot.upper, float)
        lower = np.where(np.isfinite(lower) & (lower > -MAX_DRAWN_RANGE), lower, -np.pi)
        upper = np.where(np.isfinite(upper) & (upper < MAX_DRAWN_RANGE), upper, np.pi)
        return np.minimum(lower, upper), np.maximum(lower, upper)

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
                source=self.robot.source,
            )
        if not np.all(np.isfinite(q)):
            raise JointError(
                f"joint values must be finite, got {q.tolist()}",
                source=self.robot.source,
            )
        return q

    def sample_q(self, n: int = 8, seed: int = 0) -> list[np.ndarray]:
        """Home, plus ``n`` seeded random configurations within the limits."""
        lower, upper = self.limits()
        rng = np.random.default_rng(seed)
        return [self.home()] + [rng.uniform(lower, upper) for _ in range(n)]

    def valid(self, qs) -> list[np.ndarray]:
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
        qs = self.valid(self.sample_q(6, seed=1)) or [self.home()]
        P = np.stack([self.origins(q) for q in qs])  # (S, n, 3)
        groups = coincident_groups(P, COINCIDENT * self.axis_length)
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
            box = local_box(obj)
            if box is None:
                continue
            lo, hi = box
            corners = (lo + hi) / 2 + signs * (hi - lo) / 2
            M = self.visual_data.oMg[k]
            pts.extend(corners @ M.rotation.T + M.translation)
        return np.array(pts, dtype=float).reshape(-1, 3)

    def drawn_points(self, q) -> np.ndarray:
        """(M, 3) points bounding what a page draws of the arm at q, in its base [m].

        :meth:`bounds_points` and the tips of the frame triads (each axis
        ``axis_length`` along the frame's x, y and z).
        """
        P = self.bounds_points(q)  # leaves the frames' placements at q in self.data
        tips = [
            M.translation + self.axis_length * M.rotation[:, k]
            for M in (self.data.oMf[i] for i in self.frame_ids)
            for k in range(3)
        ]
        return np.vstack([P, np.reshape(tips, (-1, 3))])

    def bounds_in_scene(self, qs) -> np.ndarray:
        """:meth:`bounds_points` at each q of ``qs``, stacked, in scene coordinates [m]."""
        P = np.vstack([self.bounds_points(q) for q in qs])
        return P @ self.offset[:3, :3].T + self.offset[:3, 3]

    def origins(self, q) -> np.ndarray:
        """(n, 3) origins of the arm's :attr:`frames` in its base at q [m]."""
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
            out[:, :nv] *= np.array(self.scales)[None, :, None, :]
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
        for listener in list(self.scene.q_listeners):  # the live teach panels follow
            listener(self, self.q)

    def origins_in_scene(self, q) -> np.ndarray:
        """(n, 3) origins of the drawn frames in scene coordinates [m]."""
        P = self.origins(q)
        return P @ self.offset[:3, :3].T + self.offset[:3, 3]

    # drawing ----------------------------------------------------------------
    def _draw_frames(self, mc, labels: bool) -> None:
        mg = mc.geometry
        L = self.axis_length
        for name in self.frames:
            draw_triad(mg, self.scene.vis[f"{self.path}/frames/{name}"], L)
        if not labels:
            return
        h = screen_size(LABEL_HEIGHT)
        for group in self.label_groups:  # one label per place: "link_3, link_4, link_5"
            png, aspect = label_png(", ".join(group))
            sprite = self.scene.vis[f"{self.path}/frames/{group[0]}/label"]
            sprite.set_object(text_sprite(png, h * aspect, h, screen=True, declutter=True))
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
            raise RobokinError(f"points must be a non-empty (N, 3) array, got shape {P.shape}")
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
