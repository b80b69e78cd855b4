"""Compact meshcat animations: per-node float32 tracks with redundant keys dropped.

:class:`Animation` is what :meth:`robokin.viewer.scene.Scene.animate` hands to
``meshcat.Visualizer.set_animation``; it plays in the live viewer and in the
standalone page alike.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin


class Animation:
    """A meshcat ``set_animation`` payload with compact tracks.

    meshcat's own :class:`meshcat.animation.Animation` writes every key as a
    ``{"time", "value"}`` map of float64s. Here each node's track is two float32
    arrays (three.js' ``times`` / ``values`` form, which ``AnimationClip.parse``
    reads too), and keys that linear interpolation reproduces are dropped (a
    node standing still keeps only the ends of its rest).
    """

    def __init__(self, fps: int):
        self.fps = fps
        self.clips: list[dict] = []

    def add(self, path: str, T: np.ndarray, tol: float = 1e-6) -> None:
        """Animate node ``path`` through transforms T (N, 4, 4), one per frame."""
        import umsgpack

        p = T[:, :3, 3]
        quat = quaternions(T[:, :3, :3])  # (x, y, z, w), three.js order
        tracks = []
        for name, kind, V in ((".position", "vector3", p), (".quaternion", "quaternion", quat)):
            keep = needed_keys(V, tol)
            tracks.append(
                {
                    "name": name,
                    "type": kind,
                    "times": umsgpack.Ext(0x17, np.flatnonzero(keep).astype(np.float32).tobytes()),
                    "values": umsgpack.Ext(0x17, V[keep].astype(np.float32).tobytes()),
                }
            )
        self.clips.append(
            {"path": path, "clip": {"fps": self.fps, "name": "default", "tracks": tracks}}
        )

    def lower(self) -> list[dict]:
        """The payload meshcat sends: one clip per node."""
        return self.clips


def quaternions(R: np.ndarray) -> np.ndarray:
    """(N, 4) unit quaternions (x, y, z, w) of rotations R (N, 3, 3), sign-continuous."""
    q = np.array([pin.Quaternion(r).coeffs() for r in R]).reshape(-1, 4)
    for k in range(1, len(q)):  # no flips between neighbours: interpolation stays short
        if q[k] @ q[k - 1] < 0:
            q[k] = -q[k]
    return q


def needed_keys(V: np.ndarray, tol: float) -> np.ndarray:
    """Keys of V (N, m) not reproduced (within tol) by interpolating their neighbours."""
    keep = np.ones(len(V), dtype=bool)
    if len(V) > 2:
        mid = 0.5 * (V[:-2] + V[2:])
        keep[1:-1] = np.max(np.abs(V[1:-1] - mid), axis=1) > tol
        # an interior key also stays where the motion starts or stops
        still = np.max(np.abs(np.diff(V, axis=0)), axis=1) <= tol
        keep[1:-1] |= still[:-1] != still[1:]
    return keep
