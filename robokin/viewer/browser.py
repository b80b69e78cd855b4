"""Drive headless Chromium over the DevTools protocol (browser tests, timings).

:class:`Browser` starts one headless Chromium (the flags of
:func:`robokin.viewer.screenshot.screenshot`) with a DevTools port on
127.0.0.1, and talks to its page over a websocket (the ``websocket-client``
package, in the ``test`` extra): :meth:`Browser.open` loads a URL and waits
until the page's ``window.robokin`` is ready, :meth:`Browser.evaluate` runs
JavaScript (awaiting promises), :meth:`Browser.screenshot` grabs a PNG.
"""

from __future__ import annotations

import base64
import json
import os
import re
import signal
import subprocess
import tempfile
import time
import urllib.request
from pathlib import Path

from robokin.errors import BrowserError, OptionalDependencyError  # noqa: F401 (re-exported)
from robokin.viewer.screenshot import HEADLESS_FLAGS, find_chromium


class Browser:
    """One headless Chromium with one page, driven over the DevTools protocol.

    Args:
        size: Window size (width, height) [px].
        chromium: The executable (default: :func:`find_chromium`).
        timeout: Seconds to wait for start-up, loads and scripts.
    """

    def __init__(self, size=(1024, 768), chromium: str | None = None, timeout: float = 60.0):
        try:
            import websocket
        except ImportError as err:
            raise OptionalDependencyError(
                "websocket-client", "test", "driving Chromium in the browser tests"
            ) from err
        chromium = chromium or find_chromium()
        if chromium is None:
            raise BrowserError("no chromium found (Debian: apt-get install -y chromium)")
        self.timeout = timeout
        self._profile = tempfile.TemporaryDirectory(
            prefix="robokin-cdp-", ignore_cleanup_errors=True
        )
        cmd = [
            chromium,
            *HEADLESS_FLAGS,
            "--remote-debugging-address=127.0.0.1",
            "--remote-debugging-port=0",
            f"--user-data-dir={self._profile.name}",
            f"--window-size={size[0]},{size[1]}",
            "about:blank",
        ]
        # its own process group: close() ends chromium's helper processes with it
        self.proc = subprocess.Popen(
            cmd,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
            start_new_session=True,
        )
        port = self._devtools_port()
        deadline = time.monotonic() + timeout
        page = None
        while page is None and time.monotonic() < deadline:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=10) as r:
                targets = json.loads(r.read().decode())
            page = next((t for t in targets if t.get("type") == "page"), None)
            if page is None:
                time.sleep(0.1)
        if page is None:
            self.close()
            raise BrowserError("chromium opened no page")
        self.ws = websocket.create_connection(
            page["webSocketDebuggerUrl"], timeout=timeout, suppress_origin=True
        )
        self._id = 0
        self.send("Page.enable")
        self.send("Runtime.enable")
        self.send(  # the viewport exactly (a headless window's size includes its frame)
            "Emulation.setDeviceMetricsOverride",
            width=int(size[0]),
            height=int(size[1]),
            deviceScaleFactor=1,
            mobile=False,
        )

    def _devtools_port(self) -> int:
        deadline = time.monotonic() + self.timeout
        seen = []
        while time.monotonic() < deadline:
            line = self.proc.stderr.readline()
            if not line:
                if self.proc.poll() is not None:
                    break
                continue
            seen.append(line)
            m = re.search(r"DevTools listening on ws://127\.0\.0\.1:(\d+)/", line)
            if m:
                # keep draining stderr so chromium never blocks on a full pipe
                import threading

                threading.Thread(target=self.proc.stderr.read, daemon=True).start()
                return int(m.group(1))
        self.close()
        raise BrowserError("chromium did not open a DevTools port: " + "".join(seen)[-500:])

    def send(self, method: str, **params) -> dict:
        """Send one DevTools command and return its result (events in between are skipped)."""
        self._id += 1
        mid = self._id
        self.ws.send(json.dumps({"id": mid, "method": method, "params": params}))
        while True:
            msg = json.loads(self.ws.recv())
            if msg.get("id") == mid:
                if "error" in msg:
                    raise BrowserError(f"{method}: {msg['error']}")
                return msg.get("result", {})

    def evaluate(self, expression: str):
        """The value of a JavaScript expression in the page (promises are awaited)."""
        result = self.send(
            "Runtime.evaluate", expression=expression, awaitPromise=True, returnByValue=True
        )
        if "exceptionDetails" in result:
            details = result["exceptionDetails"]
            text = details.get("exception", {}).get("description") or details.get("text")
            raise BrowserError(f"script threw: {text}")
        return result.get("result", {}).get("value")

    def open(self, url: str, ready: str = "window.robokin && window.robokin.ready") -> None:
        """Load ``url`` afresh (via about:blank: a new fragment reloads), wait for ``ready``."""
        self.send("Page.navigate", url="about:blank")
        self.send("Page.navigate", url=url)
        deadline = time.monotonic() + self.timeout
        while time.monotonic() < deadline:
            try:
                if self.evaluate(f"!!({ready})"):
                    return
            except BrowserError:
                pass
            time.sleep(0.1)
        raise BrowserError(f"the page did not become ready ({ready}): {url}")

    def screenshot(self, path: str | Path) -> Path:
        """Render the page now and save it as a PNG."""
        self.evaluate("new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")
        data = self.send("Page.captureScreenshot", format="png")["data"]
        path = Path(path)
        path.write_bytes(base64.b64decode(data))
        return path

    def close(self) -> None:
        """Stop Chromium and remove its profile (idempotent)."""
        ws = getattr(self, "ws", None)
        if ws is not None:
            try:
                ws.close()
            except Exception:  # already gone
                pass
            self.ws = None
        if self.proc.poll() is None:
            self._signal_group(signal.SIGTERM)
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self._signal_group(signal.SIGKILL)
                self.proc.wait()
        self._signal_group(signal.SIGKILL)  # helpers still running after the browser
        self._profile.cleanup()

    def _signal_group(self, sig) -> None:
        try:
            os.killpg(self.proc.pid, sig)  # the group started for this browser only
        except (ProcessLookupError, PermissionError):
            pass

    def __enter__(self) -> Browser:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


SLIDER_TIMING_JS = """(function (id, n) {
  var s = document.getElementById(id), lo = parseFloat(s.min), hi = parseFloat(s.max), out = [];
  for (var k = 0; k < n; k++) {
    var t0 = performance.now();
    s.value = String(lo + (hi - lo) * (0.25 + 0.5 * k / Math.max(n - 1, 1)));
    s.dispatchEvent(new Event('input'));
    document.getElementById('tool-pose').getBoundingClientRect();  // + style and layout
    out.push(performance.now() - t0);
  }
  var t1 = performance.now();
  viewer.render();
  viewer.renderer.getContext().finish();
  return {moves: out, render: performance.now() - t1};
})"""


def slider_timing(browser: Browser, slider: int = 1, n: int = 40) -> dict:
    """Answer times of n moves of a teach-panel slider, measured in the page.

    Each move sets the slider and dispatches its ``input`` event, then forces
    style and layout (``performance.now()`` around both); then one WebGL frame
    is drawn and waited for.

    Returns:
        ``{"moves": [ms per move], "render": ms for the frame}``.
    """
    return browser.evaluate(f"{SLIDER_TIMING_JS}('rk-slider-{int(slider)}', {int(n)})")
