"""Running moments merged chunk by chunk against numpy on the whole sample."""

import numpy as np

from robokin.parallel.moments import Moments


def test_merged_chunks_equal_numpy_on_the_concatenation():
    rng = np.random.default_rng(4)
    X = 1.0 + 1e-4 * rng.standard_normal((10_001, 3)) @ rng.standard_normal((3, 3))
    cuts = [0, 1, 7, 2000, 2001, 9000, len(X)]
    m = Moments.empty(3)
    for a, b in zip(cuts[:-1], cuts[1:], strict=True):
        m = m.merge(Moments.of(X[a:b]))
    m = m.merge(Moments.of(X[:0]))  # an empty chunk changes nothing
    assert m.n == len(X)
    np.testing.assert_allclose(m.mean, X.mean(axis=0), rtol=1e-14, atol=0)
    np.testing.assert_allclose(m.cov, np.cov(X.T), rtol=1e-9, atol=0)
    norms = np.linalg.norm(X, axis=1)
    assert abs(m.rms / np.sqrt(np.mean(norms**2)) - 1) < 1e-14
    assert m.max_norm == norms.max()
    assert Moments.empty(3).rms == 0.0
