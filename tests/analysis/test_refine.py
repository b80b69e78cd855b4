"""Workspace measure under joint limits: boundary refinement by IK membership.

References are computed here, independently of robokin's IK: fine grids with
closed-form membership tests written in this file.
"""

import numpy as np
import pytest
from planar_reference import two_link_member

from robokin.analysis import workspace
from robokin.dh.parse import table_from_dict
from robokin.robot import Robot

pytest.importorskip("robokin.ik.analytic")
PI = np.pi


def _arm(rows):
    return Robot.from_table(table_from_dict({"name": "limited", "convention": "dh", "links": rows}))


def _row(alpha, a, lo, hi):
    return {"alpha": alpha, "a": a, "d": 0, "theta": 0, "limits": [lo, hi]}


def _grid_integral(f, lo, hi, h):
    """Midpoint rule of f over [lo, hi]^2 on a grid of side h, in strips."""
    xs = np.arange(lo[0] + h / 2, hi[0], h)
    ys = np.arange(lo[1] + h / 2, hi[1], h)
    total = 0.0
    for k in range(0, len(xs), 200):
        X, Y = np.meshgrid(xs[k : k + 200], ys, indexing="ij")
        total += float(f(X, Y).sum()) * h * h
    return total


# the arm: a2 = 0.4, a3 = 0.3, q1 in [-pi/2, pi/2], q2 in [0, pi/2], q3 in [-2pi/3, pi/3]
A2, A3 = 0.4, 0.3
LIM2, LIM3 = (0.0, PI / 2), (-2 * PI / 3, PI / 3)


def _anthropomorphic_reference(h=1e-3):
    """Volume by cylindrical reduction: q1 in [-pi/2, pi/2] sweeps the front half-space with
    the (r, z) section S of joints 2-3 and, through q1 + pi (r -> -r), the back half: so
    V = pi * integral over S of |r| dr dz (S a limited planar 2R set, membership above)."""
    R = A2 + A3
    return PI * _grid_integral(
        lambda r, z: np.abs(r) * two_link_member(r, z, A2, A3, LIM2, LIM3), (-R, -R), (R, R), h
    )


@pytest.fixture(scope="module")
def anthropomorphic_limited():
    return _arm([_row(PI / 2, 0, -PI / 2, PI / 2), _row(0, A2, *LIM2), _row(0, A3, *LIM3)])


@pytest.mark.slow
def test_limited_anthropomorphic_3r_within_one_percent(anthropomorphic_limited):
    ref = _anthropomorphic_reference()
    assert ref == pytest.approx(0.423, abs=1e-3)  # the IK membership figure
    ws = workspace(anthropomorphic_limited)
    assert ws.refinement is not None and ws.refinement.membership == "analytic"
    assert ws.chart.kind == "space" and ws.dimension == 3
    assert abs(ws.measure / ref - 1) < 0.01
    assert abs(ws.measure - ref) <= ws.error_estimate
    unrefined = workspace(anthropomorphic_limited, refine="none")
    # the rotated space grid, m(2h) on the first eighth of the samples (was -5 % and worse)
    assert abs(unrefined.measure / ref - 1) < 0.02


LIM_A, LIM_B = (-1.0, 2.0), (-2.0, 2.5)


@pytest.fixture(scope="module")
def planar_2r_limited():
    return _arm([_row(0, 0.5, *LIM_A), _row(0, 0.3, *LIM_B)])


@pytest.mark.slow
def test_limited_planar_2r_within_one_percent(planar_2r_limited):
    ref = _grid_integral(
        lambda x, y: two_link_member(x, y, 0.5, 0.3, LIM_A, LIM_B), (-0.8, -0.8), (0.8, 0.8), 1e-3
    )
    ws = workspace(planar_2r_limited)
    assert ws.refinement is not None and ws.dimension == 2
    assert abs(ws.measure / ref - 1) < 0.01
    assert abs(ws.measure - ref) <= ws.error_estimate
    assert ws.to_dict()["estimator"]["refinement"]["membership"] == "analytic"


@pytest.mark.slow
def test_single_elbow_2r_against_change_of_variables():
    # q2 in [0.3, 2.5]: FK is injective, area = a1 a2 (hi1 - lo1) (cos lo2 - cos hi2)
    lo1, hi1, lo2, hi2 = -PI / 2, PI / 2, 0.3, 2.5
    ws = workspace(_arm([_row(0, 0.5, lo1, hi1), _row(0, 0.3, lo2, hi2)]))
    exact = 0.5 * 0.3 * (hi1 - lo1) * (np.cos(lo2) - np.cos(hi2))
    assert abs(ws.measure / exact - 1) < 0.01
    assert abs(ws.measure - exact) <= ws.error_estimate


@pytest.mark.slow
def test_error_estimate_covers_the_true_error_over_seeds(planar_2r_limited):
    lo1, hi1, lo2, hi2 = -PI / 2, PI / 2, 0.3, 2.5
    robot = _arm([_row(0, 0.5, lo1, hi1), _row(0, 0.3, lo2, hi2)])
    exact = 0.5 * 0.3 * (hi1 - lo1) * (np.cos(lo2) - np.cos(hi2))
    for seed in range(5):
        ws = workspace(robot, samples=2**14, seed=seed)
        assert abs(ws.measure - exact) <= ws.error_estimate, seed
        assert ws.error_estimate < 0.05 * exact  # a bound, but not a vacuous one
