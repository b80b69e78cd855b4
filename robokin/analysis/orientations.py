"""Deterministic, well-spread sets of tool orientations (unit quaternions x, y, z, w).

- Space: the super-Fibonacci spiral (Alexa, CVPR 2022), K quaternions spread
  almost uniformly over SO(3) with no clustering, turned as a whole by a
  seeded random rotation (seed None or 0 keeps the spiral as it is).
- Plane: K rotations about the plane's normal by phi_k = 2 pi (k + u) / K
  (u = 0 for seed 0, else a seeded offset in [0, 1)), applied to the tool
  orientation R0 of the arm, so every orientation is one the planar arm can
  take.
"""

from __future__ import annotations

import numpy as np

from robokin.spatial import R_from_quaternion, quaternion_from_R

PHI = np.sqrt(2.0)
PSI = 1.533751168755204288118041


def super_fibonacci(k: int) -> np.ndarray:
    """K unit quaternions (K, 4) x, y, z, w, w >= 0, spread over SO(3)."""
    s = np.arange(int(k)) + 0.5
    r, R = np.sqrt(s / k), np.sqrt(1.0 - s / k)
    alpha, beta = 2 * np.pi * s / PHI, 2 * np.pi * s / PSI
    q = np.column_stack([r * np.sin(alpha), r * np.cos(alpha), R * np.sin(beta), R * np.cos(beta)])
    q[q[:, 3] < 0] *= -1.0
    return q


def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton products a * b of quaternions (..., 4) x, y, z, w."""
    ax, ay, az, aw = np.moveaxis(a, -1, 0)
    bx, by, bz, bw = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ],
        axis=-1,
    )


def spatial_orientations(k: int, seed: int | None = 0) -> np.ndarray:
    """K orientations (K, 4) xyzw over SO(3): a seeded rotation of the super-Fibonacci set."""
    q = super_fibonacci(k)
    if seed:
        g = np.random.default_rng(seed).normal(size=4)
        q = quat_multiply(g / np.linalg.norm(g), q)
        q[q[:, 3] < 0] *= -1.0
    return q


def planar_orientations(
    k: int, R0: np.ndarray, normal=(0.0, 0.0, 1.0), seed: int | None = 0
) -> np.ndarray:
    """K orientations (K, 4) xyzw: Rot(normal, phi_k) @ R0, phi_k evenly spaced."""
    u = 0.0 if not seed else float(np.random.default_rng(seed).random())
    phi = 2 * np.pi * (np.arange(int(k)) + u) / k
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    half = 0.5 * phi
    q_axis = np.column_stack([np.outer(np.sin(half), n), np.cos(half)])
    q0 = quaternion_from_R(np.asarray(R0, float)[None])[0]
    q = quat_multiply(q_axis, np.broadcast_to(q0, q_axis.shape))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    q[q[:, 3] < 0] *= -1.0
    return q


def rotations(q: np.ndarray) -> np.ndarray:
    """Rotation matrices (K, 3, 3) of quaternions (K, 4) xyzw."""
    return R_from_quaternion(np.asarray(q, float))


__all__ = [
    "planar_orientations",
    "quat_multiply",
    "rotations",
    "spatial_orientations",
    "super_fibonacci",
]
