"""The notes' closed forms (67)-(83), and the misprints the tests found (docs/errata.md)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from conftest import reference_frames

from robokin import catalog
from robokin.description import urdf_from_table
from robokin.notes import CLOSED_FORMS

SERIAL = [
    n for n in CLOSED_FORMS if n in catalog.names() and not catalog.load_table(n).is_closed_chain
]


def _random_q(rng, table):
    return rng.uniform(table.lower_limits(), table.upper_limits())


def _pin_frame(table, q, frame):
    model = pin.buildModelFromXML(urdf_from_table(table))
    data = model.createData()
    pin.framesForwardKinematics(model, data, np.asarray(q, float))
    return data.oMf[model.getFrameId(frame)].homogeneous


@pytest.mark.parametrize("name", SERIAL)
@pytest.mark.slow
def test_closed_form_equals_urdf_and_dh_product(name, rng):
    table = catalog.load_table(name)
    _, closed_form = CLOSED_FORMS[name]
    for _ in range(10):
        q = _random_q(rng, table)
        frame, T = closed_form(table, q)
        assert np.abs(reference_frames(table, q)[frame] - T).max() < 1e-12
        assert np.abs(_pin_frame(table, q, frame) - T).max() < 1e-12


@pytest.mark.slow
def test_planar_3r_mdh_tool0_equals_planar_3r(rng):
    dh, mdh = catalog.load_table("planar_3r"), catalog.load_table("planar_3r_mdh")
    for _ in range(10):
        q = _random_q(rng, dh)
        assert np.abs(_pin_frame(dh, q, "tool0") - _pin_frame(mdh, q, "tool0")).max() < 1e-12


# The single-matrix equations (71), (72), (74)-(76), (80), (81), as printed.
def _printed_single(eq, q, d=0.0, a=0.0):
    c, s = np.cos(q), np.sin(q)
    return {
        "71": [[c, 0, s, 0], [s, 0, -c, 0], [0, 1, 0, 0]],
        "72": [[c, -s, 0, a * c], [s, c, 0, a * s], [0, 0, 1, 0]],
        "74": [[c, 0, -s, 0], [s, 0, c, 0], [0, -1, 0, 0]],
        "75": [[c, 0, s, 0], [s, 0, -c, 0], [0, 1, 0, 0]],
        "76": [[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, d]],
        "80": [[c, 0, s, 0], [s, 0, -c, 0], [0, 1, 0, 0]],
        "81": [[c, 0, -s, 0], [s, 0, c, 0], [0, -1, 0, d]],
    }[eq]


@pytest.mark.parametrize(
    "eq, alpha, a, d",
    [
        ("71", np.pi / 2, 0, 0),
        ("72", 0, 0.4, 0),
        ("74", -np.pi / 2, 0, 0),
        ("75", np.pi / 2, 0, 0),
        ("76", 0, 0, 0.1),
        ("80", np.pi / 2, 0, 0),
        ("81", -np.pi / 2, 0, 0.4),
    ],
)
def test_single_row_matrices_as_printed(eq, alpha, a, d, rng):
    from conftest import dh_reference

    for q in rng.uniform(-np.pi, np.pi, 5):
        expected = dh_reference(alpha, a, d, q, "dh")[:3]
        assert np.abs(np.array(_printed_single(eq, q, d=d, a=a)) - expected).max() < 1e-12


def _wrist_R(q4, q5, q6):
    from conftest import dh_reference

    T = (
        dh_reference(-np.pi / 2, 0, 0, q4, "dh")
        @ dh_reference(np.pi / 2, 0, 0, q5, "dh")
        @ dh_reference(0, 0, 0, q6, "dh")
    )
    return T[:3, :3]


def test_errata_eq77_r12_r21_are_misprinted(rng):
    """Eq (77) prints r12 = -c4c5c6 - s4c6 and r21 = s4c5c6 - c4s6; both are wrong."""
    q4, q5, q6 = rng.uniform(-np.pi, np.pi, 3)
    c4, s4, c5, c6, s6 = np.cos(q4), np.sin(q4), np.cos(q5), np.cos(q6), np.sin(q6)
    R = _wrist_R(q4, q5, q6)
    printed_r12, correct_r12 = -c4 * c5 * c6 - s4 * c6, -c4 * c5 * s6 - s4 * c6
    printed_r21, correct_r21 = s4 * c5 * c6 - c4 * s6, s4 * c5 * c6 + c4 * s6
    assert abs(R[0, 1] - correct_r12) < 1e-12 and abs(R[0, 1] - printed_r12) > 1e-3
    assert abs(R[1, 0] - correct_r21) < 1e-12 and abs(R[1, 0] - printed_r21) > 1e-3


def test_errata_eq79_px_is_misprinted(rng):
    """Eq (79) prints p_x = c1 s2 d3 + s1 d2 + ...; the DH product gives - s1 d2."""
    table = catalog.load_table("stanford")
    d2, d6 = table.rows[1].d, table.rows[5].d
    q = _random_q(rng, table)
    q[0] = 1.0  # s1 != 0, so the sign of s1 d2 matters
    T = reference_frames(table, q)["link_6"]
    q1, q2, d3 = q[:3]
    r13 = T[0, 2]
    printed = np.cos(q1) * np.sin(q2) * d3 + np.sin(q1) * d2 + r13 * d6
    correct = np.cos(q1) * np.sin(q2) * d3 - np.sin(q1) * d2 + r13 * d6
    assert abs(T[0, 3] - correct) < 1e-12 and abs(T[0, 3] - printed) > 1e-3
