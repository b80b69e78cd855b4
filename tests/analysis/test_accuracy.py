"""Accuracy vs repeatability: the DH sensitivity against an independent DH product."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from conftest import reference_frames

import robokin
from robokin.analysis.accuracy import (
    FK_PER_CHUNK,
    TABLES_PER_CHUNK,
    accuracy,
    dh_jacobian,
    perturbed,
    repeatability,
)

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


@pytest.mark.slow
def test_repeatability_monte_carlo_is_numpy_on_the_same_draws():
    """The chunked, merged covariance equals np.cov of the draws regenerated from the seeds."""
    from robokin.parallel import chunk_seeds, chunk_slices
    from robokin.parallel.executor import LocalExecutor

    robot = robokin.load("planar_3r")
    q = np.array([0.3, 0.8, -0.5])
    with LocalExecutor(1) as ex:
        out = repeatability(robot, q, 1e-3, samples=250_001, seed=3, executor=ex)
    slices = chunk_slices(250_001, 1.0, FK_PER_CHUNK)
    assert len(slices) > 1
    Q = np.vstack(
        [
            q + 1e-3 * np.random.default_rng(ss).standard_normal((s.stop - s.start, 3))
            for s, ss in zip(slices, chunk_seeds(3, len(slices)), strict=True)
        ]
    )
    P = np.array([robot.fk(qq)[:3, 3] for qq in Q[:40]])  # FK one by one
    np.testing.assert_allclose(out["points"][:40], P[:40], atol=1e-15)
    P = robot.fk_batch(Q)[:, :3, 3]
    np.testing.assert_allclose(out["cov_mc"], np.cov(P.T), rtol=1e-9, atol=1e-20)
    assert out["mean_offset_mc"] == pytest.approx(
        np.linalg.norm(P.mean(0) - robot.fk(q)[:3, 3]), rel=1e-6
    )
    assert len(out["points"]) == 2000
    np.testing.assert_allclose(out["cov_mc"], out["cov_pred"], rtol=0.05, atol=1e-10)


def test_accuracy_in_chunks_matches_one_loop_over_the_same_draws():
    from robokin.parallel import chunk_seeds, chunk_slices

    table = robokin.load("planar_3r").table
    q = np.array([0.3, 0.5, -0.4])
    out = accuracy(table, q, 1e-3, 1e-3, samples=250, seed=2)
    slices = chunk_slices(250, 1.0, TABLES_PER_CHUNK)
    assert len(slices) == 3
    sig = np.tile([1e-3, 1e-3, 1e-3, 1e-3], 3)
    dG = np.vstack(
        [
            sig * np.random.default_rng(ss).standard_normal((s.stop - s.start, 12))
            for s, ss in zip(slices, chunk_seeds(2, 3), strict=True)
        ]
    )
    p0 = tool_p(table, q)  # the independent DH product of conftest
    off = np.array([tool_p(perturbed(table, dg), q) - p0 for dg in dG])
    np.testing.assert_allclose(out["offsets"], off, atol=1e-12)
    import robokin.analysis.accuracy as acc_module

    with pytest.MonkeyPatch.context() as mp:  # keep fewer rows than one chunk holds
        mp.setattr(acc_module, "KEEP", 120)
        few = accuracy(table, q, 1e-3, 1e-3, samples=250, seed=2)
    np.testing.assert_array_equal(few["offsets"], out["offsets"][:120])
    assert few["rms_mc"] == out["rms_mc"]  # the moments still cover all 250
    assert out["rms_mc"] == pytest.approx(np.sqrt(np.mean(np.sum(off**2, 1))), rel=1e-9)
    lin = dG @ dh_jacobian(table, q).T
    assert out["max_linearisation_error"] == pytest.approx(
        np.max(np.linalg.norm(off - lin, axis=1)), rel=1e-4, abs=1e-12
    )
