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


def test_nominal_phi_is_reused_read_only_and_equal_to_a_fresh_one():
    from robokin.calibration import jacobian
    from robokin.calibration.model import ParamModel
    from robokin.sources import table_from_source

    model = ParamModel(table_from_source("puma560"))
    rng = np.random.default_rng(23)
    sets = [rng.uniform(-1, 1, (20, 6)) for _ in range(3)]
    first = [jacobian.phi_analytic(model, model.gamma0, Q, True)[0] for Q in sets]
    for k in (1, 0, 2, 1):  # hits at every position of the cache
        Phi, _ = jacobian.phi_analytic(model, model.gamma0.copy(), sets[k].copy(), True)
        assert Phi is first[k] and not Phi.flags.writeable
        fresh, _ = jacobian.phi_analytic_uncached(model, model.gamma0, sets[k], True)
        np.testing.assert_array_equal(Phi, fresh)
    moved = model.gamma0 + 1e-3
    assert jacobian.phi_analytic(model, moved, sets[0], True)[0] is not first[0]
    assert jacobian.phi_analytic(model, model.gamma0, sets[0], False)[0] is not first[0]
