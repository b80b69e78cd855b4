"""The teach page's size and slider answer time, measured in headless Chromium.

python scripts/bench_teach.py [ARM ...]      (default: anthropomorphic_6r parallelogram)
"""

import sys
import tempfile
from pathlib import Path

import numpy as np

from robokin.viewer import scene_for
from robokin.viewer.browser import Browser, slider_timing


def main(names):
    with tempfile.TemporaryDirectory() as tmp, Browser() as browser:
        for name in names:
            scene, _ = scene_for(name)
            page = Path(tmp) / f"{name}.html"
            page.write_text(scene.html(), encoding="utf-8")
            browser.open(page.as_uri())
            t = slider_timing(browser, slider=0, n=200)
            moves = np.array(t["moves"])
            print(
                f"{name}: page {page.stat().st_size / 1e6:.3f} MB; slider move (handler + layout, "
                f"{len(moves)} moves) median {np.median(moves):.2f} ms, p95 "
                f"{np.percentile(moves, 95):.2f} ms, max {moves.max():.2f} ms; "
                f"one WebGL frame {t['render']:.1f} ms"
            )


if __name__ == "__main__":
    main(sys.argv[1:] or ["anthropomorphic_6r", "parallelogram"])
