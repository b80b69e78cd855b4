"""Stops by a signal (Ctrl-C, ``kill PID``) that cannot be lost.

Python runs a signal handler between two bytecodes of the main thread, and the
exception it raises (KeyboardInterrupt, :class:`robokin.errors.Terminated`)
unwinds the job. When that moment falls inside a ``__del__``, a weakref
callback or another finaliser, Python prints "Exception ignored in ..." and
drops the exception: the job would run on, write its outputs and exit 0. So
the handlers installed here also record the signal, and :func:`check_stop`
raises it again: :func:`robokin.outputs.write_files` calls it before the first
rename, and the command line before it reports success. A leaf module.
"""

from __future__ import annotations

import signal
import sys

from robokin.errors import Terminated

_pending: int | None = None
_pool_killed = False


def _stop(signum: int) -> KeyboardInterrupt:
    return KeyboardInterrupt() if signum == signal.SIGINT else Terminated(signum)


def _on_signal(signum, frame):
    global _pending
    _pending = signum
    raise _stop(signum)


def _quiet_dropped_stops(unraisable) -> None:
    """sys.unraisablehook: a stop dropped in a finaliser is recorded, so not printed."""
    if _pending is not None and isinstance(unraisable.exc_value, KeyboardInterrupt):
        return
    _previous_hook(unraisable)


_previous_hook = sys.unraisablehook


def install() -> tuple:
    """Handle SIGINT and SIGTERM by recording them and raising their stop.

    Only in the main thread (signal handlers cannot be set elsewhere), and only
    where Python's defaults are in place (an embedding program's own handler
    wins). Forgets a signal recorded before. A stop dropped in a finaliser is
    not printed as "Exception ignored in ..." (the command says it stopped).

    Returns:
        What :func:`restore` needs to put everything back.
    """
    global _pending, _previous_hook
    _pending = None
    previous = ({}, sys.unraisablehook)
    if sys.unraisablehook is not _quiet_dropped_stops:
        _previous_hook = sys.unraisablehook
        sys.unraisablehook = _quiet_dropped_stops
    defaults = {signal.SIGINT: signal.default_int_handler, signal.SIGTERM: signal.SIG_DFL}
    for signum, default in defaults.items():
        try:
            handler = signal.getsignal(signum)
            if handler in (default, _on_signal):
                signal.signal(signum, _on_signal)
                previous[0][signum] = handler
        except ValueError:  # not the main thread
            break
    return previous


def restore(previous: tuple) -> None:
    """Undo :func:`install`: the handlers and hook it replaced, no signal recorded."""
    global _pending
    handlers, hook = previous
    for signum, handler in handlers.items():
        signal.signal(signum, handler)
    sys.unraisablehook = hook
    _pending = None


def pending() -> int | None:
    """The signal number received since :func:`install`, or None."""
    return _pending


def check_stop() -> None:
    """Raise the stop of a signal received since :func:`install` (even one swallowed since).

    Raises:
        KeyboardInterrupt: After SIGINT.
        Terminated: After SIGTERM.
    """
    if _pending is not None:
        raise _stop(_pending)


def note_pool_killed() -> None:
    """Record that this process killed a pool of worker processes (see :func:`pool_killed`)."""
    global _pool_killed
    _pool_killed = True


def pool_killed() -> bool:
    """Whether this process killed a worker pool: the command line then leaves at once."""
    return _pool_killed
