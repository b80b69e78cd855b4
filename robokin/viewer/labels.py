"""Text labels: PNG pictures of text and camera-facing meshcat sprites showing them.

The frame labels and the catalog's name labels are :func:`label_png` pictures
drawn by :func:`text_sprite`; with ``screen=True`` a sprite keeps its size on
screen at any zoom, sized by :func:`screen_size` as a fraction of the picture.
"""

from __future__ import annotations

import io

import numpy as np

from robokin.viewer._deps import require_meshcat
from robokin.viewer.camera import FOV_DEG

LABEL_HEIGHT = 0.028  # frame labels: fraction of the picture height, at any zoom
TITLE_HEIGHT = 0.04  # catalog name labels


def label_text(name: str) -> str:
    """The text a label shows for ``name``: one line of at most MAX_LABEL_CHARS characters."""
    from robokin.limits import MAX_LABEL_CHARS

    lines = str(name).splitlines() or [""]
    text = lines[0] + (" ..." if len(lines) > 1 else "")
    return text if len(text) <= MAX_LABEL_CHARS else text[: MAX_LABEL_CHARS - 1] + "\u2026"


def label_png(text: str, px: int = 64) -> tuple[bytes, float]:
    """A PNG of ``text`` (dark on a translucent white box); returns (png, width/height).

    ``text`` is cut to MAX_LABEL_CHARS characters (an ellipsis marks the cut)
    and to its first line, so the picture stays small whatever the name.
    """
    from PIL import Image, ImageDraw, ImageFont

    text = label_text(text)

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


def text_sprite(
    png: bytes, width: float, height: float, screen: bool = False, declutter: bool = False
):
    """A camera-facing text sprite (three.js Sprite + SpriteMaterial).

    Args:
        png: The picture.
        width: Width [m], or with ``screen`` a fraction of the picture height
            (times 2 tan(fov/2), three.js' unit for such sprites).
        height: Height, in the same unit.
        screen: Keep the same size on screen whatever the zoom.
        declutter: The page moves it off labels it would cover (:data:`DECLUTTER_JS`).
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
                "userData": {"robokinDeclutter": bool(declutter)},
                "matrix": list(np.diag([width, height, 1.0, 1.0]).flatten()),
            }
            return data

    return Sprite()


def screen_size(fraction: float) -> float:
    """Sprite scale (screen-fixed sprites) for a height of ``fraction`` of the picture."""
    return fraction * 2.0 * np.tan(np.radians(FOV_DEG) / 2.0)


# Frame labels are screen-fixed sprites, so whether two overlap depends on the
# camera: the page checks on screen, four times a second, and moves a label that
# covers one drawn before it up by whole label heights (three.js' Sprite.center
# shifts a sprite by multiples of its size), at most MAX_SHIFT heights.
DECLUTTER_JS = """
(function () {
  var MAX_SHIFT = 6, key = "";
  function declutter() {
    var el = viewer.renderer.domElement, W = el.clientWidth, H = el.clientHeight;
    if (!W || !H) { return; }
    var tan2 = 2 * Math.tan(viewer.camera.fov * Math.PI / 360), items = [];
    viewer.scene.traverse(function (o) {
      if (!o.isSprite || !o.userData.robokinDeclutter) { return; }
      for (var p = o; p; p = p.parent) { if (!p.visible) { return; } }
      var v = o.getWorldPosition(o.position.clone()).project(viewer.camera);
      if (v.z > 1) { return; }  // behind the camera
      var h = o.scale.y / tan2 * H, w = o.scale.x / tan2 * H;
      items.push({ o: o, x: (v.x + 1) / 2 * W, y: (v.y + 1) / 2 * H, w: w, h: h });
    });
    var state = items.map(function (it) { return [Math.round(it.x), Math.round(it.y)]; }).join();
    if (state === key) { return; }  // nothing moved
    key = state;
    items.sort(function (a, b) { return a.y - b.y || a.x - b.x; });
    var placed = [], changed = false;
    items.forEach(function (it) {
      var shift = 0;
      function hits(p) {
        return Math.abs(p.x - it.x) < (p.w + it.w) / 2 &&
          Math.abs(p.y + p.shift * p.h - (it.y + shift * it.h)) < (p.h + it.h) / 2;
      }
      while (shift < MAX_SHIFT && placed.some(hits)) { shift += 1; }
      it.shift = shift;
      placed.push(it);
      if (it.o.center.y !== 0.5 - shift) { it.o.center.y = 0.5 - shift; changed = true; }
    });
    if (changed) { viewer.set_dirty(); }
  }
  window.robokinDeclutter = declutter;
  setInterval(declutter, 250);
  declutter();
})();
"""
