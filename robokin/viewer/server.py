"""A live meshcat server bound to 127.0.0.1 only, in a background thread.

meshcat's own server (``meshcat.servers.zmqserver``) listens on every
interface and runs as a subprocess fed over zmq. This one serves the same
viewer JavaScript and websocket protocol with tornado, in-process, bound to
the loopback address: no zmq, no child process to orphan.

The bounds that keep one client from blocking or exhausting it (connection
and websocket caps, header timeouts, per-socket size, rate and outgoing-buffer
limits) are in :mod:`robokin.limits` and docs/security.md.

Routes: ``/`` the page (scene replayed, camera framed, then a websocket for
live updates), ``/ws`` the websocket, ``/teach`` the teach panel's jog
websocket (:mod:`robokin.viewer.teach_server`), ``/static/main.min.js`` is not needed
(the page inlines it).
"""

from __future__ import annotations

import asyncio
import errno
import itertools
import socket
import threading

from robokin import stops
from robokin.errors import PortInUse, RobokinError  # noqa: F401 (re-exported)
from robokin.limits import (
    HTTP_HEADER_TIMEOUT_S,
    MAX_WEBSOCKETS,
    WS_MAX_MESSAGE_BYTES,
    WS_SLOW_CLIENT_S,
)
from robokin.viewer.connections import ConnectionGuard
from robokin.viewer.outbox import Outbox
from robokin.viewer.scene import Scene
from robokin.viewer.teach_server import TEACH_WS, teach_routes
from robokin.viewer.window import page_from_messages

HOST = "127.0.0.1"
DEFAULT_PORT = 7000
PORT_ATTEMPTS = 100


_unique = itertools.count()

LOOPBACK_NAMES = ("127.0.0.1", "localhost", "[::1]")


def host_allowed(host: str | None, port: int) -> bool:
    """Whether an HTTP ``Host`` value names this loopback server (DNS-rebinding guard).

    Accepted: ``127.0.0.1``, ``localhost`` or ``[::1]``, bare or with ``:port``.
    """
    if not host:
        return False
    host = host.strip().lower()
    for name in LOOPBACK_NAMES:
        if host == name or host == f"{name}:{port}":
            return True
    return False


def origin_allowed(origin: str | None, port: int) -> bool:
    """Whether a WebSocket ``Origin`` is a page of this server (``http://`` + an allowed Host)."""
    prefix = "http://"
    return bool(origin) and origin.startswith(prefix) and host_allowed(origin[len(prefix) :], port)


def _bind(port: int) -> socket.socket:
    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((HOST, port))
        sock.listen(128)
    except OSError:
        sock.close()
        raise
    sock.setblocking(False)
    return sock


def bind_socket(port: int | None = None) -> socket.socket:
    """A listening socket on 127.0.0.1.

    Args:
        port: Exactly this port (error if taken), or None for the first free
            port from 7000 up (then any free port).

    Raises:
        PortInUse: ``port`` was given and is in use (or not allowed).
    """
    if port is not None:
        try:
            return _bind(port)
        except OSError as err:
            what = "is in use" if err.errno == errno.EADDRINUSE else f"cannot be used: {err}"
            raise PortInUse(
                f"port {port} on {HOST} {what}; choose another with --port, "
                "or leave --port out for a free one",
                source="--port",
            ) from err
    for candidate in range(DEFAULT_PORT, DEFAULT_PORT + PORT_ATTEMPTS):
        try:
            return _bind(candidate)
        except OSError:
            continue
    return _bind(0)


class ViewerServer:
    """Serve a :class:`Scene` on http://127.0.0.1:PORT/ until :meth:`close`.

    Attributes:
        scene: The scene; later changes (``arm.display(q)``) reach open pages.
        port: The bound port.
        url: ``http://127.0.0.1:PORT/``.
    """

    def __init__(self, scene: Scene, port: int | None = None):
        import tornado.httpserver  # meshcat depends on tornado
        import tornado.web
        import tornado.websocket

        self.scene = scene
        self._sock = bind_socket(port)
        self.port = self._sock.getsockname()[1]
        self.url = f"http://{HOST}:{self.port}/"
        self._clients: dict = {}  # scene websocket -> its Outbox
        self._ready = threading.Event()
        self._loop: asyncio.AbstractEventLoop | None = None
        #: The teach endpoint's jog thread (``teach_routes`` sets it; :meth:`close` stops it).
        self.jog_worker = None
        self._page_cache: tuple = (None, b"")
        self._pending: dict = {}  # scene commands the loop has not sent yet
        self._pending_lock = threading.Lock()
        self.guard: ConnectionGuard | None = None
        server = self

        class Page(tornado.web.RequestHandler):
            def prepare(self):  # loopback Host values only
                if not host_allowed(self.request.host, server.port):
                    raise tornado.web.HTTPError(403)

            def get(self):
                page = server.page()
                self.set_header("Cache-Control", "no-store")
                self.set_header("Content-Type", "text/html; charset=UTF-8")
                # the head on its own, then the shared page bytes: tornado would
                # otherwise join head and body, a copy of the page per client
                self.set_header("Content-Length", str(len(page)))
                self.flush()
                self.write(page)

        class Socket(tornado.websocket.WebSocketHandler):
            def prepare(self):  # loopback Host values only
                if not host_allowed(self.request.host, server.port):
                    raise tornado.web.HTTPError(403)

            def check_origin(self, origin):  # only pages served from this host
                return origin_allowed(origin, server.port)

            def open(self):
                if server.admit_websocket(self):
                    server._clients[self] = Outbox(self)

            def on_close(self):
                server._clients.pop(self, None)

            async def on_message(self, message):  # the page sends nothing on this socket
                await asyncio.sleep(0)  # a flood of them: one per turn of the loop

        routes = [(r"/", Page), (r"/ws", Socket)]
        routes += teach_routes(self)  # the teach panel's jog websocket
        self._app = tornado.web.Application(
            routes,
            websocket_max_message_size=WS_MAX_MESSAGE_BYTES,
            websocket_ping_interval=WS_SLOW_CLIENT_S / 2,  # a client that does not answer is closed
            websocket_ping_timeout=WS_SLOW_CLIENT_S / 2,
        )
        self._tornado_http = tornado.httpserver.HTTPServer
        self._thread = threading.Thread(target=self._run, name="robokin-viewer", daemon=True)
        self._thread.start()
        self._ready.wait(10)
        scene.window.add_listener(self._broadcast)

    def page(self) -> bytes:
        """The page (UTF-8), rebuilt only when the scene changed (clients share one copy)."""
        scene = self.scene
        extra_js = scene.camera_js() + scene.teach_js(TEACH_WS)
        key = (scene.window.version, scene.title, scene.caption(), extra_js)
        if self._page_cache[0] != key:
            text = page_from_messages(
                scene.window.messages(),
                title=scene.title,
                caption=scene.caption(),
                extra_js=extra_js,
                live=True,
                ws_path="/ws",
            )
            self._page_cache = (key, text.encode("utf-8"))
        return self._page_cache[1]

    def websocket_count(self) -> int:
        """Open websockets of this server (scene and teach)."""
        return len(self.guard.websockets) if self.guard is not None else 0

    def admit_websocket(self, handler) -> bool:
        """Count a new websocket, or close it (code 1013) when MAX_WEBSOCKETS are open."""
        if self.websocket_count() >= MAX_WEBSOCKETS:
            handler.close(1013, f"more than {MAX_WEBSOCKETS} websockets open")
            return False
        self.guard.websockets.add(handler.ws_connection.stream)
        return True

    def _run(self) -> None:
        loop = asyncio.new_event_loop()
        asyncio.set_event_loop(loop)
        self._loop = loop
        self._http = self._tornado_http(
            self._app,
            idle_connection_timeout=HTTP_HEADER_TIMEOUT_S,
            body_timeout=HTTP_HEADER_TIMEOUT_S,
            max_header_size=16_384,
            max_body_size=WS_MAX_MESSAGE_BYTES,
        )
        self.guard = ConnectionGuard(self._http, self._sock, loop)
        self.guard.start()
        loop.call_soon(self._ready.set)
        try:
            loop.run_forever()
        finally:
            loop.run_until_complete(loop.shutdown_asyncgens())
            loop.close()

    def _broadcast(self, packed: bytes, key: str | None = None) -> None:
        """Send a scene command to every page (any thread; coalesced by ``key``).

        Commands wait in one ordered dict until the loop sends them: a newer
        transform of a node replaces the waiting one, so a Python loop calling
        ``arm.display`` faster than the pages read queues one per node at most.
        """
        with self._pending_lock:
            first = not self._pending
            self._pending.pop(key, None)
            self._pending[next(_unique) if key is None else key] = (packed, key)
        if first and self._loop is not None and not self._loop.is_closed():
            self._loop.call_soon_threadsafe(self._send_pending)

    def _send_pending(self) -> None:
        with self._pending_lock:
            pending, self._pending = self._pending, {}
        for packed, key in pending.values():
            for client, outbox in list(self._clients.items()):
                outbox.send(packed, binary=True, key=key)
                if outbox.closed:
                    self._clients.pop(client, None)

    @property
    def loop(self) -> asyncio.AbstractEventLoop | None:
        """The server's event loop (None before it starts; closed after :meth:`close`)."""
        return self._loop

    def close(self) -> None:
        """Stop serving and release the port (idempotent)."""
        self.scene.window.remove_listener(self._broadcast)
        loop = self._loop
        if loop is None or loop.is_closed() or not self._thread.is_alive():
            return

        def stop():
            if self.jog_worker is not None:
                self.jog_worker.shutdown(wait=False)
            self.guard.stop()
            self._http.stop()
            for client in list(self._clients):
                client.close()
            loop.stop()

        loop.call_soon_threadsafe(stop)
        self._thread.join(5)
        self._sock.close()

    def __enter__(self) -> ViewerServer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def serve_forever(self, quiet: bool = False) -> None:
        """Block until Ctrl-C (SIGINT) or SIGTERM, then close; no traceback.

        Either signal is how a served viewer ends, so it returns normally: the
        command line's stop handling (:mod:`robokin.stops`) serves while it waits
        and is put back as it was, with no stop left recorded.
        """
        previous = stops.install()
        try:
            while self._thread.is_alive():
                self._thread.join(0.5)
        except KeyboardInterrupt:  # SIGTERM raises Terminated, a KeyboardInterrupt
            if not quiet:
                print("\nviewer stopped", flush=True)
        finally:
            self.close()
            stops.restore(previous)
