"""Regenerate the README screenshots (docs/img/*.png) with headless Chromium.

stanford.png, anthropomorphic_6r.png (one arm, DH frames labelled),
catalog.png (the page ``robokin demo`` ends with: every catalog arm) and
teach.png (the live viewer's teach panel: sliders, jog, tool pose; needs the
``websocket-client`` package of the test extra).

python scripts/screenshots.py [--out docs/img]
"""

import argparse
import tempfile
from pathlib import Path

import numpy as np

from robokin import catalog
from robokin.viewer import scene_for, write_catalog_html
from robokin.viewer.screenshot import screenshot

SHOTS = {
    "stanford": [0.6, -0.9, 0.55, 0.4, 0.8, 0.0],
    "anthropomorphic_6r": [0.5, 1.2, 0.6, 0.3, -0.8, 0.0],
}


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", default=str(Path(__file__).resolve().parents[1] / "docs/img"))
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        for name, q in SHOTS.items():
            scene, _ = scene_for(name, q=q)
            scene.frame_camera(direction=(1.0, 0.8, 0.9))
            html = Path(tmp) / f"{name}.html"
            html.write_text(scene.html(teach=False), encoding="utf-8")
            print(screenshot(html, out / f"{name}.png", size=(1024, 768)))
        html = write_catalog_html(catalog.names(), Path(tmp) / "catalog.html")
        print(screenshot(html, out / "catalog.png", size=(1280, 800)))
    print(teach_shot(out / "teach.png"))


def teach_shot(png, name="stanford", q=(0.6, -0.9, 0.55, 0.4, 0.8, 0.0), size=(1280, 800)):
    """The live viewer with its teach panel, after one jog (so the pose is not home)."""
    from robokin.viewer import serve
    from robokin.viewer.browser import Browser

    scene, _ = scene_for(name, q=list(q))
    # the arm right of the panel: the camera moved to the left of where it would be
    scene.frame_camera(direction=(1.0, 0.8, 0.9), fill=0.7)
    position, target = scene.camera
    shift = np.cross(target - position, [0.0, 0.0, 1.0])
    shift *= -0.22 * np.linalg.norm(target - position) / np.linalg.norm(shift)
    scene.camera = (position + shift, target + shift)
    server = serve(scene, block=False, announce=None)
    try:
        with Browser(size=size) as browser:
            browser.open(server.url)
            browser.evaluate("window.robokin.jog('z', 1)")
            return browser.screenshot(png)
    finally:
        server.close()


if __name__ == "__main__":
    main()
