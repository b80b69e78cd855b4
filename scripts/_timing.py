"""Timing helper shared by the benchmark scripts."""

from __future__ import annotations

import time


def best(fn, repeat: int) -> float:
    """Smallest wall time [s] of ``repeat`` calls of ``fn``."""
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)
