"""The catalog scene: every arm at its home q, packed in rows, named in front of it.

:func:`catalog_scene` packs the arms as the camera sees them: each arm's
home-q bounds (frames, triads, visuals; what shows above the floor) on the
picture, a box per arm with its name label just below it (in front of it on
the floor), in rows (small arms in front) chosen so the arms look biggest in a
4:3 picture. It backs
``robokin view --catalog`` and :func:`robokin.viewer.write_catalog_html`.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from robokin.errors import RobokinError
from robokin.viewer.camera import camera_from_points, picture_axes
from robokin.viewer.labels import label_png, text_sprite

if TYPE_CHECKING:
    from robokin.viewer.scene import Scene

#: From the arms towards the camera: from the side the arms reach to at home
#: (their x axis runs across the picture), a little from the front, 50 degrees up.
CATALOG_VIEW = (0.2, -1.0, 1.25)
LABEL_GAP = 0.3  # label to its own arm, in label heights
CELL_GAP = 1.2  # between neighbours in a row, and between rows, in label heights
FILL = 0.85  # the fraction of the picture the packed arms and labels take
#: Vertical field of view [deg]: narrower than the other pages', so that an arm
#: looks the same in every cell (less perspective: tall arms lean out less).
CATALOG_FOV = 25.0


@dataclass
class _View:
    """The camera's axes: across the picture ``r``, up the picture ``u``, into it ``b`` (floor)."""

    r: np.ndarray
    u: np.ndarray
    b: np.ndarray

    @classmethod
    def from_direction(cls, direction) -> _View:
        d = np.asarray(direction, dtype=float)
        d = d / np.linalg.norm(d)
        r, u = picture_axes(-d)
        b = np.array([-d[0], -d[1], 0.0]) / np.linalg.norm(d[:2])
        return cls(r=r, u=u, b=b)


@dataclass
class _Arm:
    """One arm's home-q bounds in its base [m]: on the picture (s, t) and on the floor (b)."""

    P: np.ndarray  # (M, 3) bounds points, what is below the floor lifted onto it
    s: tuple[float, float]  # across the picture
    t: tuple[float, float]  # up the picture
    b: tuple[float, float]  # into the picture, on the floor (the bounds below it too)
    aspect: float  # its label's width / height

    @classmethod
    def of(cls, P: np.ndarray, view: _View, aspect: float) -> _Arm:
        shown = P.copy()
        shown[:, 2] = np.maximum(shown[:, 2], 0.0)  # below the floor: hidden by it
        s, t, b = shown @ view.r, shown @ view.u, P @ view.b
        return cls(shown, (s.min(), s.max()), (t.min(), t.max()), (b.min(), b.max()), aspect)

    @property
    def height(self) -> float:
        return self.t[1] - self.t[0]

    def width(self, h: float) -> float:
        """Its cell's width: the arm's, or its label's if wider."""
        return max(self.s[1] - self.s[0], h * self.aspect)

    def label_at(self, h: float, view: _View) -> np.ndarray:
        """Its label's centre in its base: below it on the picture, on the floor in front of it."""
        t = self.t[0] - (LABEL_GAP + 0.5) * h
        return (self.s[0] + self.s[1]) / 2.0 * view.r + t / (view.b @ view.u) * view.b

    def label_corners(self, h: float, view: _View) -> np.ndarray:
        """(4, 3) corners of its label (a sprite facing the camera) in its base [m]."""
        at, w = self.label_at(h, view), h * self.aspect
        return np.array(
            [at + i * w / 2 * view.r + j * h / 2 * view.u for i in (-1, 1) for j in (-1, 1)]
        )


def _place(
    arms: list[_Arm], rows: list[list[int]], h: float, gap: float, view: _View
) -> np.ndarray:
    """(n, 3) offsets of the arms in the scene for these rows (the first in front).

    ``gap`` [m] parts neighbours in a row, and rows (on the picture and on the floor).
    """
    kb = float(view.b @ view.u)  # picture height per metre into the picture
    offsets = np.zeros((len(arms), 3))
    t_top = b_far = None  # the row in front: its highest point, its floor bounds' far edge
    for row in rows:
        widths = [arms[k].width(h) for k in row]
        s = -(sum(widths) + gap * (len(row) - 1)) / 2.0  # rows centred
        alpha = []
        for k, w in zip(row, widths, strict=True):
            alpha.append(s + w / 2 - (arms[k].s[0] + arms[k].s[1]) / 2)  # centred in its cell
            s += w + gap
        # the row's depth: its labels clear of the row in front on the picture,
        # its floor bounds clear of the row in front's on the floor
        beta = 0.0
        if t_top is not None:
            low = min(arms[k].t[0] for k in row) - (LABEL_GAP + 1.0) * h
            beta = max(
                (t_top + gap - low) / kb,
                b_far + gap - min(arms[k].b[0] for k in row),
            )
        t_top = max(arms[k].t[1] for k in row) + kb * beta
        b_far = max(arms[k].b[1] for k in row) + beta
        for k, a in zip(row, alpha, strict=True):
            offsets[k] = a * view.r + beta * view.b
    return offsets


def _shown(arms: list[_Arm], offsets: np.ndarray, h: float, view: _View) -> np.ndarray:
    """(M, 3) scene points of what the picture shows: the arms above the floor, their labels."""
    return np.vstack(
        [np.vstack([a.P, a.label_corners(h, view)]) + o for a, o in zip(arms, offsets, strict=True)]
    )


def _splits(arms: list[_Arm], h: float, gap: float) -> list[list[list[int]]]:
    """Candidate rows: the arms sorted small first, cut into 1, 2, ... rows.

    For each number of rows the cut whose widest row is narrowest (a linear
    partition, by dynamic programming); up to about twice sqrt(n) rows (more
    would only make the picture tall and narrow).
    """
    order = sorted(range(len(arms)), key=lambda k: arms[k].height)
    n = len(order)
    most = min(n, 2 * int(np.ceil(np.sqrt(n))) + 1)
    run = np.concatenate([[0.0], np.cumsum([arms[k].width(h) + gap for k in order])])
    widest = {(i, 1): (run[i], 0) for i in range(1, n + 1)}  # (first i in r rows) -> cost, cut
    out = []
    for rows in range(1, most + 1):
        if rows > 1:
            for i in range(rows, n + 1):
                widest[i, rows] = min(
                    (max(widest[j, rows - 1][0], run[i] - run[j]), j) for j in range(rows - 1, i)
                )
        cuts, i = [n], n
        for r in range(rows, 1, -1):
            i = widest[i, r][1]
            cuts.append(i)
        cuts.append(0)
        cuts.reverse()
        out.append([order[a:b] for a, b in zip(cuts[:-1], cuts[1:], strict=True)])
    return out


def _layout(arms: list[_Arm], h: float, gap: float, view: _View, columns: int | None):
    """(offsets, camera, points shown) of the rows the arms look biggest in, framed to FILL."""
    if columns:
        order = sorted(range(len(arms)), key=lambda k: arms[k].height)
        splits = [[order[i : i + columns] for i in range(0, len(order), columns)]]
    else:
        splits = _splits(arms, h, gap)
    best = None
    for rows in splits:
        offsets = _place(arms, rows, h, gap, view)
        P = _shown(arms, offsets, h, view)
        camera = camera_from_points(P, CATALOG_VIEW, fill=FILL, fov=CATALOG_FOV)
        f = (camera[1] - camera[0]) / np.linalg.norm(camera[1] - camera[0])
        scale = float(np.mean(1.0 / ((P - camera[0]) @ f)))  # how big the arms look
        if best is None or scale > best[0]:
            best = scale, offsets, camera, P
    return best[1:]


def _clash(arms: list[_Arm], offsets: np.ndarray, h: float, view: _View, camera) -> bool:
    """Whether anything clashes in the real (perspective) picture.

    That is: two arms' or labels' boxes overlap, a label covers an arm, or a
    label is not clearly (twice) nearer its own arm than any other. The
    packing works on a picture without perspective, in which tall arms near
    the sides lean outwards; this is the check on the real one.
    """
    c, target = camera
    f = (target - c) / np.linalg.norm(target - c)
    r, u = picture_axes(f)

    def box(P):
        D = P - c
        x, y = (D @ r) / (D @ f), (D @ u) / (D @ f)
        return np.array([x.min(), y.min(), x.max(), y.max()])

    def apart(a, b):  # gap between two boxes, < 0 when they overlap
        return max(a[0] - b[2], b[0] - a[2], a[1] - b[3], b[1] - a[3])

    A = [box(a.P + o) for a, o in zip(arms, offsets, strict=True)]
    L = [box(a.label_corners(h, view) + o) for a, o in zip(arms, offsets, strict=True)]
    for i in range(len(arms)):
        if any(apart(L[i], a) <= 0 for a in A):
            return True
        others = [j for j in range(len(arms)) if j != i]
        if any(apart(A[i], A[j]) <= 0 or apart(L[i], L[j]) <= 0 for j in others):
            return True
        if others and apart(L[i], A[i]) >= 0.5 * min(apart(L[i], A[j]) for j in others):
            return True
    return False


def catalog_scene(robots: Iterable, columns: int | None = None, **kwargs) -> Scene:
    """Every arm at its home q, in rows, each named by a label in front of it.

    The layout works on the picture seen from :data:`CATALOG_VIEW`: each
    arm's home-q bounds (frames, triads and visuals; what is below the floor
    is hidden by it) with its label, a box just below it, is a cell; the
    cells are packed in rows with gaps, small arms in front, and of the ways
    to cut them into rows the one where the arms look biggest, framed to FILL
    of a 4:3 picture, is taken. The floor bounds of neighbouring rows are kept
    apart too, and the gaps widen (up to 6 times) while perspective still
    makes boxes touch (:func:`_clash`), so no two arms overlap on the floor or
    on the picture. The labels are sized with the arms (a quarter of the
    median arm's height on the picture, 4-5.5 % of the whole) and zoom with
    them.

    Args:
        robots: Robots or sources (catalog names, table or URDF paths).
        columns: Arms per row (default: the rows the arms look biggest in).
        **kwargs: For :meth:`Scene.add_robot`; frame labels default to off here.
    """
    from robokin.viewer.scene import Scene

    kwargs.setdefault("labels", False)
    scene = Scene(title="robokin catalog")
    scene.fov = CATALOG_FOV
    added = [scene.add_robot(r, **kwargs) for r in robots]
    if not added:
        raise RobokinError("catalog_scene needs at least one robot")
    view = _View.from_direction(CATALOG_VIEW)
    pngs = [label_png(arm.name, px=72) for arm in added]
    arms = [
        _Arm.of(arm.drawn_points(arm.q), view, aspect)
        for arm, (_, aspect) in zip(added, pngs, strict=True)
    ]
    h = 0.25 * float(np.median([max(a.height, 1e-3) for a in arms]))
    _, _, P = _layout(arms, h, CELL_GAP * h, view, columns)
    tall = float(np.ptp(P @ view.u))  # the label height against the whole picture's
    h = float(np.clip(h, 0.04 * tall, 0.055 * tall))
    gap = CELL_GAP * h
    for _ in range(6):  # wider gaps until perspective makes nothing overlap
        offsets, scene.camera, _ = _layout(arms, h, gap, view, columns)
        if not _clash(arms, offsets, h, view, scene.camera):
            break
        gap *= 1.4
    for arm, a, o, (png, aspect) in zip(added, arms, offsets, pngs, strict=True):
        arm.offset = np.eye(4)
        arm.offset[:3, 3] = o
        scene.vis[arm.path].set_transform(arm.offset)
        title = scene.vis[f"{arm.path}/title"]
        title.set_object(text_sprite(png, h * aspect, h))
        title.set_transform(pin.SE3(np.eye(3), a.label_at(h, view)).homogeneous)
    scene.caption_text = f"robokin catalog: {len(added)} arms at their home configuration"
    scene.draw_floor()
    return scene
