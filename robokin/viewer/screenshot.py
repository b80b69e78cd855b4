"""Screenshots of a standalone page with headless Chromium (tests, README images)."""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from robokin.errors import BrowserError
from robokin.viewer.camera import FOV_DEG, picture_axes

#: Chromium's flags for a headless run on a closed network (no background traffic).
HEADLESS_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
)

CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")


def find_chromium() -> str | None:
    """Path of a Chromium/Chrome executable, or None."""
    for name in CHROMIUM_NAMES:
        path = shutil.which(name)
        if path:
            return path
    return None


def screenshot(
    html: str | Path,
    png: str | Path,
    size=(1024, 768),
    chromium: str | None = None,
    timeout: float = 120.0,
) -> Path:
    """Render a page from file:// with headless Chromium (SwiftShader) to a PNG.

    Raises:
        BrowserError: No Chromium, or it produced no image.
    """
    chromium = chromium or find_chromium()
    if chromium is None:
        raise BrowserError("no chromium found (Debian: apt-get install -y chromium)")
    png = Path(png).resolve()
    png.unlink(missing_ok=True)
    with tempfile.TemporaryDirectory(prefix="robokin-chromium-") as profile:
        cmd = [
            chromium,
            *HEADLESS_FLAGS,
            f"--user-data-dir={profile}",
            f"--screenshot={png}",
            f"--window-size={size[0]},{size[1]}",
            "--virtual-time-budget=10000",
            Path(html).resolve().as_uri(),
        ]
        proc = subprocess.run(cmd, capture_output=True, timeout=timeout, check=False)
    if not png.exists():
        raise BrowserError(
            f"chromium wrote no screenshot (exit {proc.returncode}): "
            f"{proc.stderr.decode(errors='replace')[-500:]}"
        )
    return png


def pixel_of(point, camera, size=(1024, 768), fov_deg: float = FOV_DEG) -> tuple[float, float]:
    """Where a world point [m] lands in the image for ``Scene.camera`` (position, target)."""
    c, t = (np.asarray(v, dtype=float) for v in camera)
    f = (t - c) / np.linalg.norm(t - c)
    r, u = picture_axes(f)
    d = np.asarray(point, dtype=float) - c
    tan = np.tan(np.radians(fov_deg) / 2.0)
    w, h = size
    x = (d @ r) / ((d @ f) * tan * w / h)
    y = (d @ u) / ((d @ f) * tan)
    return (x + 1.0) / 2.0 * w, (1.0 - y) / 2.0 * h
