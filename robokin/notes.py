"""The notes' closed-form forward kinematics, eqs (67)-(83), corrected.

Each function takes the catalog table (for its dimensions) and the active joint
vector q [rad, m] and returns ``(frame, T)``: the URDF frame the equation
describes and its (4, 4) pose in ``base_link`` (all catalog arms have an
identity base). Where the notes misprint an entry the corrected form is used;
``docs/errata.md`` lists them, and ``PRINTED`` holds the printed entries so the
tests can show they are wrong.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from robokin.dh.table import DHTable


def _T(R, p) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


def planar_3r(t: DHTable, q) -> tuple[str, np.ndarray]:
    """Eq (67): T_3^0 of the planar 3R arm, standard DH (Tablica 1)."""
    a1, a2, a3 = (r.a for r in t.rows)
    q1, q2, q3 = q
    c1, s1 = np.cos(q1), np.sin(q1)
    c12, s12 = np.cos(q1 + q2), np.sin(q1 + q2)
    c123, s123 = np.cos(q1 + q2 + q3), np.sin(q1 + q2 + q3)
    R = [[c123, -s123, 0], [s123, c123, 0], [0, 0, 1]]
    return "link_3", _T(R, [a1 * c1 + a2 * c12 + a3 * c123, a1 * s1 + a2 * s12 + a3 * s123, 0])


def planar_3r_mdh(t: DHTable, q) -> tuple[str, np.ndarray]:
    """Eq (68): T_3^0 of the planar 3R arm in ZDH notation (Tablica 2)."""
    a1, a2 = t.rows[1].a, t.rows[2].a  # a_{i-1} of rows 2 and 3
    q1, q2, q3 = q
    c1, s1 = np.cos(q1), np.sin(q1)
    c12, s12 = np.cos(q1 + q2), np.sin(q1 + q2)
    c123, s123 = np.cos(q1 + q2 + q3), np.sin(q1 + q2 + q3)
    R = [[c123, -s123, 0], [s123, c123, 0], [0, 0, 1]]
    return "link_3", _T(R, [a1 * c1 + a2 * c12, a1 * s1 + a2 * s12, 0])


def parallelogram(t: DHTable, q) -> tuple[str, np.ndarray]:
    """Eq (69): T_4^0 of the parallelogram arm (Tablica 3).

    The active joints are theta_1' = theta + q_1 and theta_1'' = theta + q_2 (the
    table's constant offsets plus q).
    """
    by_label = {r.label: r for r in t.rows}
    a1pp, a4 = by_label["1''"].a, by_label["4"].a
    q1p, q1pp = by_label["1'"].theta + q[0], by_label["1''"].theta + q[1]
    c1p, s1p = np.cos(q1p), np.sin(q1p)
    R = [[-c1p, s1p, 0], [-s1p, -c1p, 0], [0, 0, 1]]
    p = [a1pp * np.cos(q1pp) - a4 * c1p, a1pp * np.sin(q1pp) - a4 * s1p, 0]
    index = [r.label for r in t.rows].index("4") + 1
    return f"link_{index}", _T(R, p)


def spherical(t: DHTable, q) -> tuple[str, np.ndarray]:
    """Eq (70): T_3^0 of the spherical (RRP) arm (Tablica 4)."""
    d2 = t.rows[1].d
    q1, q2, d3 = q
    c1, s1, c2, s2 = np.cos(q1), np.sin(q1), np.cos(q2), np.sin(q2)
    R = [[c1 * c2, -s1, c1 * s2], [s1 * c2, c1, s1 * s2], [-s2, 0, c2]]
    return "link_3", _T(R, [c1 * s2 * d3 - s1 * d2, s1 * s2 * d3 + c1 * d2, c2 * d3])


def anthropomorphic_3r(t: DHTable, q) -> tuple[str, np.ndarray]:
    """Eq (73): T_3^0 of the anthropomorphic 3R arm (Tablica 5)."""
    a2, a3 = t.rows[1].a, t.rows[2].a
    q1, q2, q3 = q
    c1, s1, c2, s2 = np.cos(q1), np.sin(q1), np.cos(q2), np.sin(q2)
    c23, s23 = np.cos(q2 + q3), np.sin(q2 + q3)
    R = [[c1 * c23, -c1 * s23, s1], [s1 * c23, -s1 * s23, -c1], [s23, c23, 0]]
    reach = a2 * c2 + a3 * c23
    return "link_3", _T(R, [c1 * reach, s1 * reach, a2 * s2 + a3 * s23])


def _wrist(q4, q5, q6) -> np.ndarray:
    """R_6^3 of the spherical wrist, eq (77) corrected (r12 and r21)."""
    c4, s4, c5, s5 = np.cos(q4), np.sin(q4), np.cos(q5), np.sin(q5)
    c6, s6 = np.cos(q6), np.sin(q6)
    return np.array(
        [
            [c4 * c5 * c6 - s4 * s6, -c4 * c5 * s6 - s4 * c6, c4 * s5],
            [s4 * c5 * c6 + c4 * s6, -s4 * c5 * s6 + c4 * c6, s4 * s5],
            [-s5 * c6, s5 * s6, c5],
        ]
    )


def spherical_wrist(t: DHTable, q) -> tuple[str, np.ndarray]:
    """Eq (77): T_6^3 of the spherical wrist (Tablica 6); here frames 0..3."""
    d6 = t.rows[2].d
    R = _wrist(*q)
    return "link_3", _T(R, R[:, 2] * d6)


def stanford(t: DHTable, q) -> tuple[str, np.ndarray]:
    """Eqs (78)-(79): T_6^0 of the Stanford arm (Tablica 7), p_x corrected."""
    d2, d6 = t.rows[1].d, t.rows[5].d
    q1, q2, d3, q4, q5, q6 = q
    c1, s1, c2, s2 = np.cos(q1), np.sin(q1), np.cos(q2), np.sin(q2)
    c4, s4, c5, s5 = np.cos(q4), np.sin(q4), np.cos(q5), np.sin(q5)
    c6, s6 = np.cos(q6), np.sin(q6)
    r11 = c1 * (c2 * (c4 * c5 * c6 - s4 * s6) - s2 * s5 * c6) - s1 * (s4 * c5 * c6 + c4 * s6)
    r21 = s1 * (c2 * (c4 * c5 * c6 - s4 * s6) - s2 * s5 * c6) + c1 * (s4 * c5 * c6 + c4 * s6)
    r31 = -s2 * (c4 * c5 * c6 - s4 * s6) - c2 * s5 * c6
    r12 = c1 * (-c2 * (c4 * c5 * s6 + s4 * c6) + s2 * s5 * s6) - s1 * (-s4 * c5 * s6 + c4 * c6)
    r22 = s1 * (-c2 * (c4 * c5 * s6 + s4 * c6) + s2 * s5 * s6) + c1 * (-s4 * c5 * s6 + c4 * c6)
    r32 = s2 * (c4 * c5 * s6 + s4 * c6) + c2 * s5 * s6
    r13 = c1 * (c2 * c4 * s5 + s2 * c5) - s1 * s4 * s5
    r23 = s1 * (c2 * c4 * s5 + s2 * c5) + c1 * s4 * s5
    r33 = -s2 * c4 * s5 + c2 * c5
    px = c1 * s2 * d3 - s1 * d2 + r13 * d6
    py = s1 * s2 * d3 + c1 * d2 + r23 * d6
    pz = c2 * d3 + r33 * d6
    R = [[r11, r12, r13], [r21, r22, r23], [r31, r32, r33]]
    return "link_6", _T(R, [px, py, pz])


def anthropomorphic_6r(t: DHTable, q) -> tuple[str, np.ndarray]:
    """Eqs (82)-(83): T_6^0 of the anthropomorphic arm with spherical wrist (Tablica 8)."""
    a2, d4, d6 = t.rows[1].a, t.rows[3].d, t.rows[5].d
    q1, q2, q3, q4, q5, q6 = q
    c1, s1, c2, s2 = np.cos(q1), np.sin(q1), np.cos(q2), np.sin(q2)
    c23, s23 = np.cos(q2 + q3), np.sin(q2 + q3)
    c4, s4, c5, s5 = np.cos(q4), np.sin(q4), np.cos(q5), np.sin(q5)
    c6, s6 = np.cos(q6), np.sin(q6)
    r11 = c1 * (c23 * (c4 * c5 * c6 - s4 * s6) - s23 * s5 * c6) + s1 * (s4 * c5 * c6 + c4 * s6)
    r21 = s1 * (c23 * (c4 * c5 * c6 - s4 * s6) - s23 * s5 * c6) - c1 * (s4 * c5 * c6 + c4 * s6)
    r31 = s23 * (c4 * c5 * c6 - s4 * s6) + c23 * s5 * c6
    r12 = c1 * (-c23 * (c4 * c5 * s6 + s4 * c6) + s23 * s5 * s6) + s1 * (-s4 * c5 * s6 + c4 * c6)
    r22 = s1 * (-c23 * (c4 * c5 * s6 + s4 * c6) + s23 * s5 * s6) - c1 * (-s4 * c5 * s6 + c4 * c6)
    r32 = -s23 * (c4 * c5 * s6 + s4 * c6) - c23 * s5 * s6
    r13 = c1 * (c23 * c4 * s5 + s23 * c5) + s1 * s4 * s5
    r23 = s1 * (c23 * c4 * s5 + s23 * c5) - c1 * s4 * s5
    r33 = s23 * c4 * s5 - c23 * c5
    px = a2 * c1 * c2 + d4 * c1 * s23 + d6 * r13
    py = a2 * s1 * c2 + d4 * s1 * s23 + d6 * r23
    pz = a2 * s2 - d4 * c23 + d6 * r33
    R = [[r11, r12, r13], [r21, r22, r23], [r31, r32, r33]]
    return "link_6", _T(R, [px, py, pz])


CLOSED_FORMS: dict[str, tuple[str, Callable]] = {
    "planar_3r": ("67", planar_3r),
    "planar_3r_mdh": ("68", planar_3r_mdh),
    "parallelogram": ("69", parallelogram),
    "spherical": ("70", spherical),
    "anthropomorphic_3r": ("73", anthropomorphic_3r),
    "spherical_wrist": ("77", spherical_wrist),
    "stanford": ("79", stanford),
    "anthropomorphic_6r": ("83", anthropomorphic_6r),
}
"""Catalog arm -> (equation number, closed form)."""


PRINTED = {
    ("77", "r12"): "-c4 c5 c6 - s4 c6",
    ("77", "r21"): "s4 c5 c6 - c4 s6",
    ("79", "p_x"): "c1 s2 d3 + s1 d2 + (c1 (c2 c4 s5 + s2 c5) - s1 s4 s5) d6",
}
"""The misprinted entries as printed in the notes (see docs/errata.md)."""
