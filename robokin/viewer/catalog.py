"""The catalog scene: every arm on a grid at its home q, named on the floor.

:func:`catalog_scene` lays the arms out in rows (small ones in front), each
cell as wide as its arm reaches, so no two arms overlap; it backs
``robokin view --catalog`` and :func:`robokin.viewer.write_catalog_html`.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from robokin.errors import RobokinError
from robokin.viewer.labels import TITLE_HEIGHT, label_png, screen_size, text_sprite

if TYPE_CHECKING:
    from robokin.viewer.scene import Scene


def catalog_scene(robots: Iterable, columns: int | None = None, **kwargs) -> Scene:
    """Every arm on a grid, each at its home q, with its name on the floor in front of it.

    Cells are as wide as the arms in them reach (the bounds of their frames and
    visuals over seeded sample configurations), so no two arms can overlap.

    Args:
        robots: Robots or sources (catalog names, table or URDF paths).
        columns: Arms per row (default about sqrt(n)).
        **kwargs: For :meth:`Scene.add_robot`; frame labels default to off here.
    """
    from robokin.viewer.scene import Scene

    kwargs.setdefault("labels", False)
    scene = Scene(title="robokin catalog")
    arms = [scene.add_robot(r, **kwargs) for r in robots]
    if not arms:
        raise RobokinError("catalog_scene needs at least one robot")
    columns = columns or int(np.ceil(np.sqrt(len(arms))))
    reach, top = [], []
    for arm in arms:
        P = np.vstack([arm.bounds_points(q) for q in arm.valid(arm.sample_q()) or [arm.q]])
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
    h = screen_size(TITLE_HEIGHT)
    for k, arm in enumerate(arms):
        arm.offset = np.eye(4)
        arm.offset[:2, 3] = xy[k]
        scene.vis[arm.path].set_transform(arm.offset)
        png, aspect = label_png(arm.name, px=72)
        title = scene.vis[f"{arm.path}/title"]
        title.set_object(text_sprite(png, h * aspect, h, screen=True))
        title.set_transform(pin.SE3(np.eye(3), np.array([0.75 * reach[k], 0.0, 0.0])).homogeneous)
    scene.arm_reach = dict(zip((a.name for a in arms), reach, strict=True))
    scene.caption_text = f"robokin catalog: {len(arms)} arms at their home configuration"
    scene.frame_camera(direction=(1.0, 0.12, 1.15), fill=0.85)
    return scene
