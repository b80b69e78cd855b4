"""Independent reference for the workspace tests: membership of a planar 2R under limits."""

from __future__ import annotations

import numpy as np

PI = np.pi


def two_link_member(x, y, a1, a2, lim1, lim2):
    """(x, y) = a1 e^{i q1} + a2 e^{i (q1 + q2)} for some q1 in lim1, q2 in lim2 (both elbows).

    Limits may span more than [-pi, pi]: each angle is taken as its 2 pi copy
    at or above the lower limit.
    """
    c2 = (x**2 + y**2 - a1**2 - a2**2) / (2 * a1 * a2)
    ok = np.abs(c2) <= 1
    out = np.zeros(np.shape(x), bool)
    for sign in (1, -1):
        q2 = sign * np.arccos(np.clip(c2, -1, 1))
        q1 = np.arctan2(y, x) - np.arctan2(a2 * np.sin(q2), a1 + a2 * np.cos(q2))
        q1 = lim1[0] + np.mod(q1 - lim1[0], 2 * PI)
        q2 = lim2[0] + np.mod(q2 - lim2[0], 2 * PI)
        out |= ok & (q1 <= lim1[1]) & (q2 <= lim2[1])
    return out
