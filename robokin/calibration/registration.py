"""Closed-form first registration of a measurement frame and marker points.

Given the nominal poses of the link the markers ride on (the tip) and the
measured marker positions in an unknown measurement frame, the frame comes
from Kabsch/Horn on the predicted against the measured points, alternated
with the markers' positions in the tip by linear least squares (each a global
minimum given the other). Used by the URDF chain fit
(:mod:`robokin.calibration.chain_fit`) and by a DH table calibrated from a
marker file (:mod:`robokin.calibration.table_markers`).
"""

from __future__ import annotations

import numpy as np

REGISTRATION_ROUNDS = 200


def kabsch(P: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """The rigid (4, 4) T minimising sum |T P_i - Y_i|^2 (points (n, 3); Horn/Kabsch)."""
    cp, cy = P.mean(axis=0), Y.mean(axis=0)
    H = (P - cp).T @ (Y - cy)
    U, _, Vt = np.linalg.svd(H)
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(Vt.T @ U.T)) or 1.0])
    R = Vt.T @ D @ U.T
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, cy - R @ cp
    return T


def markers_given_frame(T_tip: np.ndarray, F: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """Least-squares marker positions (K, 3) in the tip for a fixed frame F.

    Args:
        T_tip: Tip poses (l, 4, 4) in the base.
        F: Pose (4, 4) of the base in the measurement frame.
        Y: Measured marker positions (l, K, 3) [m], NaN where not measured.
    """
    obs = np.isfinite(Y)
    A_all = F[:3, :3] @ T_tip[:, :3, :3]  # (l, 3, 3)
    b_all = F[:3, :3] @ T_tip[:, :3, 3:4]
    out = np.zeros((Y.shape[1], 3))
    for k in range(Y.shape[1]):
        o = obs[:, k]
        A = A_all[o]
        b = (Y[:, k] - b_all[..., 0] - F[:3, 3])[o]
        if len(b) >= 3:
            out[k] = np.linalg.lstsq(A, b, rcond=None)[0]
    return out


def register_points(
    T_tip: np.ndarray, markers: np.ndarray, Y: np.ndarray, fit_frame: bool, fit_markers: bool
) -> tuple[np.ndarray, np.ndarray]:
    """Closed-form first registration: (T_meas_base (4, 4), markers (K, 3)).

    Args:
        T_tip: Nominal tip poses (l, 4, 4) in the base.
        markers: Starting marker positions (K, 3) in the tip [m] (kept when
            ``fit_markers`` is false).
        Y: Measured marker positions (l, K, 3) in the measurement frame [m],
            NaN where not measured.
        fit_frame: Estimate the frame (else it is the identity).
        fit_markers: Estimate the markers.
    """
    m = np.array(markers, dtype=float)
    F = np.eye(4)
    full = np.isfinite(Y).all(axis=2)  # (l, K) markers with all three coordinates
    prev = np.inf
    for _ in range(REGISTRATION_ROUNDS if fit_markers else 1):
        if fit_frame and full.sum() >= 3:
            P = np.einsum("lij,kj->lki", T_tip[:, :3, :3], m) + T_tip[:, None, :3, 3]
            F = kabsch(P[full], Y[full])
        if fit_markers:
            m = markers_given_frame(T_tip, F, Y)
        pred = np.einsum("lij,kj->lki", (F[:3, :3] @ T_tip[:, :3, :3]), m)
        pred += (F[:3, :3] @ T_tip[:, :3, 3:4])[:, None, :, 0] + F[:3, 3]
        cost = float(np.nansum((Y - pred) ** 2))
        if not fit_frame or prev - cost <= 1e-12 * (1.0 + cost):
            break
        prev = cost
    return F, m
