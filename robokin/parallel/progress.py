"""A one-line progress bar on stderr, shown only when stderr is a terminal."""

from __future__ import annotations

import sys
import time


class Progress:
    """Counts finished chunks and redraws ``label [#####.....] k/n  t s``.

    The empty bar (0/n) is drawn when the job starts, so a job whose first
    chunk takes long still shows that it runs.

    Args:
        total: Number of chunks.
        label: Text before the bar.
        enabled: Force on/off; default: when ``stream`` is a terminal.
        stream: Where to draw (stderr).
    """

    def __init__(self, total: int, label: str = "", enabled: bool | None = None, stream=None):
        self.total = max(int(total), 1)
        self.label = label
        self.stream = sys.stderr if stream is None else stream
        isatty = getattr(self.stream, "isatty", lambda: False)
        self.enabled = bool(isatty()) if enabled is None else enabled
        self.done = 0
        self.t0 = time.perf_counter()
        self.update(0)

    def update(self, k: int = 1) -> None:
        """Mark ``k`` more chunks finished (0: redraw)."""
        self.done += k
        if not self.enabled:
            return
        frac = min(self.done / self.total, 1.0)
        bar = "#" * int(30 * frac) + "." * (30 - int(30 * frac))
        dt = time.perf_counter() - self.t0
        self.stream.write(f"\r{self.label} [{bar}] {self.done}/{self.total} {dt:6.1f} s")
        self.stream.flush()

    def close(self) -> None:
        """End the line."""
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()


__all__ = ["Progress"]
