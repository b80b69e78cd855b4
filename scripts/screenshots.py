"""Regenerate the README screenshots (docs/img/*.png) with headless Chromium.

stanford.png, anthropomorphic_6r.png (one arm, DH frames labelled) and
catalog.png (the page ``robokin demo`` ends with: every catalog arm).

python scripts/screenshots.py [--out docs/img]
"""

import argparse
import tempfile
from pathlib import Path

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
            html.write_text(scene.html(), encoding="utf-8")
            print(screenshot(html, out / f"{name}.png", size=(1024, 768)))
        html = write_catalog_html(catalog.names(), Path(tmp) / "catalog.html")
        print(screenshot(html, out / "catalog.png", size=(1280, 800)))


if __name__ == "__main__":
    main()
