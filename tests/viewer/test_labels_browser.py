"""Frame labels in real headless Chromium: none covers another on screen."""

import pytest

from robokin.viewer import scene_for
from robokin.viewer.screenshot import find_chromium

pytest.importorskip("websocket", reason="websocket-client (the test extra) drives Chromium")
pytestmark = pytest.mark.skipif(
    find_chromium() is None, reason="chromium not installed (apt-get install -y chromium)"
)

from robokin.viewer.browser import Browser  # noqa: E402

# every visible sprite's rectangle on screen [px]: centre x, centre y (y up), width,
# height, from three.js' own projection and the sprite's anchor (Sprite.center)
RECTS = """
new Promise(function (done) { setTimeout(function () {
  var el = viewer.renderer.domElement, W = el.clientWidth, H = el.clientHeight;
  var t = 2 * Math.tan(viewer.camera.fov * Math.PI / 360), out = [];
  viewer.scene.traverse(function (o) {
    if (!o.isSprite) { return; }
    for (var p = o; p; p = p.parent) { if (!p.visible) { return; } }
    var v = o.getWorldPosition(o.position.clone()).project(viewer.camera);
    var w = o.scale.x / t * H, h = o.scale.y / t * H;
    out.push([(v.x + 1) / 2 * W, (v.y + 1) / 2 * H + (0.5 - o.center.y) * h, w, h]);
  });
  done(out);
}, 800); })
"""


def _overlaps(rects):
    pairs = []
    for i, (x, y, w, h) in enumerate(rects):
        for X, Y, W, H in rects[i + 1 :]:
            if abs(x - X) < (w + W) / 2 - 1 and abs(y - Y) < (h + H) / 2 - 1:
                pairs.append(((x, y), (X, Y)))
    return pairs


@pytest.mark.parametrize("name", ["puma560", "anthropomorphic_6r", "stanford"])
@pytest.mark.slow
def test_frame_labels_do_not_cover_each_other(name, tmp_path):
    scene, arm = scene_for(name)
    page = tmp_path / f"{name}.html"
    page.write_text(scene.html(teach=False), encoding="utf-8")
    with Browser(size=(1024, 768)) as browser:
        browser.open(page.resolve().as_uri(), ready="window.viewer !== undefined")
        rects = browser.evaluate(RECTS)
    assert len(rects) == len(arm.label_groups)
    assert not _overlaps(rects), _overlaps(rects)
