"""The small factor the identifiability tests and the solver work on instead of the tall Phi."""

from __future__ import annotations

import numpy as np
import pytest

from robokin.calibration.identifiability import compact, r_factor, select_identifiable


@pytest.mark.parametrize("rows", [40, 900, 5000])  # one QR, and blocks of rows (TSQR)
def test_r_factor_and_compact_keep_every_gram_product(rows):
    rng = np.random.default_rng(21)
    A = rng.normal(size=(rows, 12)) * np.logspace(-3, 3, 12)
    r = rng.normal(size=rows)
    R = r_factor(A)
    assert R.shape == (12, 12) and np.allclose(np.tril(R, -1), 0.0)
    np.testing.assert_allclose(R.T @ R, A.T @ A, rtol=1e-10, atol=1e-9)
    S, c = compact(A, r)
    x = rng.normal(size=12)
    assert np.linalg.norm(S @ x - c) == pytest.approx(np.linalg.norm(A @ x - r), rel=1e-10)
    np.testing.assert_allclose(S.T @ c, A.T @ r, rtol=1e-9, atol=1e-9)


def test_selection_on_the_compact_factor_equals_the_selection_on_the_tall_matrix():
    rng = np.random.default_rng(22)
    m, P = 3000, 10
    A = rng.normal(size=(m, P))
    A[:, 4] = A[:, 1] - 2 * A[:, 2] + 1e-12 * rng.normal(size=m)  # dependent
    A[:, 7] = 0.0  # no effect
    A[:, 9] = A[:, 3] + 0.02 * rng.normal(size=m)  # nearly dependent: noise-held below
    r = A[:, :4] @ [1e-3, -2e-3, 0.0, 5e-4] + rng.normal(size=m)
    prior = np.full(P, 1e-3)
    cand = np.ones(P, bool)
    tall = select_identifiable(A, cand, m // 3, prior=prior, r_w=r)
    S, c = compact(A, r)
    small = select_identifiable(S, cand, m // 3, prior=prior, r_w=c, rows=m)
    assert tall.kept.tolist() == small.kept.tolist()
    assert tall.reasons == small.reasons and tall.reasons[7] == "no effect"
    assert tall.reasons[4] == "dependent"
    np.testing.assert_allclose(tall.singular_values, small.singular_values, rtol=1e-9)
