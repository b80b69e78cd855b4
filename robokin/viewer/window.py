"""A meshcat "window" that records the scene in-process (no zmq, no subprocess).

meshcat's :class:`meshcat.Visualizer` talks to a window object through
``send(command)`` and ``get_scene()``. :class:`SceneWindow` keeps the scene tree
itself (with the same replace/cache rules as meshcat's zmq bridge), forwards
every command to listeners (the live web server) and renders the whole tree as
a standalone HTML page that works from ``file://``.
"""

from __future__ import annotations

import base64
import html
import threading
from collections.abc import Callable
from pathlib import Path

from robokin.viewer._deps import require_meshcat


class _Node(dict):
    """One scene-tree node: object, properties, transform, animation (packed bytes)."""

    def __init__(self):
        super().__init__()
        self.object: bytes | None = None
        self.properties: list[bytes] = []
        self.transform: bytes | None = None
        self.animation: bytes | None = None

    def find(self, path: list[str]) -> _Node:
        node = self
        for name in path:
            node = node.setdefault(name, _Node())
        return node

    def walk(self):
        yield self
        for child in self.values():
            yield from child.walk()

    def messages(self):
        """Packed commands that rebuild this subtree, in replay order."""
        for node in self.walk():
            if node.object is not None:
                yield node.object
            yield from node.properties
            if node.transform is not None:
                yield node.transform
            if node.animation is not None:
                yield node.animation


class SceneWindow:
    """In-process stand-in for meshcat's ``ViewerWindow``.

    Attributes:
        web_url: URL of the live server once one is attached, else None.
    """

    def __init__(self):
        require_meshcat()
        self.tree = _Node()
        self.web_url: str | None = None
        self._lock = threading.Lock()
        self._listeners: list[Callable[[bytes, str | None], None]] = []
        self.version = 0  # counts recorded commands (a page cache's key)

    def send(self, command) -> None:
        """Record one meshcat command (``SetObject``, ``SetTransform``, ...)."""
        import umsgpack

        data = command.lower()
        packed = umsgpack.packb(data)
        kind = data["type"]
        path = [p for p in data.get("path", "").split("/") if p]
        with self._lock:
            self.version += 1
            node = self.tree.find(path)
            if kind == "set_object":
                node.object = packed
                node.properties = []
            elif kind == "set_transform":
                node.transform = packed
            elif kind == "set_property":
                node.properties.append(packed)
            elif kind == "set_animation":
                node.animation = packed
            elif kind == "delete":
                if path:
                    self.tree.find(path[:-1]).pop(path[-1], None)
                else:
                    self.tree = _Node()
            listeners = list(self._listeners)
        key = "/".join(path) if kind == "set_transform" else None  # a newer one replaces it
        for listener in listeners:
            listener(packed, key)

    def messages(self) -> list[bytes]:
        """Every packed command needed to rebuild the current scene."""
        with self._lock:
            return list(self.tree.messages())

    def add_listener(self, listener: Callable[[bytes, str | None], None]) -> None:
        """Call ``listener(packed_command, key)`` for every future command.

        ``key`` is the node path of a ``set_transform`` (a later command with
        the same key makes this one moot), else None.
        """
        with self._lock:
            self._listeners.append(listener)

    def remove_listener(self, listener: Callable[[bytes, str | None], None]) -> None:
        """Stop calling ``listener``."""
        with self._lock:
            if listener in self._listeners:
                self._listeners.remove(listener)

    def get_scene(self, title: str = "robokin viewer", caption: str = "") -> str:
        """The scene as one self-contained HTML page (viewer JavaScript inlined)."""
        return page_from_messages(self.messages(), title=title, caption=caption)

    def open(self):
        """Part of the meshcat window API; does nothing (the CLI prints the URL)."""
        return self

    def wait(self) -> str:
        """Part of the meshcat window API; there is nothing to wait for in-process."""
        return "ok"


def viewer_js() -> str:
    """The bundled meshcat viewer JavaScript (ships in the meshcat wheel)."""
    meshcat = require_meshcat()
    return (Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js").read_text(
        encoding="utf-8"
    )


PAGE = """<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>{title}</title>
<style>
body {{ margin: 0; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
#robokin-caption {{ position: absolute; left: 12px; bottom: 12px; max-width: calc(100% - 24px);
  font: 600 17px/1.35 system-ui, -apple-system, "Segoe UI", sans-serif; color: #1d2330;
  background: rgba(255,255,255,0.78); padding: 5px 10px; border-radius: 5px;
  box-shadow: 0 1px 3px rgba(0,0,0,0.15); pointer-events: none; }}
</style></head>
<body>
<div id="meshcat-pane"></div>
{caption}
<script>{js}</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
var robokin_commands = [
{commands}
];
robokin_commands.forEach(function (b64) {{
  var raw = atob(b64);
  var bytes = new Uint8Array(raw.length);
  for (var i = 0; i < raw.length; i++) {{ bytes[i] = raw.charCodeAt(i); }}
  viewer.handle_command_bytearray(bytes);
}});
{extra_js}
{connect}
</script>
</body>
</html>
"""


def page_from_messages(
    messages: list[bytes],
    title: str = "robokin viewer",
    caption: str = "",
    extra_js: str = "",
    live: bool = False,
    ws_path: str = "/",
) -> str:
    """A page that replays packed meshcat commands synchronously, in order.

    Args:
        messages: Packed meshcat commands.
        title: Page title.
        caption: One line shown at the bottom left (clear of the controls).
        extra_js: JavaScript run after the replay (``viewer`` is defined).
        live: Also connect to the serving host's websocket for later updates.
        ws_path: The websocket path on the serving host.
    """
    commands = ",\n".join(f'"{base64.b64encode(m).decode("ascii")}"' for m in messages)
    cap = f'<div id="robokin-caption">{html.escape(caption)}</div>' if caption else ""
    return PAGE.format(
        title=html.escape(title),
        caption=cap,
        js=viewer_js(),
        commands=commands,
        extra_js=extra_js,
        connect=(f'viewer.connect("ws://" + location.host + "{ws_path}");' if live else ""),
    )
