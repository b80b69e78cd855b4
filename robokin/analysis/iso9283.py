"""ISO 9283 pose accuracy and repeatability from repeated measurements.

For each test pose, n attained positions (x_j, y_j, z_j) [m] (and optionally
orientations a_j, b_j, c_j [rad], rotations about x, y, z) are measured for
one commanded pose (x_c, y_c, z_c[, a_c, b_c, c_c]):

- pose accuracy: AP_P = sqrt((xm - x_c)^2 + (ym - y_c)^2 + (zm - z_c)^2), with
  xm the mean of the x_j (AP_x = xm - x_c, ...); orientation AP_a = am - a_c,
  AP_b, AP_c;
- pose repeatability: RP_l = lm + 3 S_l with l_j = |p_j - pm|, lm their mean
  and S_l = sqrt(sum (l_j - lm)^2 / (n - 1)); orientation RP_a = 3 S_a with
  S_a = sqrt(sum (a_j - am)^2 / (n - 1)) (the standard writes +-3 S_a).

The five test poses (:func:`iso_cube_poses`): P1 at the centre of the test
cube, P2..P5 on the diagonal plane through the corners C1 = c + h(-1,-1,-1),
C2 = c + h(1,-1,-1), C7 = c + h(1,1,1), C8 = c + h(-1,1,1) (h = half the
side), each at a tenth of the plane's diagonal from its corner.
"""

from __future__ import annotations

import numpy as np

CORNERS = np.array([[-1.0, -1, -1], [1, -1, -1], [1, 1, 1], [-1, 1, 1]])  # C1, C2, C7, C8


def iso_cube_poses(center, side: float) -> np.ndarray:
    """The five ISO 9283 test positions (5, 3) [m] in a cube of ``side`` at ``center``."""
    c = np.asarray(center, dtype=float)
    h = 0.5 * side
    # a tenth of the diagonal from the corner: c + 0.8 (C - c), the diagonal passing through c
    return np.vstack([c, c + 0.8 * h * CORNERS])


def pose_accuracy(attained: np.ndarray, commanded: np.ndarray) -> dict:
    """ISO 9283 AP and RP of one pose.

    Args:
        attained: (n, 3) positions [m], or (n, 6) positions and a, b, c [rad].
        commanded: (3,) or (6,) the commanded pose.

    Returns:
        ``AP_P``, ``AP_x``, ``AP_y``, ``AP_z``, ``RP_l`` [m], and with
        orientations ``AP_a``, ``AP_b``, ``AP_c``, ``RP_a``, ``RP_b``, ``RP_c`` [rad].
    """
    X = np.asarray(attained, dtype=float)
    c = np.asarray(commanded, dtype=float)
    n = len(X)
    mean = X.mean(axis=0)
    d = mean[:3] - c[:3]
    out = {"n": n, "AP_P": float(np.linalg.norm(d))}
    out |= {f"AP_{k}": float(v) for k, v in zip("xyz", d, strict=True)}
    dist = np.linalg.norm(X[:, :3] - mean[:3], axis=1)
    S_l = float(np.sqrt(np.sum((dist - dist.mean()) ** 2) / (n - 1)))
    out["RP_l"] = float(dist.mean()) + 3.0 * S_l
    if X.shape[1] == 6:
        for k, key in enumerate("abc"):
            out[f"AP_{key}"] = float(mean[3 + k] - c[3 + k])
            S = float(np.sqrt(np.sum((X[:, 3 + k] - mean[3 + k]) ** 2) / (n - 1)))
            out[f"RP_{key}"] = 3.0 * S
    return out


def predict_ap_rp(
    table, q, sigma_q: float, sigma_len: float, sigma_ang: float, samples: int, seed: int = 0
) -> dict:
    """Monte-Carlo prediction of AP_P and RP_l at a configuration ``q`` of a DH table.

    RP_l: the ISO formula over ``samples`` tool positions with joint noise
    N(0, sigma_q^2) on every joint [rad or m]. AP_P: the RMS over ``samples``
    tables with DH errors N(0, sigma_len^2) on a, d [m] and N(0, sigma_ang^2)
    on alpha, theta [rad] of |p(table) - p(nominal)|, the accuracy expected of
    an arm known to that std (a calibration's parameter std).

    Returns:
        ``RP_l``, ``AP_P`` [m] and the samples used.
    """
    from robokin.kinematics.dh_chain import DHChain, DHParams

    chain, nominal = DHChain(table), DHParams.from_table(table)
    rng = np.random.default_rng(seed)
    q = np.asarray(q, dtype=float)
    p0 = chain.tool_poses(nominal, q[None])[0, :3, 3]
    Q = q + rng.normal(0.0, sigma_q, (samples, len(q)))
    P = chain.tool_poses(nominal, Q)[:, :3, 3]
    rp = pose_accuracy(P, p0)["RP_l"]
    n = chain.n_rows
    scale = np.concatenate([np.full(n, sigma_len), np.full(n, sigma_ang)] * 2)  # a alpha d theta
    offsets = np.empty(samples)
    for k in range(samples):
        dg = (rng.normal(0.0, 1.0, 4 * n) * scale).reshape(4, n)
        shifted = nominal.shifted(a=dg[0], alpha=dg[1], d=dg[2], theta=dg[3])
        T = chain.tool_poses(shifted, q[None])
        offsets[k] = np.linalg.norm(T[0, :3, 3] - p0)
    return {"RP_l": rp, "AP_P": float(np.sqrt(np.mean(offsets**2))), "samples": samples}
