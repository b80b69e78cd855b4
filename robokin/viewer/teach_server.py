"""The live viewer's teach endpoint: a websocket that answers Cartesian jog requests.

The page's teach panel (:mod:`robokin.viewer.teach`) moves the arm itself; only
the jog needs Python (inverse kinematics): the page sends
``{"type": "jog", "id", "q", "axis", "step", "frame"}`` (SI) to ``/teach`` and
gets ``{"type": "jog", "id", "q", "message"}`` back, ``q`` the new joints
(``null`` if the jog stopped) and ``message`` why it stopped (or ``null``).
The arm's ``q`` on the Python side follows (``arm.q``).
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


def teach_routes(server) -> list:
    """Tornado routes of the teach endpoint for a :class:`~robokin.viewer.server.ViewerServer`."""
    import tornado.websocket

    allowed = {f"127.0.0.1:{server.port}", f"localhost:{server.port}"}

    class TeachSocket(tornado.websocket.WebSocketHandler):
        def prepare(self):  # only this host's own pages (no DNS rebinding)
            if self.request.host not in allowed:
                self.set_status(403)
                self.finish()

        def check_origin(self, origin):
            return origin in {f"http://{h}" for h in allowed}

        def on_message(self, message):
            try:
                request = json.loads(message)
            except (TypeError, ValueError):
                return
            if not isinstance(request, dict) or request.get("type") != "jog":
                return
            arms = server.scene.arms
            if len(arms) != 1:
                return
            self.write_message(json.dumps(answer(arms[0], request)))

    return [(TEACH_WS, TeachSocket)]
