"""One BLAS thread for the calibration solvers: speed and results independent of load.

The identification matrices are tall and thin (thousands of rows, tens of
columns): one core factors them in milliseconds, while an OpenBLAS pool of
several threads on a loaded machine waits for the cores and was measured 10x
slower. :func:`one_blas_thread` limits the pool while a solver runs (with
``threadpoolctl``; without it nothing is changed).
"""

from __future__ import annotations

import contextlib
import functools


def one_blas_thread():
    """A context limiting BLAS/LAPACK to one thread (a no-op without threadpoolctl)."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - threadpoolctl is a dependency
        return contextlib.nullcontext()
    return threadpool_limits(limits=1, user_api="blas")


def single_threaded(func):
    """Decorator: run ``func`` inside :func:`one_blas_thread`."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        with one_blas_thread():
            return func(*args, **kwargs)

    return wrapper
