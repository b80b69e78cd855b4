"""Running moments of vector samples, merged chunk by chunk (no raw samples kept).

A Monte-Carlo job returns one :class:`Moments` per chunk and folds them in
task order with :meth:`Moments.merge` (Chan, Golub and LeVeque's pairwise
update), so the mean and covariance of millions of samples are assembled
without holding the samples, and are the same on every engine.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Moments:
    """Count, mean (d,), scatter matrix M2 (d, d) = sum (x - mean)(x - mean)^T, sum |x|^2, max |x|.

    Attributes:
        n: Number of samples.
        mean: (d,) their mean.
        m2: (d, d) the scatter matrix about the mean.
        sq: Sum of the squared norms |x|^2.
        max_norm: Largest norm |x|.
    """

    n: int
    mean: np.ndarray
    m2: np.ndarray
    sq: float = 0.0
    max_norm: float = 0.0

    @classmethod
    def empty(cls, d: int) -> Moments:
        """No samples of dimension d."""
        return cls(0, np.zeros(d), np.zeros((d, d)))

    @classmethod
    def of(cls, X: np.ndarray) -> Moments:
        """The moments of the samples X (n, d)."""
        X = np.asarray(X, float)
        if len(X) == 0:
            return cls.empty(X.shape[1])
        mean = X.mean(axis=0)
        D = X - mean
        norms = np.linalg.norm(X, axis=1)
        return cls(len(X), mean, D.T @ D, float(norms @ norms), float(norms.max()))

    def merge(self, other: Moments) -> Moments:
        """The moments of both sample sets (this one first)."""
        if other.n == 0:
            return self
        if self.n == 0:
            return other
        n = self.n + other.n
        delta = other.mean - self.mean
        mean = self.mean + delta * (other.n / n)
        m2 = self.m2 + other.m2 + np.outer(delta, delta) * (self.n * other.n / n)
        return Moments(n, mean, m2, self.sq + other.sq, max(self.max_norm, other.max_norm))

    @property
    def cov(self) -> np.ndarray:
        """(d, d) sample covariance (divisor n - 1, as ``numpy.cov``)."""
        return self.m2 / max(self.n - 1, 1)

    @property
    def rms(self) -> float:
        """sqrt(mean |x|^2) (about zero, not the mean)."""
        return float(np.sqrt(self.sq / self.n)) if self.n else 0.0


__all__ = ["Moments"]
