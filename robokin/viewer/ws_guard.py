"""What the live viewer accepts from a websocket: size, nesting, rate, bounded replies.

Every message a page sends passes :func:`parse_message` (size and nesting are
checked before ``json.loads`` runs, so no input can make the parser recurse
deeply) and each socket's :class:`RateLimit`. A refused message is never
applied; the client gets an ``{"type": "error", "message": ...}`` whose text
is cut to :data:`~robokin.limits.MAX_ERROR_CHARS` by :func:`short`.
"""

from __future__ import annotations

import json
import math
import re
import time

from robokin.limits import (
    JOG_BURST_S,
    JOG_CPU_SHARE,
    MAX_ERROR_CHARS,
    WS_BURST,
    WS_MAX_MESSAGE_BYTES,
    WS_MAX_NESTING,
    WS_MESSAGES_PER_S,
)

_STRING = re.compile(r'"(?:[^"\\]|\\.)*"', re.DOTALL)


class BadMessage(ValueError):
    """A websocket message that is refused; ``str()`` is the (bounded) reason."""


def short(text: str, limit: int = MAX_ERROR_CHARS) -> str:
    """``text`` cut to ``limit`` characters (an ellipsis marks the cut)."""
    text = str(text)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def safe_id(value):
    """A request's ``id`` to echo: an int within 2**53 or a string cut to 40 characters."""
    if isinstance(value, str):
        return short(value, 40)
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) <= 2**53:
        return value
    return None


def error_reply(reason: str, request_id=None) -> str:
    """The JSON error message sent back for a refused message."""
    return json.dumps({"type": "error", "id": safe_id(request_id), "message": short(reason)})


def parse_message(message) -> dict:
    """One JSON object from a websocket message, or :class:`BadMessage`.

    Refused: binary or larger than WS_MAX_MESSAGE_BYTES, more than
    WS_MAX_NESTING brackets outside strings, not JSON, not an object,
    non-finite numbers (``NaN``, ``Infinity``, ``1e999``) anywhere.
    """
    if not isinstance(message, str):
        raise BadMessage("binary messages are not accepted")
    if len(message) > WS_MAX_MESSAGE_BYTES:
        raise BadMessage(f"message longer than {WS_MAX_MESSAGE_BYTES} characters")
    bare = _STRING.sub('""', message)
    if bare.count("[") + bare.count("{") > WS_MAX_NESTING:
        raise BadMessage(f"message nests more than {WS_MAX_NESTING} arrays or objects")

    def no_constant(name):
        raise BadMessage(f"non-finite number {name}")

    try:
        value = json.loads(message, parse_constant=no_constant)
    except (ValueError, RecursionError) as err:  # BadMessage is a ValueError
        if isinstance(err, BadMessage):
            raise
        raise BadMessage(f"not JSON: {short(err, 80)}") from None
    if not isinstance(value, dict):
        raise BadMessage("not a JSON object")
    if not _finite(value):
        raise BadMessage("non-finite number")
    return value


def _finite(value) -> bool:
    if isinstance(value, float):
        return math.isfinite(value)
    if isinstance(value, dict):
        return all(_finite(v) for v in value.values())
    if isinstance(value, list):
        return all(_finite(v) for v in value)
    return True


class WorkBudget:
    """A share of the server thread's time for costly requests (jogs), all sockets together.

    A request is admitted while the budget is positive; its measured time is
    then charged. The budget refills at ``share`` seconds per second up to
    ``burst`` seconds, so jogs take at most about that share of the thread and
    never more than ``burst`` plus one jog in a row: the page is answered in between.
    """

    def __init__(self, share: float = JOG_CPU_SHARE, burst: float = JOG_BURST_S, clock=None):
        self.share, self.burst = float(share), float(burst)
        self._clock = clock or time.perf_counter
        self._left = self.burst
        self._last = self._clock()

    def admit(self) -> bool:
        """Whether a costly request may run now."""
        now = self._clock()
        self._left = min(self.burst, self._left + (now - self._last) * self.share)
        self._last = now
        return self._left > 0.0

    def charge(self, seconds: float) -> None:
        """Count ``seconds`` of work done.

        The debt is capped at ``burst``: one slow jog (the first one compiles
        the solver) pauses jogs for at most burst / share.
        """
        self._left = max(self._left - seconds, -self.burst)


class RateLimit:
    """A token bucket: WS_BURST messages at once, WS_MESSAGES_PER_S sustained.

    Attributes:
        dropped: Messages refused since the last error reply was due.
    """

    def __init__(self, rate: float = WS_MESSAGES_PER_S, burst: int = WS_BURST, clock=None):
        self.rate, self.burst = float(rate), float(burst)
        self._clock = clock or time.monotonic
        self._tokens = self.burst
        self._last = self._clock()
        self._last_error = -math.inf
        self.dropped = 0

    def allow(self) -> bool:
        """Whether one more message may be handled now."""
        now = self._clock()
        self._tokens = min(self.burst, self._tokens + (now - self._last) * self.rate)
        self._last = now
        if self._tokens >= 1.0:
            self._tokens -= 1.0
            return True
        self.dropped += 1
        return False

    def error_due(self) -> bool:
        """Whether a refused message should be answered now (at most once a second)."""
        now = self._clock()
        if now - self._last_error >= 1.0:
            self._last_error = now
            return True
        return False
