"""The live viewer's accept loop: a cap on connections, half-open ones evicted.

tornado's own accept handler takes every connection until the process runs out
of file descriptors and then logs a traceback on every turn of the loop.
:class:`ConnectionGuard` accepts instead: at most
:data:`~robokin.limits.MAX_HTTP_CONNECTIONS` (and never more than half the
open-file limit) are open; at the cap a new connection closes the oldest one
that has not become a websocket (a half-open request, or a client that never
reads its page), so a real request is always served. Connections that are
not websockets are closed after :data:`~robokin.limits.HTTP_CONNECTION_MAX_S`.
When ``accept`` fails (no descriptors left), accepting pauses for 0.1 s and one
warning line is printed at most every 10 s.
"""

from __future__ import annotations

import errno
import resource
import socket
import sys
import time
import weakref

from robokin.limits import HTTP_CONNECTION_MAX_S, MAX_HTTP_CONNECTIONS

_OUT_OF_RESOURCES = (errno.EMFILE, errno.ENFILE, errno.ENOBUFS, errno.ENOMEM)


def connection_cap(limit: int = MAX_HTTP_CONNECTIONS) -> int:
    """``limit``, lowered to half this process's open-file limit."""
    soft, _ = resource.getrlimit(resource.RLIMIT_NOFILE)
    if soft != resource.RLIM_INFINITY:
        limit = min(limit, max(8, soft // 2))
    return limit


class ConnectionGuard:
    """Accept connections on ``sock`` for a tornado ``HTTPServer``, within bounds.

    Args:
        http: The ``tornado.httpserver.HTTPServer`` (its ``handle_stream`` serves them).
        sock: The listening, non-blocking socket.
        loop: The server's asyncio loop (this runs on it).
        max_connections: Open connections at most (see :func:`connection_cap`).
        max_age: Lifetime of a connection that is not a websocket [s].
    """

    def __init__(self, http, sock, loop, max_connections=None, max_age=HTTP_CONNECTION_MAX_S):
        self._http, self._sock, self._loop = http, sock, loop
        self.max_connections = max_connections or connection_cap()
        self._max_age = max_age
        self._open: list = []  # (accept time, IOStream), oldest first
        self.websockets: weakref.WeakSet = weakref.WeakSet()  # streams that were upgraded
        self._warned = -1e9
        self._paused = False
        self._stopped = False

    def start(self) -> None:
        """Begin accepting (call on the loop)."""
        self._loop.add_reader(self._sock.fileno(), self._accept)
        self._loop.call_later(1.0, self._sweep)

    def stop(self) -> None:
        """Stop accepting (call on the loop)."""
        if not self._paused:
            self._loop.remove_reader(self._sock.fileno())
        self._paused = self._stopped = True

    @property
    def open_count(self) -> int:
        """Connections open now."""
        self._prune()
        return len(self._open)

    def _prune(self) -> None:
        self._open = [(t, s) for t, s in self._open if not s.closed()]

    def _accept(self) -> None:
        from tornado.iostream import IOStream

        for _ in range(64):  # a batch per turn of the loop: other work keeps its share
            try:
                conn, address = self._sock.accept()
            except (BlockingIOError, InterruptedError):
                return
            except ConnectionAbortedError:
                continue
            except OSError as err:
                if err.errno in _OUT_OF_RESOURCES:
                    self._pause(err)
                    return
                raise
            self._prune()
            if len(self._open) >= self.max_connections:
                self._evict()
            conn.setblocking(False)
            conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            stream = IOStream(conn)
            self._open.append((time.monotonic(), stream))
            self._http.handle_stream(stream, address)

    def _evict(self) -> None:
        for i, (_, stream) in enumerate(self._open):
            if stream not in self.websockets:
                del self._open[i]
                stream.close()
                return

    def _pause(self, err: OSError) -> None:
        now = time.monotonic()
        if now - self._warned > 10.0:
            self._warned = now
            print(
                f"robokin: warning: viewer: cannot accept a connection ({err.strerror}); "
                f"{self.open_count} open, retrying",
                file=sys.stderr,
                flush=True,
            )
        self._loop.remove_reader(self._sock.fileno())
        self._paused = True

        def resume():
            if self._paused and not self._stopped:
                self._paused = False
                self._loop.add_reader(self._sock.fileno(), self._accept)

        self._loop.call_later(0.1, resume)

    def _sweep(self) -> None:
        limit = time.monotonic() - self._max_age
        for born, stream in self._open:
            if born < limit and stream not in self.websockets:
                stream.close()
        self._prune()
        if not self._stopped:
            self._loop.call_later(1.0, self._sweep)
