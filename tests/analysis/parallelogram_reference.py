"""The catalog's parallelogram arm in closed form, written here from its table's geometry.

With the parallelogram closed (q_2' = q_1'' - q_1', q_3' = q_1' - q_1'', the
table's comment), the forearm 3'-4 keeps the crank's angle q_1' and its
elbow is the end of the upper arm 1'': the tool origin is the 2R point

    p = a1'' u(pi/2 + q_1'') + a4 u(q_1'),   u(t) = (cos t, sin t),

a1'' = 0.5 m, a4 = 0.6 m, |q_1'| <= pi/6, |q_1''| <= pi/4.
"""

import numpy as np

UPPER, FOREARM = 0.5, 0.6
LIMIT_CRANK, LIMIT_UPPER = np.pi / 6, np.pi / 4


def _u(t):
    return np.stack([np.cos(t), np.sin(t)], axis=-1)


def tool_point(q) -> np.ndarray:
    """(n, 2) tool origins in the plane of active q (n, 2) = (q_1', q_1'')."""
    q = np.atleast_2d(q)
    return UPPER * _u(np.pi / 2 + q[:, 1]) + FOREARM * _u(q[:, 0])


def reachable(p, tol: float = 1e-9) -> bool:
    """Whether some q inside the limits puts the tool origin at p (x, y) (both 2R branches)."""
    x, y = float(p[0]), float(p[1])
    r = np.hypot(x, y)
    if r == 0.0:
        return False
    c = (r * r + FOREARM**2 - UPPER**2) / (2 * FOREARM * r)
    if abs(c) > 1:
        return False
    for sign in (1.0, -1.0):
        a = np.arctan2(y, x) + sign * np.arccos(c)
        w = np.array([x, y]) - FOREARM * _u(a)
        b = np.arctan2(w[1], w[0]) - np.pi / 2
        a, b = (np.array([a, b]) + np.pi) % (2 * np.pi) - np.pi
        if abs(a) <= LIMIT_CRANK + tol and abs(b) <= LIMIT_UPPER + tol:
            return True
    return False
