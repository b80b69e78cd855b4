"""A bounded outgoing queue for one websocket client of the live viewer.

A client that reads slowly (or never) must not make the server buffer without
bound. :class:`Outbox` writes a message at once when nothing is waiting for
the client; otherwise it keeps the message, replacing an older one with the
same key (a newer ``q`` or transform makes the older one moot), and writes what
it kept when the client has read the last batch. A client with more than
:data:`~robokin.limits.WS_MAX_PENDING_BYTES` waiting, or whose oldest write has
waited :data:`~robokin.limits.WS_SLOW_CLIENT_S`, is closed. Runs on the
server's event loop only.
"""

from __future__ import annotations

import itertools
import time

from robokin.limits import WS_MAX_PENDING_BYTES, WS_SLOW_CLIENT_S

_unique = itertools.count()


class Outbox:
    """Bounded, coalescing writes to one ``tornado.websocket.WebSocketHandler``.

    Attributes:
        closed: The client was closed for being too far behind (or went away).
    """

    def __init__(self, handler, max_bytes: int = WS_MAX_PENDING_BYTES, max_wait=WS_SLOW_CLIENT_S):
        self._handler = handler
        self._max_bytes, self._max_wait = max_bytes, max_wait
        self._in_flight = 0  # writes not yet flushed to the socket
        self._since: float | None = None  # when the oldest unflushed write started
        self._kept: dict = {}  # key -> (data, binary), in arrival order
        self._kept_bytes = 0
        self.closed = False

    def send(self, data, binary: bool = False, key=None) -> None:
        """Write ``data`` now, or keep it (replacing an older message with this ``key``)."""
        if self.closed:
            return
        if self._in_flight == 0:
            self._write(data, binary)
            return
        if self._since is not None and time.monotonic() - self._since > self._max_wait:
            self._drop(f"has not read for {self._max_wait:.0f} s")
            return
        key = next(_unique) if key is None else key
        old = self._kept.pop(key, None)
        if old is not None:
            self._kept_bytes -= len(old[0])
        self._kept[key] = (data, binary)
        self._kept_bytes += len(data)
        if self._kept_bytes > self._max_bytes:
            self._drop(f"is more than {self._max_bytes} bytes behind")

    @property
    def pending_bytes(self) -> int:
        """Bytes kept, not yet handed to the socket."""
        return self._kept_bytes

    def _write(self, data, binary: bool) -> None:
        try:
            future = self._handler.write_message(data, binary=binary)
        except Exception:  # the client is closing
            self.closed = True
            return
        if self._in_flight == 0:
            self._since = time.monotonic()
        self._in_flight += 1
        future.add_done_callback(self._flushed)

    def _flushed(self, future) -> None:
        self._in_flight -= 1
        if future.cancelled() or future.exception() is not None:
            self.closed = True
            return
        if self._in_flight == 0:
            self._since = None
            kept, self._kept, self._kept_bytes = self._kept, {}, 0
            for data, binary in kept.values():
                self._write(data, binary)

    def _drop(self, why: str) -> None:
        self.closed = True
        self._kept, self._kept_bytes = {}, 0
        try:
            self._handler.close(1008, f"client {why}"[:120])
        except Exception:  # already closing
            pass
