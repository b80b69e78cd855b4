"""The executor options every heavy command shares: ``--workers N``, ``--dask ADDRESS``."""

from __future__ import annotations

import argparse

from robokin.errors import ParallelError
from robokin.limits import MAX_DASK_TIMEOUT, MAX_WORKERS_PER_CORE
from robokin.parallel.dask_executor import DEFAULT_TIMEOUT, check_address
from robokin.parallel.executor import check_workers, max_workers


def _positive_seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(f"expected seconds, got {text[:40]!r}") from err
    if not 0.0 < value <= MAX_DASK_TIMEOUT:
        raise argparse.ArgumentTypeError(
            f"expected seconds in (0, {MAX_DASK_TIMEOUT:g}], got {text[:40]}"
        )
    return value


def _worker_count(text: str) -> int:
    limit = max_workers()
    try:
        value = int(text.strip(), 10)
    except ValueError as err:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text[:40]!r}") from err
    if not 1 <= value <= limit:
        raise argparse.ArgumentTypeError(
            f"expected 1 to {limit} worker processes ({MAX_WORKERS_PER_CORE} per core), "
            f"got {text[:40]}"
        )
    return value


def add_executor_arguments(parser) -> None:
    """Add ``--workers N``, ``--dask ADDRESS`` and ``--dask-timeout S`` to an argparse parser."""
    parser.add_argument(
        "--workers",
        type=_worker_count,
        default=None,
        help=f"local worker processes, 1 to {MAX_WORKERS_PER_CORE} per core "
        "(default: all cores, for a job long enough to gain from them)",
    )
    parser.add_argument(
        "--dask",
        metavar="ADDRESS",
        help="run on your own Dask scheduler at tcp://HOST:PORT (it can run code here: "
        "never connect to one you do not trust)",
    )
    parser.add_argument(
        "--dask-timeout",
        type=_positive_seconds,
        default=None,
        metavar="S",
        help=f"bound of every wait on the Dask cluster: connecting, the first worker, a lost "
        f"scheduler or workers (default {DEFAULT_TIMEOUT:g} s)",
    )


def check_executor_arguments(args, error=ParallelError) -> None:
    """Raise ``error`` for a bad worker count or scheduler address, before any work.

    Called before the long work, so a bad request fails at once.

    Args:
        args: The parsed options (``workers``, ``dask``; ``source`` names the error).
        error: The RobokinError class the command raises for its options.
    """
    try:
        check_workers(args.workers)
        if args.dask:
            check_address(args.dask)
    except ParallelError as err:
        raise error(err.what, source=getattr(args, "source", None), where=err.where) from err


def executor_from_arguments(args):
    """The :class:`~robokin.parallel.Executor` the options ask for (a context manager)."""
    from robokin.parallel.executor import executor_for

    check_executor_arguments(args)
    return executor_for(args.workers, args.dask, getattr(args, "dask_timeout", None), quiet=True)


__all__ = ["add_executor_arguments", "check_executor_arguments", "executor_from_arguments"]
