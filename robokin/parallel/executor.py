"""Engines that run a job's tasks: local processes or a Dask distributed cluster."""

from __future__ import annotations

import os
import time
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from typing import Any

import numpy as np

from robokin.errors import ParallelError, RobokinError  # noqa: F401 (re-exported)
from robokin.limits import MAX_WORKERS_PER_CORE
from robokin.parallel.progress import Progress
from robokin.parallel.worker import run_task, start_local_worker
from robokin.registry import Registry
from robokin.stops import check_stop, note_pool_killed


def max_workers() -> int:
    """Most local worker processes a job may start: MAX_WORKERS_PER_CORE per core."""
    return MAX_WORKERS_PER_CORE * (os.cpu_count() or 1)


def check_workers(workers: int | None, source: str | None = None) -> None:
    """Raise ParallelError (``where="--workers"``) unless None or 1 <= workers <= max_workers()."""
    if workers is None:
        return
    if isinstance(workers, bool) or not isinstance(workers, int | np.integer):
        raise ParallelError(
            f"the worker count must be a whole number, got {workers!r}"[:120],
            source=source,
            where="--workers",
        )
    if not 1 <= workers <= max_workers():
        raise ParallelError(
            f"need 1 to {max_workers()} workers ({MAX_WORKERS_PER_CORE} per core), got {workers}",
            source=source,
            where="--workers",
        )


_END = object()
POOL_START = 1.0  # [s] start-up of a local pool (processes, imports, kernels), measured ~0.5-1 s


class Executor:
    """The interface: ``imap(fn, tasks)`` yields ``fn(task)`` in task order.

    Attributes:
        name: ``local`` or ``dask`` (reported in the JSON of the commands).
        workers: Number of worker processes the engine runs tasks on.
    """

    name = "base"
    workers = 1

    @property
    def workers_used(self) -> int:
        """Workers the jobs so far ran on (what a report should name)."""
        return self.workers

    def _submit(self, fn: Callable, task: Any):  # -> a future with .result()
        raise NotImplementedError

    def _result(self, future) -> Any:
        """The result of a finished future (an engine may translate its failures)."""
        return future.result()

    def _wait_any(self, futures: list) -> None:
        """Block until one of the unfinished ``futures`` is done."""
        from concurrent.futures import FIRST_COMPLETED, wait

        wait(futures, return_when=FIRST_COMPLETED)

    def imap(
        self, fn: Callable, tasks: Iterable, window: int | None = None, ahead: int | None = None
    ) -> Iterator[Any]:
        """Results of ``fn`` over ``tasks``, in order, with a bounded window in flight.

        New tasks are submitted as soon as *any* task finishes, so one slow task
        does not idle the workers while its successors finish; their results
        wait (at most ``ahead`` of them) until it is in, and are yielded in order.

        Args:
            fn: A module-level (picklable) function of one task.
            tasks: The tasks (picklable).
            window: Unfinished tasks in flight at once (default 2 per worker).
            ahead: Tasks submitted but not yet yielded, at most (default 4 x window).
        """
        window = max(1, window or 2 * self.workers)
        ahead = max(window, ahead or 4 * window)
        pending: deque = deque()  # submitted, not yet yielded, in task order
        it = iter(tasks)
        more = True
        try:
            while True:
                check_stop()  # a signal swallowed by a finaliser still stops the job here
                running = [f for f in pending if not f.done()]
                while more and len(running) < window and len(pending) < ahead:
                    task = next(it, _END)
                    if task is _END:
                        more = False
                        break
                    fut = self._submit(fn, task)
                    pending.append(fut)
                    if not fut.done():
                        running.append(fut)
                if not pending:
                    return
                if pending[0].done():
                    yield self._result(pending.popleft())
                else:
                    self._wait_any(running)
        finally:
            for fut in pending:
                fut.cancel()

    def close(self) -> None:
        """Release the workers / the connection (after the running tasks finish)."""

    def terminate(self) -> None:
        """Stop at once: unfinished tasks cancelled, worker processes ended (default: close)."""
        self.close()

    def __enter__(self) -> Executor:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.close()
        else:  # an error, Ctrl-C or SIGTERM: nothing more of this job is wanted
            self.terminate()


class _Done:
    """A finished 'future' for in-process execution."""

    def __init__(self, value):
        self.value = value

    def result(self):
        return self.value

    def done(self) -> bool:
        return True

    def cancel(self) -> None:
        pass


#: The resource tracker process starts with this interpreter's -W options: after a stop
#: has killed the workers it would print "leaked semaphore objects" for the pool's own
#: queues (nothing of the user's), a second line after the command's one.
_TRACKER_QUIET = "ignore:resource_tracker:UserWarning"


def _quiet_resource_tracker() -> None:
    import sys

    if _TRACKER_QUIET not in sys.warnoptions:
        sys.warnoptions.append(_TRACKER_QUIET)


class LocalExecutor(Executor):
    """Local worker processes (all cores by default); ``workers=1`` runs in-process.

    A job of a single task runs in-process (a pool would only add its
    start-up). With the default worker count (``workers=None``) the pool is
    also only started for a job long enough to gain from it: the first task
    runs in-process, and if it times the rest of the job below
    :data:`POOL_START` x workers / (workers - 1) (where N processes would save
    no more than their start-up), the rest runs in-process too. An explicit
    ``workers=N`` always uses N processes. The result is the same either way.

    Args:
        workers: Number of processes (default ``os.cpu_count()``).
    """

    name = "local"

    def __init__(self, workers: int | None = None):
        check_workers(workers)
        self.workers = int(workers or os.cpu_count() or 1)
        self.adaptive = workers is None and self.workers > 1
        self._pool = None
        self._started = False

    def _submit(self, fn, task):
        if self.workers == 1:
            return _Done(fn(task))
        if self._pool is None:
            import multiprocessing as mp
            from concurrent.futures import ProcessPoolExecutor

            # forkserver/spawn: fork() is unsafe once numba's OpenMP threads run here
            _quiet_resource_tracker()
            methods = mp.get_all_start_methods()
            ctx = mp.get_context("forkserver" if "forkserver" in methods else "spawn")
            self._others = set(mp.active_children())  # what is not this pool's
            self._pool = ProcessPoolExecutor(
                max_workers=self.workers,
                mp_context=ctx,
                initializer=start_local_worker,
                initargs=(os.getpid(),),
            )
            self._started = True
        return self._pool.submit(run_task, fn, task)

    @property
    def workers_used(self) -> int:
        """Processes the jobs so far ran on (1 when everything ran in-process)."""
        return self.workers if self._started else 1

    def imap(self, fn, tasks, window=None, ahead=None):  # noqa: D102
        tasks = list(tasks)
        if len(tasks) <= 1 and self._pool is None:  # nothing to share: no pool to start
            return iter([fn(task) for task in tasks])
        if self.adaptive and self._pool is None:
            return self._first_here(fn, tasks, window, ahead)
        return super().imap(fn, tasks, window, ahead)

    def _first_here(self, fn, tasks, window, ahead):
        """The first task in-process; the rest on the pool only if it is worth starting."""
        t = time.perf_counter()
        first = fn(tasks[0])
        seconds = time.perf_counter() - t
        yield first
        rest = tasks[1:]
        if seconds * len(rest) < POOL_START * self.workers / (self.workers - 1):
            for task in rest:
                yield fn(task)
        else:
            yield from super().imap(fn, rest, window, ahead)

    def close(self) -> None:  # noqa: D102
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def terminate(self) -> None:
        """Cancel what has not started and end the worker processes now (SIGKILL)."""
        if self._pool is None:
            return
        import multiprocessing as mp

        self._pool.shutdown(wait=False, cancel_futures=True)
        workers = [p for p in mp.active_children() if p not in self._others]
        for process in workers:
            process.kill()
        for process in workers:
            process.join(timeout=5)
        note_pool_killed()  # the command line leaves by os._exit (robokin.cli.main.main)
        self._pool = None


def local_executor(workers: int | None, address: str | None, timeout: float | None, quiet: bool):
    """Local processes (``address``, ``timeout``, ``quiet`` are the Dask engine's)."""
    return LocalExecutor(workers)


def dask_executor(workers: int | None, address: str | None, timeout: float | None, quiet: bool):
    """The Dask cluster at ``address`` (``workers`` is the cluster's own business)."""
    from robokin.parallel.dask_executor import DEFAULT_TIMEOUT, DaskExecutor

    return DaskExecutor(address, DEFAULT_TIMEOUT if timeout is None else timeout, quiet=quiet)


#: The executors: ``make(workers, address, timeout, quiet) -> Executor``;
#: ``auto`` is ``dask`` when a scheduler address is given, else ``local``.
EXECUTORS: Registry = Registry("executor", auto=lambda address=None: "dask" if address else "local")
EXECUTORS.register("local", local_executor)
EXECUTORS.register("dask", dask_executor)
ENGINES: tuple[str, ...] = EXECUTORS.registered()


def executor_for(
    workers: int | None = None,
    dask: str | None = None,
    dask_timeout: float | None = None,
    quiet: bool = False,
) -> Executor:
    """The engine a user asked for: Dask at ``dask`` if given, else local processes.

    Args:
        workers: Local worker processes (None: all cores, a pool only for a long job).
        dask: A Dask scheduler address ``tcp://host:port``.
        dask_timeout: Bound of every wait on the Dask cluster [s] (None: the default).
        quiet: No log records of Dask's own (the command line's choice).
    """
    make = EXECUTORS.get("auto", address=dask)
    return make(workers, dask, dask_timeout, quiet)


def run_job(
    executor: Executor,
    fn: Callable,
    tasks: list,
    reduce: Callable[[Any, Any], Any],
    initial: Any,
    label: str = "",
    progress: bool | None = None,
) -> Any:
    """Fold ``reduce(state, fn(task))`` over the tasks in order, from ``initial``.

    Args:
        executor: An :class:`Executor`.
        fn: Module-level function of one task -> partial result.
        tasks: The tasks (their order fixes the reduction order).
        reduce: ``reduce(state, partial) -> state`` (may update state in place).
        initial: The starting state.
        label: Progress-bar text.
        progress: Show the bar (default: when stderr is a terminal).

    Returns:
        The final state.
    """
    bar = Progress(len(tasks), label or executor.name, enabled=progress)
    state = initial
    try:
        for partial in executor.imap(fn, tasks):
            state = reduce(state, partial)
            bar.update()
            check_stop()
    finally:
        bar.close()
    return state


__all__ = [
    "ENGINES",
    "EXECUTORS",
    "Executor",
    "LocalExecutor",
    "ParallelError",
    "check_workers",
    "executor_for",
    "max_workers",
    "run_job",
]
