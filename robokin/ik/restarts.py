"""Restart seeds: uniform random q inside the limits, reproducible per target.

Draw ``a`` (1, 2, ...) of a target under ``seed`` gives joint j from a
counter-based generator (splitmix64 of a key mixing seed, the target's own
key, a and j); the solvers' restart ``a`` scores draws (a - 1) CANDIDATES + 1
... a CANDIDATES and starts from the nearest (:mod:`robokin.ik.lm`). The
target's key is a hash of its 12 pose numbers (:func:`target_keys`), so a
target gets the same restarts whatever the batch around it (``ik(T)`` equals
row k of ``ik_batch`` for the same T and seed) and whichever engine solves it
(the numba kernel has the same function, compiled). A joint without finite
limits (continuous) draws in [-pi, pi].
"""

from __future__ import annotations

import numpy as np

_M = 0xFFFFFFFFFFFFFFFF
GOLDEN = 0x9E3779B97F4A7C15
K_INDEX = 0xD1B54A32D192ED03
K_ATTEMPT = 0xABC98388FB8FAC03
K_JOINT = 0x8CB92BA72F3D8DD7


def _mix(z: np.ndarray) -> np.ndarray:
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


def target_keys(Ts: np.ndarray) -> np.ndarray:
    """(N,) uint64 keys: a splitmix64 hash of the 12 numbers of each target's top rows."""
    bits = np.ascontiguousarray(Ts[:, :3, :], dtype=np.float64).reshape(len(Ts), 12)
    with np.errstate(over="ignore"):
        words = _mix(bits.view(np.uint64) + np.arange(1, 13, dtype=np.uint64) * np.uint64(GOLDEN))
        return _mix(np.bitwise_xor.reduce(words * np.uint64(K_JOINT), axis=1))


def uniform(seed: int, index: np.ndarray, attempt: np.ndarray, n: int) -> np.ndarray:
    """(len(index), n) numbers in [0, 1) for target keys ``index`` at restarts ``attempt``."""
    base = np.uint64((int(seed) * GOLDEN) & _M)
    with np.errstate(over="ignore"):
        key = (
            base
            + np.asarray(index, dtype=np.uint64)[:, None] * np.uint64(K_INDEX)
            + np.asarray(attempt, dtype=np.uint64)[:, None] * np.uint64(K_ATTEMPT)
            + np.arange(n, dtype=np.uint64)[None, :] * np.uint64(K_JOINT)
        )
        z = _mix(key)
    return (z >> np.uint64(11)).astype(np.float64) * (1.0 / 9007199254740992.0)


def sampling_box(lower: np.ndarray, upper: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) of the restart draws: the limits, [-pi, pi] where infinite."""
    lo = np.where(np.isfinite(lower), lower, -np.pi)
    hi = np.where(np.isfinite(upper), upper, np.pi)
    return lo, hi


def restart_q(seed, index, attempt, lower, upper) -> np.ndarray:
    """(len(index), nq) restart configurations inside the limits."""
    lo, hi = sampling_box(lower, upper)
    return lo + uniform(seed, index, attempt, len(lo)) * (hi - lo)
