"""Workspace and dexterous workspace against exact answers."""

import numpy as np
import pytest

import robokin
from robokin.analysis import dexterous, planar_3r_dexterous_radii, workspace
from robokin.analysis.sampling import SamplingError, unit_samples
from robokin.dh.parse import table_from_dict
from robokin.errors import RobokinWarning
from robokin.robot import Robot


@pytest.fixture(scope="module")
def planar_2r():
    return robokin.load("planar_2r")


def _planar_2r(lim1, lim2):
    return Robot.from_table(
        table_from_dict(
            {
                "name": "p2r_limited",
                "convention": "dh",
                "links": [
                    {"alpha": 0, "a": 0.5, "d": 0, "theta": 0, "limits": list(lim1)},
                    {"alpha": 0, "a": 0.3, "d": 0, "theta": 0, "limits": list(lim2)},
                ],
            }
        )
    )


@pytest.mark.slow
def test_planar_2r_annulus_area(planar_2r):
    ws = workspace(planar_2r)
    exact = 4 * np.pi * 0.5 * 0.3
    assert ws.dimension == 2 and ws.chart.kind == "plane"
    assert abs(ws.measure / exact - 1) < 0.02
    assert np.allclose(ws.bounds[:, :2], [[-0.8, -0.8], [0.8, 0.8]], atol=5e-3)


@pytest.mark.slow
def test_anthropomorphic_3r_shell_volume():
    ws = workspace(robokin.load("anthropomorphic_3r"))
    exact = 4 / 3 * np.pi * ((0.4 + 0.35) ** 3 - abs(0.4 - 0.35) ** 3)
    assert ws.dimension == 3
    assert abs(ws.measure / exact - 1) < 0.02


@pytest.mark.slow
def test_limited_2r_single_elbow_change_of_variables():
    # q2 in [0.3, 2.5] (one elbow sign): the FK map is injective, so the area is
    # the integral of |det J| = a1 a2 |sin q2| over the joint box.
    lo1, hi1, lo2, hi2 = -np.pi / 2, np.pi / 2, 0.3, 2.5
    ws = workspace(_planar_2r((lo1, hi1), (lo2, hi2)))
    exact = 0.5 * 0.3 * (hi1 - lo1) * (np.cos(lo2) - np.cos(hi2))
    assert abs(ws.measure / exact - 1) < 0.02


def _ik_reachable(P, lim1, lim2, a1=0.5, a2=0.3):
    """Membership by inverse kinematics: some IK solution lies within the limits."""
    x, y = P[:, 0], P[:, 1]
    c2 = (x**2 + y**2 - a1**2 - a2**2) / (2 * a1 * a2)
    ok = np.abs(c2) <= 1
    out = np.zeros(len(P), bool)
    for sign in (1, -1):
        q2 = sign * np.arccos(np.clip(c2, -1, 1))
        q1 = np.arctan2(y, x) - np.arctan2(a2 * np.sin(q2), a1 + a2 * np.cos(q2))
        q1 = (q1 + np.pi) % (2 * np.pi) - np.pi
        out |= ok & (q1 >= lim1[0]) & (q1 <= lim1[1]) & (q2 >= lim2[0]) & (q2 <= lim2[1])
    return out


@pytest.mark.slow
def test_limited_2r_both_elbows_against_ik_membership():
    lim1, lim2 = (-1.0, 2.0), (-2.0, 2.5)
    ws = workspace(_planar_2r(lim1, lim2))
    rng = np.random.default_rng(3)
    P = rng.uniform(-0.8, 0.8, (2_000_000, 2))
    inside = _ik_reachable(P, lim1, lim2)
    exact = inside.mean() * 1.6**2  # MC std ~ 0.1 %
    assert abs(ws.measure / exact - 1) < 0.02
    # membership away from the boundary agrees with IK
    Pm = np.column_stack([P[:20000], np.zeros(20000)])
    got = ws.contains(Pm)
    assert np.mean(got == inside[:20000]) > 0.98


@pytest.mark.slow
def test_estimator_converges_with_samples(planar_2r):
    exact = 4 * np.pi * 0.5 * 0.3
    errs = [
        abs(workspace(planar_2r, samples=n, seed=1).measure / exact - 1) for n in (2**12, 2**16)
    ]
    assert errs[1] < errs[0]


@pytest.mark.slow
def test_planar_3r_reachable_disk_and_dexterous_rings():
    robot = robokin.load("planar_3r")
    ws = workspace(robot)
    assert abs(ws.measure / (np.pi * 1.1**2) - 1) < 0.02
    dx = dexterous(robot, ws)
    assert dx.criterion == "circle" and dx.radius == pytest.approx(0.2)
    rings = planar_3r_dexterous_radii(0.5, 0.4, 0.2)
    assert rings == [(pytest.approx(0.3), pytest.approx(0.7)), (0.0, pytest.approx(0.1))]
    exact = sum(np.pi * (b**2 - a**2) for a, b in rings)
    assert abs(dx.measure / exact - 1) < 0.02
    # cell-wise: centres well inside / outside the predicted rings are classified right
    centres = ws.occupancy.centres(ws.occupancy.occupied)
    rho = np.hypot(centres[:, 0], centres[:, 1])
    pred = np.zeros(len(rho), bool)
    margin = 2 * ws.resolution
    far = np.ones(len(rho), bool)
    for a, b in rings:
        pred |= (rho >= a) & (rho <= b)
        far &= (np.abs(rho - a) > margin) | (a == 0.0)
        far &= np.abs(rho - b) > margin
    got = dx.mask[ws.occupancy.occupied]
    assert np.array_equal(got[far], pred[far])


@pytest.mark.slow
def test_planar_2r_has_no_dexterous_area(planar_2r):
    dx = dexterous(planar_2r, workspace(planar_2r, samples=2**16))
    assert dx.criterion == "circle" and dx.measure < 1e-3


@pytest.mark.slow
def test_anthropomorphic_6r_dexterous_ball():
    # wrist centres fill the ball |c| <= a2 + d4 = 0.8; tool offset d6 = 0.1 -> ball 0.7
    robot = robokin.load("anthropomorphic_6r")
    ws = workspace(robot, samples=2**17)
    exact = 4 / 3 * np.pi * 0.7**3
    dx = dexterous(robot, ws, method="erosion")
    assert dx.criterion == "sphere" and dx.radius == pytest.approx(0.1)
    assert abs(dx.measure / exact - 1) < 0.03
    # from the definition: all 50 sampled orientations reached by closed-form IK
    ik = dexterous(robot, ws)
    assert ik.criterion == "ik" and "50 sampled orientations" in ik.reason
    assert abs(ik.measure / exact - 1) < 0.03
    # cells well inside / outside the ball of radius 0.7 are classified right
    centres = ws.chart.from_chart(ws.occupancy.centres())
    r = np.linalg.norm(centres, axis=1)
    got = ik.mask[ws.occupancy.occupied]
    far = np.abs(r - 0.7) > 3 * ws.resolution
    assert np.array_equal(got[far], (r < 0.7)[far])


def test_three_joint_spatial_arm_has_no_dexterous_criterion():
    robot = robokin.load("anthropomorphic_3r")
    dx = dexterous(robot, workspace(robot, samples=2**12))
    assert dx.criterion == "none" and dx.measure is None


def test_sampling_methods_fill_unit_cube():
    for method in ("sobol", "halton", "random", "grid"):
        U = unit_samples(1000, 3, method, seed=0)
        assert U.shape[1] == 3 and U.min() >= 0 and U.max() <= 1
        assert abs(U.mean() - 0.5) < 0.05
    with pytest.raises(SamplingError):
        unit_samples(10, 2, "bogus")


def _seven_joint_limited():
    rows = [(-0.5, 0, 0.3), (0.5, 0, 0), (-0.5, 0.05, 0.4), (0.5, -0.05, 0), (-0.5, 0, 0.35)]
    rows += [(0.5, 0, 0), (0, 0, 0.1)]
    links = [
        {"alpha": f"{s}*pi", "a": a, "d": d, "theta": 0, "limits": [-2.8, 2.8]} for s, a, d in rows
    ]
    return Robot.from_table(table_from_dict({"name": "arm7", "convention": "dh", "links": links}))


def test_too_few_samples_are_not_a_zero_volume():
    # 2000 samples of a 7-joint arm: the fine grid leaves inside cells empty and
    # 2 m(h) - m(2h) < 0; a volume of 0 +- 0 would be a wrong, confident answer
    arm = _seven_joint_limited()
    # (space chart: the estimate +- an indicator larger than 10 % of it)
    dense = workspace(arm, samples=400_000, refine="none")  # the same arm, sampled enough
    assert dense.converged and dense.measure > 1.5
    for n in (2000, 20_000):
        with pytest.warns(RobokinWarning, match="too few"):
            ws = workspace(arm, samples=n, refine="none")
        assert not ws.converged and ws.to_dict()["estimator"]["converged"] is False
        assert ws.measure > 0.1 and ws.error_estimate > 0.1 * ws.measure
        assert abs(ws.measure - dense.measure) > 0.1 * dense.measure  # it was far off


def test_an_arc_has_zero_area_without_a_warning(recwarn):
    arm = Robot.from_table(
        table_from_dict(
            {
                "name": "arc",
                "convention": "dh",
                "links": [{"alpha": 0, "a": 0.5, "d": 0, "theta": 0}],
            }
        )
    )
    ws = workspace(arm, samples=2000, refine="none")
    assert ws.converged and ws.measure < 1e-3
    assert not [w for w in recwarn if issubclass(w.category, RobokinWarning)]


def _gantry(rpy=(0.0, 0.0, 0.0)):
    """A Cartesian (PPP) arm: its workspace is the box 0.5 x 0.4 x 0.3 m = 0.06 m^3."""
    rows = [
        {"alpha": "-pi/2", "a": 0, "d": 0, "theta": 0, "joint": "prismatic", "limits": [0.1, 0.6]},
        {"alpha": "-pi/2", "a": 0, "d": 0, "theta": "-pi/2", "joint": "prismatic"},
        {"alpha": 0, "a": 0, "d": 0, "theta": 0, "joint": "prismatic", "limits": [-0.1, 0.2]},
    ]
    rows[1]["limits"] = [0.0, 0.4]
    base = {"xyz": [0.2, -0.1, 0.3], "rpy": list(rpy)}
    table = {"name": "gantry", "convention": "dh", "links": rows, "base": base}
    return Robot.from_table(table_from_dict(table))


@pytest.mark.parametrize("rpy", [(0.0, 0.0, 0.0), (0.3, -0.2, 0.7)])
def test_cartesian_box_volume_in_the_space_chart(rpy):
    # the box's faces along the grid axes made 2 m(h) - m(2h) err by up to a
    # cell per face (-4.5 % at seed 1); exact: the product of the three strokes
    gantry = _gantry(rpy)
    for seed in range(3):
        ws = workspace(gantry, seed=seed)
        assert ws.chart.kind == "space" and ws.dimension == 3 and ws.refinement is None
        assert abs(ws.measure / 0.06 - 1) < 0.015, (seed, ws.measure)


def test_too_few_samples_of_an_arm_with_axes_through_the_origin_are_not_converged():
    # anthropomorphic_3r's axes meet at the base origin: the WORLD Jacobian's
    # linear rows (velocity of the point at the origin) have rank 1 there, which
    # read as "a set of measure zero" and let 0.56 +- 0.77 m^3 pass as converged
    arm = robokin.load("anthropomorphic_3r")
    with pytest.warns(RobokinWarning, match="too few"):
        ws = workspace(arm, samples=4096, refine="none", symmetry=False)
    assert ws.chart.kind == "space" and not ws.converged


def _spherical_rrp_volume(d2=0.2, lo=0.3, hi=0.8):
    """The catalog's RRP arm: |p|^2 = d2^2 + d3^2 with |p_xy| >= d2 (joint 2's
    axis is horizontal, d2 along it): the shell between the radii minus its
    part inside the cylinder rho < d2 about joint 1's axis."""
    from scipy.integrate import quad

    r1, r2 = np.hypot(d2, lo), np.hypot(d2, hi)
    shell = 4 / 3 * np.pi * (r2**3 - r1**3)
    inside, _ = quad(
        lambda p: 4 * np.pi * p * (np.sqrt(r2**2 - p**2) - np.sqrt(r1**2 - p**2)), 0, d2
    )
    return shell - inside


def test_a_tensor_grid_of_joint_values_counts_distinct_chart_points():
    # in the (rho, z) chart joint 1 moves no point: the grid's 64 values of q1
    # repeat every point 64 times, and a cell side sized for all 2^18 samples
    # left the grid mostly empty (1.12 m^3 for 2.03, "converged")
    arm = robokin.load("spherical")
    exact = _spherical_rrp_volume()
    assert exact == pytest.approx(2.0316, abs=1e-4)
    for method in ("grid", "sobol"):
        ws = workspace(arm, method=method)
        assert ws.chart.kind == "axis" and ws.converged
        assert abs(ws.measure / exact - 1) < 0.01, (method, ws.measure)
