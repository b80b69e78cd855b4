"""The live viewer's teach endpoint: a websocket for jog requests and the shared q.

The page's teach panel (:mod:`robokin.viewer.teach`) moves the arm itself; the
``/teach`` websocket adds what needs Python, in JSON messages (SI units):

- page -> server ``{"type": "jog", "id", "q", "axis", "step", "frame"}``; the
  answer ``{"type": "jog", "id", "q", "message"}`` has the new joints (``null``
  if the jog stopped) and why it stopped (or ``null``);
- page -> server ``{"type": "q", "q"}`` when its sliders move: the arm's ``q``
  on the Python side follows (``arm.q``), and the other open pages too;
- server -> pages ``{"type": "q", "q"}`` when Python shows a configuration
  (``arm.display(q)``) or a jog moved the arm;
- server -> page ``{"type": "error", "id", "message"}`` for a refused message
  (too big, too deeply nested, not JSON, non-finite numbers, a bad ``q``, over
  the rate limit: see :mod:`robokin.viewer.ws_guard`); it is never applied.
"""

from __future__ import annotations

import asyncio
import json
import math
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from robokin.errors import RobokinError
from robokin.limits import MAX_JOG_STEP_M, MAX_JOG_STEP_RAD
from robokin.viewer.outbox import Outbox
from robokin.viewer.ws_guard import (
    BadMessage,
    RateLimit,
    WorkBudget,
    error_reply,
    parse_message,
    safe_id,
    short,
)

TEACH_WS = "/teach"


def _number(value, name: str) -> float:
    """A finite JSON number (not a bool) as a float, or ValueError."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(f"{name} must be a number")
    if isinstance(value, int) and abs(value) > 2**53:
        raise ValueError(f"{name} is out of range")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite")
    return value


def jog_step(request: dict) -> tuple[str, float, str]:
    """The checked (axis, step, frame) of a jog request, or ValueError.

    ``step`` is bounded by MAX_JOG_STEP_M [m] (x, y, z) or MAX_JOG_STEP_RAD
    [rad] (rx, ry, rz), which bounds a request's work to 25 substeps.
    """
    from robokin.viewer.jog import AXES, FRAMES

    axis, frame = request.get("axis"), request.get("frame", "base")
    if axis not in AXES:
        raise ValueError(f"axis must be one of {', '.join(AXES)}")
    if frame not in FRAMES:
        raise ValueError(f"frame must be one of {', '.join(FRAMES)}")
    step = _number(request.get("step"), "step")
    bound, unit = (MAX_JOG_STEP_M, "m") if len(axis) == 1 else (MAX_JOG_STEP_RAD, "rad")
    if abs(step) > bound:
        raise ValueError(f"|step| must be at most {bound} {unit} for axis {axis}")
    return axis, step, frame


def request_q(arm, request: dict) -> np.ndarray:
    """The request's ``q``: a list of nq finite numbers inside the limits, or ValueError."""
    values = request.get("q")
    if not isinstance(values, list) or len(values) != arm.nq:
        raise ValueError(f"q must be a list of {arm.nq} joint values")
    q = np.array([_number(v, "q") for v in values], dtype=float)
    lower, upper = arm.robot.lower, arm.robot.upper
    outside = np.flatnonzero((q < lower - 1e-9) | (q > upper + 1e-9))
    if outside.size:
        raise ValueError(f"q[{outside[0]}] = {q[outside[0]]:.6g} is outside its joint limits")
    return q


def answer(arm, request: dict) -> dict:
    """The reply to one jog request for ``arm`` (never raises for bad requests).

    A bad request (unknown axis or frame, a step that is not a finite number
    within the bound, a q of the wrong length, not finite or outside the
    limits) is answered with ``q: null`` and a message of at most
    MAX_ERROR_CHARS characters; nothing moves.
    """
    reply = jog_reply(arm, request)
    if reply["q"] is not None:
        arm.q = np.asarray(reply["q"], dtype=float)
    return reply


def jog_reply(arm, request: dict) -> dict:
    """:func:`answer` without moving ``arm`` (safe in a worker thread)."""
    from robokin.viewer.jog import jog

    reply = {"type": "jog", "id": safe_id(request.get("id")), "q": None, "message": None}
    try:
        axis, step, frame = jog_step(request)
        q = request_q(arm, request)
        q_new, message = jog(arm.robot, q, axis, step, frame)
    except (KeyError, TypeError, ValueError, OverflowError, RobokinError) as err:
        reply["message"] = short(f"bad jog request: {err}")
        return reply
    reply["message"] = None if message is None else short(message)
    if message is None:
        reply["q"] = [float(v) for v in q_new]
    return reply


def taught_q(arm, request: dict) -> np.ndarray | None:
    """The q a page reports (checked: nq finite values inside the limits), or None."""
    try:
        return request_q(arm, request)
    except ValueError:
        return None


def teach_routes(server) -> list:
    """Tornado routes of the teach endpoint for a :class:`~robokin.viewer.server.ViewerServer`."""
    import tornado.websocket

    from robokin.viewer.server import host_allowed, origin_allowed

    clients: dict = {}  # teach websocket -> its Outbox
    budget = WorkBudget()  # jogs of all sockets share part of the server's time
    worker = ThreadPoolExecutor(1, thread_name_prefix="robokin-jog")  # one jog at a time
    server.jog_worker = worker  # shut down by server.close()

    def send_q(q, skip=None) -> None:  # on the server's loop
        text = json.dumps({"type": "q", "q": [float(v) for v in q]})
        for client, outbox in list(clients.items()):
            if client is not skip:
                outbox.send(text, key="q")  # a busy client gets only the latest q
                if outbox.closed:
                    clients.pop(client, None)

    latest: list = []  # the q Python showed last, not yet sent (at most one waits)
    lock = threading.Lock()

    def send_latest() -> None:  # on the server's loop
        with lock:
            q = latest.pop() if latest else None
        if q is not None:
            send_q(q)

    def on_display(arm, q) -> None:  # any thread (Python's arm.display)
        loop = server.loop
        if loop is None or loop.is_closed():  # the server is gone
            if on_display in server.scene.q_listeners:
                server.scene.q_listeners.remove(on_display)
            return
        with lock:
            first = not latest
            latest[:] = [np.array(q, dtype=float)]
        if first:
            loop.call_soon_threadsafe(send_latest)

    server.scene.q_listeners.append(on_display)

    class TeachSocket(tornado.websocket.WebSocketHandler):
        def prepare(self):  # only this host's own pages (no DNS rebinding)
            if not host_allowed(self.request.host, server.port):
                self.set_status(403)
                self.finish()

        def check_origin(self, origin):
            return origin_allowed(origin, server.port)

        def open(self):
            self.rate = RateLimit()
            if server.admit_websocket(self):
                clients[self] = Outbox(self)

        def on_close(self):
            clients.pop(self, None)

        def refuse(self, reason: str, request_id=None) -> None:
            outbox = clients.get(self)
            if outbox is not None:
                outbox.send(error_reply(reason, request_id))

        async def on_message(self, message):
            # tornado reads this socket's next message only after this returns:
            # handle one (a jog in the worker thread, so the loop keeps serving
            # the page meanwhile), then let the loop serve everything else once
            jog_request = self.handle(message)
            if jog_request is not None:
                await self.jog(*jog_request)
            await asyncio.sleep(0)

        async def jog(self, arm, request) -> None:
            start = time.perf_counter()
            loop = asyncio.get_running_loop()
            reply = await loop.run_in_executor(worker, jog_reply, arm, request)
            budget.charge(time.perf_counter() - start)
            if reply["q"] is not None:
                arm.q = np.asarray(reply["q"], dtype=float)
                send_q(reply["q"], skip=self)
            if self in clients:
                clients[self].send(json.dumps(reply))

        def handle(self, message):
            """Answer one message; a jog request to run is returned as (arm, request)."""
            if self not in clients:
                return None
            if not self.rate.allow():
                if self.rate.error_due():
                    self.refuse(f"rate limit: {self.rate.dropped} messages dropped")
                    self.rate.dropped = 0
                return None
            try:
                request = parse_message(message)
            except BadMessage as err:
                self.refuse(str(err))
                return None
            arms = server.scene.arms
            if len(arms) != 1:
                self.refuse("this page has no single arm to teach")
                return None
            arm = arms[0]
            kind = request.get("type")
            if kind == "jog":
                if not budget.admit():
                    self.refuse("busy: too many jog requests, try again", request.get("id"))
                    return None
                return arm, request
            elif kind == "q":
                try:
                    q = request_q(arm, request)
                except ValueError as err:
                    self.refuse(f"bad q message: {err}")
                    return None
                arm.q = q
                send_q(q, skip=self)
            else:
                self.refuse("type must be jog or q")
            return None

    return [(TEACH_WS, TeachSocket)]
