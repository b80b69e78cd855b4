"""Batch forward-kinematics engines: one registry, one signature, chosen by name.

Every engine is ``engine(job, Q, out) -> None``: it validates the
configurations Q (N, nq) through the job (raising or warning as
:meth:`~robokin.kinematics.joints.JointMap.check_batch` does) and fills
``out`` (N, 4, 4) with the poses of the job's frame.

- ``numba``: a compiled kernel, parallel over configurations (``prange``),
  cached on disk; it checks Q in the same pass. ``pip install 'robokin[fast]'``.
- ``numpy``: the same product vectorised over chunks of configurations.
- ``pinocchio``: a Python loop over ``pin.forwardKinematics`` (the reference).
- ``auto``: numba if usable and N >= AUTO_NUMBA_MIN with a warm cache, or
  N >= AUTO_NUMBA_COLD_MIN (announcing the compilation on stderr), else numpy
  (:func:`use_numba`, :mod:`robokin.jit`).

A new engine is one function registered in :data:`ENGINES` (a
:class:`robokin.registry.Registry`, which also decides ``auto``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from robokin import jit
from robokin.errors import EngineNotFound, OptionalDependencyError
from robokin.kinematics.tree import Chain, fk_chain
from robokin.registry import Registry

#: ``auto`` uses numba from this many configurations on (below, numpy is as quick
#: and a process need not import numba at all).
AUTO_NUMBA_MIN = 2048
#: ... when the kernel's cache is warm; from this many when it must compile (~10 s,
#: what numpy takes for ~3e7 rows), so small jobs never wait for a compilation.
AUTO_NUMBA_COLD_MIN = 1_000_000
#: Configurations per chunk of the numpy engine.
CHUNK = 32768


@dataclass(frozen=True)
class BatchJob:
    """What an engine needs to evaluate one frame of one robot.

    Attributes:
        chain: ``chain()`` -> the frame's :class:`Chain` (its columns index
            ``tree_batch(Q)``); a call, so the reference engine never needs it.
        lower, upper: Bounds of the fast check of Q (limits with their slack).
        check: Validates Q (raises or warns), as ``JointMap.check_batch``.
        report: ``report(Q, nonfinite, outside)``: raise or warn for counts.
        tree_batch: Q (N, nq) -> the chain's input (the q-map's tree coordinates).
        fused: ``tree_batch`` is the identity, so Q can be checked and evaluated
            in one pass.
        poses: ``poses(Q, out)``: the per-row reference (the q-map's ``expand``
            and Pinocchio's FK for every row).
        chunk: Rows per chunk of the numpy engine.

    """

    chain: Callable[[], Chain]
    lower: np.ndarray
    upper: np.ndarray
    check: Callable[[np.ndarray], None]
    report: Callable[[np.ndarray, int, int], None]
    tree_batch: Callable[[np.ndarray], np.ndarray]
    fused: bool
    poses: Callable[[np.ndarray, np.ndarray], None]
    chunk: int = CHUNK


def numba_available() -> bool:
    """Whether numba imports and can cache its kernels (the ``fast`` extra; :mod:`robokin.jit`)."""
    return jit.available()


def use_numba(rows: int, kernel: str = "fk_chain") -> bool:
    """The ``auto`` choice for ``rows`` configurations of a kernel of ``_numba_kernels``.

    numba from AUTO_NUMBA_MIN rows when its cache is warm, from AUTO_NUMBA_COLD_MIN
    when it must compile first; else numpy.
    """
    if rows < AUTO_NUMBA_MIN or not numba_available():
        return False
    return jit.use_numba(rows, AUTO_NUMBA_MIN, AUTO_NUMBA_COLD_MIN, jit.FK_KERNELS, kernel)


def numba_kernels():
    """The compiled kernels module (compiled or loaded from the cache once per process).

    Raises:
        OptionalDependencyError: numba is not installed.

    """
    if not numba_available():
        raise OptionalDependencyError("numba", "fast", "compiled batch forward kinematics")
    from robokin.kinematics import _numba_kernels

    return _numba_kernels


def fk_numba(job: BatchJob, Q: np.ndarray, out: np.ndarray) -> None:
    """The compiled engine (checks Q in the same pass when the q-map allows it)."""
    kernels = numba_kernels()
    jit.announce(jit.FK_KERNELS, "fk_chain", "batch FK kernel")
    c = job.chain()
    if job.fused:
        lower, upper = job.lower, job.upper
    else:
        job.check(Q)
        Q = np.ascontiguousarray(job.tree_batch(Q))
        lower = np.full(Q.shape[1], -np.inf)
        upper = np.full(Q.shape[1], np.inf)
    bad = kernels.fk_chain(
        Q, c.R, c.p, c.kind, c.axis, c.column, c.R_frame, c.p_frame, lower, upper, out
    )
    if job.fused:
        job.report(Q, int(bad[0]), int(bad[1]))


def fk_numpy(job: BatchJob, Q: np.ndarray, out: np.ndarray) -> None:
    """The vectorised numpy engine, ``job.chunk`` rows at a time."""
    job.check(Q)
    fk_chain(job.tree_batch(Q), job.chain(), out, chunk=max(1, int(job.chunk)))


def fk_pinocchio(job: BatchJob, Q: np.ndarray, out: np.ndarray) -> None:
    """The reference: a Python loop over Pinocchio's FK, row by row."""
    job.check(Q)
    job.poses(Q, out)


def _auto(rows: int = 1) -> str:
    return "numba" if use_numba(rows) else "numpy"


#: The batch-FK engines: ``engine(job, Q, out) -> None``.
ENGINES: Registry[Callable[[BatchJob, np.ndarray, np.ndarray], None]] = Registry(
    "engine", EngineNotFound, _auto
)
ENGINES.register("numba", fk_numba, lambda: numba_available())
ENGINES.register("numpy", fk_numpy)
ENGINES.register("pinocchio", fk_pinocchio)
#: Valid ``engine=`` names.
ENGINE_NAMES: tuple[str, ...] = ENGINES.names()


def engine_named(name: str, rows: int, source: str | None = None):
    """The engine function for ``name`` (``auto`` resolved for ``rows`` configurations).

    Raises:
        EngineNotFound: Unknown name (a ChoiceError listing the valid ones).

    """
    return ENGINES.get(name, source=source, rows=rows)


__all__ = [
    "AUTO_NUMBA_COLD_MIN",
    "AUTO_NUMBA_MIN",
    "CHUNK",
    "ENGINES",
    "ENGINE_NAMES",
    "BatchJob",
    "engine_named",
    "fk_numba",
    "fk_numpy",
    "fk_pinocchio",
    "numba_available",
    "numba_kernels",
    "use_numba",
]
