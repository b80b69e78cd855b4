"""Accuracy vs repeatability: the DH sensitivity against an independent DH product."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from conftest import reference_frames

import robokin
from robokin.analysis.accuracy import accuracy, dh_jacobian, perturbed

KINDS = ("a", "alpha", "d", "theta")


def tool_p(table, q):
    return reference_frames(table, q)["tool0"][:3, 3]


def shifted(table, row, kind, h):
    rows = list(table.rows)
    rows[row] = replace(rows[row], **{kind: getattr(rows[row], kind) + h})
    return replace(table, rows=tuple(rows))


@pytest.mark.parametrize("name", ["planar_3r", "planar_3r_mdh", "stanford"])
def test_dh_jacobian_matches_finite_differences_of_an_independent_product(name):
    table = robokin.load(name).table
    rng = np.random.default_rng(9)
    robot = robokin.load(name)
    q = rng.uniform(robot.lower, robot.upper)
    Phi = dh_jacobian(table, q)
    h = 1e-6
    for i in range(table.n_rows):
        for k, kind in enumerate(KINDS):
            fd = (
                tool_p(shifted(table, i, kind, h), q) - tool_p(shifted(table, i, kind, -h), q)
            ) / (2 * h)
            np.testing.assert_allclose(Phi[:, 4 * i + k], fd, atol=1e-8)
    dg = 1e-3 * rng.standard_normal(4 * table.n_rows)
    moved = perturbed(table, dg)
    for i, row in enumerate(moved.rows):
        for k, kind in enumerate(KINDS):
            assert getattr(row, kind) == pytest.approx(getattr(table.rows[i], kind) + dg[4 * i + k])


def test_accuracy_first_order_agrees_with_monte_carlo():
    table = robokin.load("planar_3r").table
    out = accuracy(table, [0.3, 0.5, -0.4], 1e-4, 1e-4, samples=400, seed=1)
    assert out["max_linearisation_error"] < 1e-6
    assert out["rms_mc"] == pytest.approx(out["rms_pred"], rel=0.15)
