"""The executor options every heavy command shares: ``--workers N``, ``--dask ADDRESS``."""

from __future__ import annotations

from robokin.errors import ParallelError


def add_executor_arguments(parser) -> None:
    """Add ``--workers N`` (local processes) and ``--dask ADDRESS`` to an argparse parser."""
    parser.add_argument(
        "--workers", type=int, default=None, help="local worker processes (default: all cores)"
    )
    parser.add_argument(
        "--dask", metavar="ADDRESS", help="run on the Dask scheduler at ADDRESS (tcp://host:port)"
    )


def check_executor_arguments(args, error=ParallelError) -> None:
    """Raise ``error`` (source: the command's SOURCE) for a worker count below 1.

    Called before the long work, so a bad count fails before anything runs.
    """
    if args.workers is not None and args.workers < 1:
        raise error(
            f"need at least one worker, got {args.workers}",
            source=getattr(args, "source", None),
            where="--workers",
        )


def executor_from_arguments(args):
    """The :class:`~robokin.parallel.Executor` the options ask for (a context manager)."""
    from robokin.parallel.executor import executor_for

    check_executor_arguments(args)
    return executor_for(args.workers, args.dask)


__all__ = ["add_executor_arguments", "check_executor_arguments", "executor_from_arguments"]
