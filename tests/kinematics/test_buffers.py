"""Pooled output memory of the batch engines (robokin.kinematics.buffers)."""

from __future__ import annotations

import numpy as np
import pytest

import robokin
from robokin.kinematics import buffers


@pytest.fixture(autouse=True)
def empty_pool():
    buffers.clear()
    yield
    buffers.clear()


def test_memory_comes_back_only_when_every_view_is_gone():
    a = buffers.empty((300_000, 4, 4))
    assert a.shape == (300_000, 4, 4) and a.dtype == np.float64 and a.flags.c_contiguous
    address = a.ctypes.data
    view = a[5:9]
    del a
    assert buffers.pooled_bytes() == 0  # the view still holds the memory
    view[:] = 7.0
    del view
    assert buffers.pooled_bytes() == 300_000 * 128
    b = buffers.empty((290_000, 4, 4))  # a slightly smaller request takes the block
    assert b.ctypes.data == address and buffers.pooled_bytes() == 0
    c = buffers.empty((290_000, 4, 4))  # while b is alive, c gets other memory
    assert c.ctypes.data != address
    c[:] = 1.0
    b[:] = 2.0
    assert np.all(c == 1.0) and np.all(b == 2.0)


def test_pool_is_bounded_and_small_arrays_are_plain():
    small = buffers.empty((10, 4, 4))
    assert small.base is None
    arrays = [buffers.empty((100_000, 4, 4)) for _ in range(buffers.MAX_POOLED + 2)]
    del arrays
    assert buffers.pooled_bytes() == buffers.MAX_POOLED * 100_000 * 128
    buffers.empty((20_000_000 // 128, 4, 4))  # no pooled block fits: fresh; dropped, no room
    assert buffers.pooled_bytes() == buffers.MAX_POOLED * 100_000 * 128
    buffers.clear()
    assert buffers.pooled_bytes() == 0


def test_fk_batch_outputs_stay_correct_across_reuse():
    robot = robokin.load("anthropomorphic_6r")
    rng = np.random.default_rng(8)
    Q1 = rng.uniform(robot.lower, robot.upper, (70_000, 6))
    Q2 = rng.uniform(robot.lower, robot.upper, (70_000, 6))
    first = robot.fk_batch(Q1)
    kept = first.copy()
    del first  # its memory goes to the pool ...
    second = robot.fk_batch(Q2)  # ... and is filled anew here
    third = robot.fk_batch(Q1)  # while second is alive: other memory
    assert second.ctypes.data != third.ctypes.data
    np.testing.assert_array_equal(third, kept)
    sample = rng.choice(len(Q2), 200, replace=False)
    ref = robot.fk_batch(Q2[sample], engine="pinocchio")
    np.testing.assert_allclose(second[sample], ref, atol=1e-12, rtol=0)
