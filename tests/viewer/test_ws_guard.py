"""What the live viewer accepts from a websocket: size, nesting, finiteness, rate, work share."""

import json

import pytest

from robokin.limits import MAX_ERROR_CHARS, WS_MAX_MESSAGE_BYTES, WS_MAX_NESTING
from robokin.viewer.ws_guard import BadMessage, RateLimit, WorkBudget, error_reply, parse_message


class Clock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


def test_messages_that_are_refused_before_or_by_the_parser():
    assert parse_message('{"type": "q", "q": [0.1, 2]}') == {"type": "q", "q": [0.1, 2]}
    assert parse_message('{"frame": "[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[["}')  # inside a string
    for bad, why in [
        ("[" * 5000 + "]" * 5000, "nests"),
        ('{"a": ' + "{" * (WS_MAX_NESTING + 1) + "}" * (WS_MAX_NESTING + 1) + "}", "nests"),
        (" " * (WS_MAX_MESSAGE_BYTES + 1), "longer"),
        (b"{}", "binary"),
        ("{", "not JSON"),
        ("[1]", "object"),
        ('{"q": [NaN]}', "non-finite"),
        ('{"q": [-Infinity]}', "non-finite"),
        ('{"q": [1e999]}', "non-finite"),
    ]:
        with pytest.raises(BadMessage, match=why):
            parse_message(bad)


def test_error_replies_are_short():
    reply = json.loads(error_reply("x" * 5_000_000, request_id="y" * 1000))
    assert len(reply["message"]) == MAX_ERROR_CHARS and len(reply["id"]) == 40
    assert json.loads(error_reply("e", request_id=[1]))["id"] is None


def test_rate_limit_allows_a_burst_then_the_rate():
    clock = Clock()
    rate = RateLimit(rate=10, burst=5, clock=clock)
    assert sum(rate.allow() for _ in range(100)) == 5
    clock.t += 1.0
    assert sum(rate.allow() for _ in range(100)) == 5  # refilled to the burst, not 10
    clock.t += 0.35
    assert sum(rate.allow() for _ in range(100)) == 3
    assert rate.error_due() and not rate.error_due()
    clock.t += 1.0
    assert rate.error_due()


def test_work_budget_bounds_the_share_and_the_debt():
    clock = Clock()
    budget = WorkBudget(share=0.5, burst=0.05, clock=clock)
    assert budget.admit()
    budget.charge(3.0)  # one slow (compiling) jog
    assert not budget.admit()
    clock.t += 0.09
    assert not budget.admit()
    clock.t += 0.02  # the debt is capped at one burst: 0.05 s / 0.5 refills it
    assert budget.admit()
