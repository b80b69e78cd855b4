"""The live viewer's teach endpoint: a websocket for jog requests and the shared q.

The page's teach panel (:mod:`robokin.viewer.teach`) moves the arm itself; the
``/teach`` websocket adds what needs Python, in JSON messages (SI units):

- page -> server ``{"type": "jog", "id", "q", "axis", "step", "frame"}``; the
  answer ``{"type": "jog", "id", "q", "message"}`` has the new joints (``null``
  if the jog stopped) and why it stopped (or ``null``);
- page -> server ``{"type": "q", "q"}`` when its sliders move: the arm's ``q``
  on the Python side follows (``arm.q``), and the other open pages too;
- server -> pages ``{"type": "q", "q"}`` when Python shows a configuration
  (``arm.display(q)``) or a jog moved the arm.
"""

from __future__ import annotations

import json

import numpy as np

from robokin.errors import RobokinError

TEACH_WS = "/teach"


def answer(arm, request: dict) -> dict:
    """The reply to one jog request for ``arm`` (never raises for bad requests)."""
    from robokin.viewer.jog import jog

    reply = {"type": "jog", "id": request.get("id"), "q": None, "message": None}
    try:
        q = np.asarray(request["q"], dtype=float)
        q_new, message = jog(
            arm.robot, q, str(request["axis"]), float(request["step"]), str(request["frame"])
        )
    except (KeyError, TypeError, ValueError, RobokinError) as err:
        reply["message"] = f"bad jog request: {err}"
        return reply
    reply["message"] = message
    if message is None:
        reply["q"] = [float(v) for v in q_new]
        arm.q = np.asarray(q_new, dtype=float)
    return reply


def taught_q(arm, request: dict) -> np.ndarray | None:
    """The q a page reports (checked: nq finite values inside the limits), or None."""
    try:
        q = np.asarray(request["q"], dtype=float).reshape(-1)
    except (KeyError, TypeError, ValueError):
        return None
    lower, upper = arm.robot.lower, arm.robot.upper
    if q.shape != (arm.nq,) or not np.all(np.isfinite(q)):
        return None
    if np.any(q < lower - 1e-9) or np.any(q > upper + 1e-9):
        return None
    return q


def teach_routes(server) -> list:
    """Tornado routes of the teach endpoint for a :class:`~robokin.viewer.server.ViewerServer`."""
    import tornado.websocket

    from robokin.viewer.server import host_allowed, origin_allowed

    clients: set = set()

    def send_q(q, skip=None) -> None:  # on the server's loop
        text = json.dumps({"type": "q", "q": [float(v) for v in q]})
        for client in list(clients):
            if client is skip:
                continue
            try:
                client.write_message(text)
            except Exception:  # a closing client
                clients.discard(client)

    def on_display(arm, q) -> None:  # any thread (Python's arm.display)
        loop = server._loop
        if loop is None or loop.is_closed():  # the server is gone
            if on_display in server.scene.q_listeners:
                server.scene.q_listeners.remove(on_display)
            return
        loop.call_soon_threadsafe(send_q, np.array(q, dtype=float))

    server.scene.q_listeners.append(on_display)

    class TeachSocket(tornado.websocket.WebSocketHandler):
        def prepare(self):  # only this host's own pages (no DNS rebinding)
            if not host_allowed(self.request.host, server.port):
                self.set_status(403)
                self.finish()

        def check_origin(self, origin):
            return origin_allowed(origin, server.port)

        def open(self):
            clients.add(self)

        def on_close(self):
            clients.discard(self)

        def on_message(self, message):
            try:
                request = json.loads(message)
            except (TypeError, ValueError):
                return
            arms = server.scene.arms
            if not isinstance(request, dict) or len(arms) != 1:
                return
            arm = arms[0]
            if request.get("type") == "jog":
                reply = answer(arm, request)
                self.write_message(json.dumps(reply))
                if reply["q"] is not None:
                    send_q(reply["q"], skip=self)
            elif request.get("type") == "q":
                q = taught_q(arm, request)
                if q is not None:
                    arm.q = q
                    send_q(q, skip=self)

    return [(TEACH_WS, TeachSocket)]
