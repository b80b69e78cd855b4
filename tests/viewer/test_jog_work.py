"""The jog's work per request is bounded, and its joints come from robokin.ik."""

from __future__ import annotations

import time

import numpy as np
import pytest

import robokin
from robokin.errors import ChoiceError
from robokin.viewer import jog as jog_module
from robokin.viewer.jog import MAX_SUBSTEPS, SUBSTEP_LENGTH, jog


def test_a_huge_step_is_refused_at_once():
    robot = robokin.load("puma560")
    q = np.array([0.1, -0.5, 0.4, 0.2, 0.3, 0.1])
    start = time.perf_counter()
    q_new, message = jog(robot, q, "x", 1e9)
    assert time.perf_counter() - start < 1.0
    assert message and "refused" in message
    np.testing.assert_array_equal(q_new, q)
    with pytest.raises(ChoiceError, match="finite"):
        jog(robot, q, "x", float("nan"))


def test_each_substep_is_one_ik_call(monkeypatch):
    robot = robokin.load("puma560")
    q = np.array([0.1, -0.5, 0.4, 0.2, 0.3, 0.1])
    calls = []
    real = jog_module.ik

    def counting(*args, **kwargs):
        calls.append(kwargs["max_iterations"])
        return real(*args, **kwargs)

    monkeypatch.setattr(jog_module, "ik", counting)
    step = 0.5 * MAX_SUBSTEPS * SUBSTEP_LENGTH
    q_new, message = jog(robot, q, "z", step)
    assert message is None, message
    assert len(calls) == int(np.ceil(step / SUBSTEP_LENGTH))
    assert set(calls) == {jog_module.MAX_ITERATIONS}
    T = robot.fk(q)
    T[2, 3] += step
    np.testing.assert_allclose(robot.fk(q_new), T, atol=1e-9)
