"""What runs around every task on a worker: one kernel thread, a sane allocator.

Two settings of a worker process make robokin's chunks slow, and neither is the
chunk's fault, so :func:`run_task` (what the engines submit) fixes both for the
duration of a task:

- numba's thread count is per *thread*, and Dask runs tasks in its own
  threads: the task sets one kernel thread where it runs
  (:func:`one_kernel_thread`), so the workers do not oversubscribe the cores.
- Dask's nanny starts its workers with ``MALLOC_TRIM_THRESHOLD_=65536``
  (config ``distributed.nanny.pre-spawn-environ``). Fixing any glibc malloc
  threshold switches off glibc's *dynamic* mmap threshold, so every array of
  128 KiB or more becomes a fresh ``mmap`` whose pages fault in zeroed, and
  freed heap tops are trimmed at 64 KiB. A reachability chunk allocates
  thousands of such 0.1-3 MB temporaries: measured on the closed-form 6R map,
  1.6-2x the CPU time of the same chunk in a process without the variable (the
  difference is kernel time). :func:`glibc_thresholds` raises the thresholds to
  what glibc's dynamic rule would reach for these sizes (mmap 32 MiB, trim
  64 MiB) during the task and puts the environment's values back afterwards,
  so the worker's memory policy between tasks is the one its owner chose. It
  acts only in a worker process started with such a variable, on glibc.
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading
import time

M_TRIM_THRESHOLD, M_MMAP_THRESHOLD = -1, -3  # glibc's mallopt parameters (malloc.h)
TASK_MMAP_THRESHOLD = 32 << 20  # [bytes] glibc's upper bound of its dynamic mmap threshold
TASK_TRIM_THRESHOLD = 64 << 20  # [bytes] twice the mmap threshold, as glibc's dynamic rule
GLIBC_MMAP_DEFAULT = 128 << 10  # [bytes]
_ENV = ("MALLOC_TRIM_THRESHOLD_", "MALLOC_MMAP_THRESHOLD_")


def in_worker_process() -> bool:
    """True in a process started by a pool or a Dask nanny (not the user's own)."""
    import multiprocessing

    return multiprocessing.parent_process() is not None


def one_kernel_thread() -> None:
    """In a worker process: one numba thread for the calling thread (per-thread setting)."""
    if not in_worker_process():
        return  # in-process execution keeps the user's setting
    try:
        import numba

        if numba.get_num_threads() != 1:
            numba.set_num_threads(1)
    except ImportError:
        pass


def _mallopt():
    """The C library's ``mallopt`` on glibc, else None (another C library, no ctypes)."""
    import platform

    if platform.system() != "Linux" or platform.libc_ver()[0] != "glibc":
        return None
    try:
        import ctypes

        return ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):
        return None


def _env_bytes(name: str) -> int | None:
    try:
        return int(os.environ[name])
    except (KeyError, ValueError):
        return None


_LOCK = threading.Lock()
_ACTIVE = [0]  # tasks inside glibc_thresholds in this process (Dask may run several threads)


@contextlib.contextmanager
def glibc_thresholds():
    """During the block: glibc's malloc thresholds at 32 MiB (mmap) and 64 MiB (trim).

    Only in a worker process whose environment fixes a threshold (the module
    docstring); the environment's values are set back when the last task of
    the process that is inside such a block leaves it.
    """
    fixed = [_env_bytes(name) for name in _ENV]
    mallopt = _mallopt() if in_worker_process() and any(v is not None for v in fixed) else None
    if mallopt is None:
        yield
        return
    with _LOCK:
        if _ACTIVE[0] == 0:
            mallopt(M_MMAP_THRESHOLD, TASK_MMAP_THRESHOLD)
            mallopt(M_TRIM_THRESHOLD, TASK_TRIM_THRESHOLD)
        _ACTIVE[0] += 1
    try:
        yield
    finally:
        with _LOCK:
            _ACTIVE[0] -= 1
            if _ACTIVE[0] == 0:
                trim, mmap = fixed
                mmap = GLIBC_MMAP_DEFAULT if mmap is None else mmap
                mallopt(M_MMAP_THRESHOLD, mmap)
                # glibc's rule for a fixed mmap threshold alone: trim at twice it
                mallopt(M_TRIM_THRESHOLD, 2 * mmap if trim is None else trim)


#: How often a local worker checks that the process that started it still runs [s].
WATCH_PERIOD = 0.25


def _gone(pid: int) -> bool:
    """Whether process ``pid`` has exited (a zombie, exited but not yet reaped, counts)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    except PermissionError:  # a pid taken over by another user's process
        return True
    try:
        with open(f"/proc/{pid}/stat", "rb") as handle:
            state = handle.read().rsplit(b")", 1)[1].split()[0]
    except (OSError, IndexError):
        return False  # no /proc: the kill test above is all there is
    return state in (b"Z", b"X")


def _watch(pid: int) -> None:
    while not _gone(pid):
        time.sleep(WATCH_PERIOD)
    os._exit(1)  # the job is gone: so is this worker (its result has nowhere to go)


def start_local_worker(owner: int) -> None:
    """Initializer of every local pool worker: it never outlives the command that started it.

    - SIGINT is ignored: Ctrl-C reaches the whole process group, and the
      command, not each worker, decides what stops (it terminates the pool).
    - A daemon thread ends the worker within :data:`WATCH_PERIOD` once the
      process ``owner`` has exited, however it exited (SIGKILL included), so no
      worker (and, once its workers are gone, no forkserver) is left running.

    Args:
        owner: Process id of the command that owns the pool.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(target=_watch, args=(owner,), name="robokin-owner-watch", daemon=True).start()


def run_task(fn, task):
    """``fn(task)`` with the worker settings of the module docstring (what engines submit)."""
    one_kernel_thread()
    with glibc_thresholds():
        return fn(task)


__all__ = [
    "glibc_thresholds",
    "in_worker_process",
    "one_kernel_thread",
    "run_task",
    "start_local_worker",
]
