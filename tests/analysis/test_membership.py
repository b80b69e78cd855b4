"""Workspace refinement of planar 3R and 6-joint spherical-wrist arms under joint limits.

References are independent of robokin's membership tests: a polar sweep of
joint 1 over a closed-form 2R set (planar 3R), the exact ball of a full-range
arm, and a distance criterion on a 2-D raster of the wrist-centre section
(6R with a tool offset), all written in this file.
"""

import numpy as np
import pytest
from planar_reference import two_link_member

from robokin.analysis import workspace
from robokin.analysis.ik_oracle import targets
from robokin.analysis.planar_membership import Planar3RMembership, planar_3r_chain
from robokin.dh.parse import table_from_dict
from robokin.robot import Robot

pytest.importorskip("robokin.ik.analytic")
PI = np.pi


def _robot(rows, convention="dh"):
    return Robot.from_table(
        table_from_dict({"name": "arm", "convention": convention, "links": rows})
    )


# -- planar 3R -------------------------------------------------------------------------

LINKS = (0.5, 0.4, 0.2)
LIMITS = ((-1.0, 2.0), (-2.0, 2.2), (-1.5, 1.0))


def _planar_3r(limits=LIMITS, links=LINKS):
    return _robot(
        [
            {"alpha": 0, "a": a, "d": 0, "theta": 0, "limits": list(lim)}
            for a, lim in zip(links, limits, strict=True)
        ]
    )


def _planar_3r_reference(limits=LIMITS, links=LINKS, n_r=1500, n_b=8192):
    """Area by a polar sweep: p = e^{i q1} Y with Y in S = a1 + (2R set of joints 2, 3), so
    the slice of W at radius r is Theta(r) + [lo1, hi1] on the circle (Theta(r) = angles of
    S at radius r, on n_b points); area = sum r dr |slice|."""
    a1, a2, a3 = links
    (lo1, hi1), lim2, lim3 = limits
    R = a1 + a2 + a3
    dr, db = R / n_r, 2 * PI / n_b
    r = (np.arange(n_r) + 0.5) * dr
    beta = np.arange(n_b) * db
    steps = int(np.floor((hi1 - lo1) / db))
    shift = int(np.round(lo1 / db))
    area = 0.0
    for k in range(0, n_r, 100):
        rr = r[k : k + 100, None]
        theta = two_link_member(rr * np.cos(beta) - a1, rr * np.sin(beta), a2, a3, lim2, lim3)
        if steps >= n_b:
            slice_ = np.repeat(theta.any(axis=1, keepdims=True), n_b, axis=1)
        else:  # alpha in slice iff theta[alpha - q1] for some q1 in [lo1, hi1]
            c = np.concatenate([theta, theta], axis=1).cumsum(axis=1)
            c = np.concatenate([np.zeros((len(rr), 1)), c], axis=1)
            j = np.arange(n_b) + n_b  # window [j - steps, j] of the doubled array
            cnt = c[:, j + 1] - c[:, j - steps]
            slice_ = np.roll(cnt > 0, shift, axis=1)
        area += float((rr[:, 0] * slice_.sum(axis=1)).sum()) * dr * db
    return area


def _sweep_member(P, links, limits, K=2000):
    """Brute force: phi on K points, both 2R branches (can only miss)."""
    a1, a2, a3 = links
    lo = np.array([lim[0] for lim in limits])
    hi = np.array([lim[1] for lim in limits])
    out = np.zeros(len(P), bool)
    for phi in np.linspace(0, 2 * PI, K, endpoint=False):
        wx, wy = P[:, 0] - a3 * np.cos(phi), P[:, 1] - a3 * np.sin(phi)
        c2 = (wx**2 + wy**2 - a1**2 - a2**2) / (2 * a1 * a2)
        for s in (1, -1):
            q2 = s * np.arccos(np.clip(c2, -1, 1))
            q1 = np.arctan2(wy, wx) - np.arctan2(a2 * np.sin(q2), a1 + a2 * np.cos(q2))
            Q = np.stack([q1, q2, phi - q1 - q2], axis=1)
            out |= (np.abs(c2) <= 1) & np.all(lo + np.mod(Q - lo, 2 * PI) <= hi, axis=1)
    return out


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_planar_3r_membership_against_a_phi_sweep_and_fk(seed):
    rng = np.random.default_rng(seed)
    limits = []
    for _ in range(3):
        lo = rng.uniform(-3, 1)
        limits.append((lo, lo + rng.uniform(0.5, 4)))
    robot = _planar_3r(limits)
    test = Planar3RMembership(planar_3r_chain(robot.table))
    P = np.column_stack([rng.uniform(-1.15, 1.15, (6000, 2)), np.zeros(6000)])
    exact = test.reachable(targets(P, np.eye(3)[None]))
    sweep = _sweep_member(P, LINKS, limits)
    assert not np.any(sweep & ~exact)  # the sweep's solutions are found
    assert np.sum(exact & ~sweep) <= 0.002 * len(P)  # the sweep misses only thin slivers
    assert 0.05 < exact.mean() < 0.95
    Q = robot.lower + rng.random((3000, 3)) * (robot.upper - robot.lower)
    assert test.reachable(robot.fk_batch(Q)).all()  # every configuration's tool point


def test_planar_3r_detected_from_geometry_not_name():
    rows = [{"alpha": 0, "a": a, "d": 0.1, "theta": 0.3, "limits": [-1, 1.5]} for a in LINKS]
    assert planar_3r_chain(_robot(rows).table) is not None
    spatial = [dict(r) for r in rows]
    spatial[1]["alpha"] = PI / 2
    assert planar_3r_chain(_robot(spatial).table) is None


@pytest.mark.slow
def test_limited_planar_3r_within_one_percent_and_covered():
    ref = _planar_3r_reference()
    robot = _planar_3r()
    ws = workspace(robot)
    assert ws.refinement is not None and ws.refinement.membership == "planar_3r"
    assert ws.dimension == 2
    assert abs(ws.measure / ref - 1) < 0.01
    assert abs(ws.measure - ref) <= ws.error_estimate
    assert ws.error_estimate < 0.01 * ref
    for seed in range(3):  # coverage at a coarse setting too
        coarse = workspace(robot, samples=2**14, seed=seed)
        assert abs(coarse.measure - ref) <= coarse.error_estimate, seed
        assert coarse.error_estimate < 0.05 * ref


@pytest.mark.slow
def test_full_range_planar_3r_is_the_disk():
    robot = _planar_3r(((-PI, PI),) * 3)
    ws = workspace(robot)
    exact = PI * sum(LINKS) ** 2
    assert ws.refinement.membership == "planar_3r"
    assert abs(ws.measure - exact) <= ws.error_estimate < 0.002 * exact


@pytest.mark.slow
def test_polar_sweep_reference_is_exact_for_a_full_turn_joint_1():
    # full q1: the annulus |a1 - |B'|| .. a1 + |B'|, |B'| = |a2 + a3 e^{i q3}| over q3 in lim3
    lim3 = (0.5, 1.5)
    limits = ((-PI, PI), (-PI, PI), lim3)
    q3 = np.linspace(*lim3, 200001)
    b = np.abs(LINKS[1] + LINKS[2] * np.exp(1j * q3))
    r_min = max(0.0, np.min(np.abs(LINKS[0] - b)))
    exact = PI * ((LINKS[0] + b.max()) ** 2 - r_min**2)
    assert _planar_3r_reference(limits) == pytest.approx(exact, rel=2e-3)


# -- 6-joint arms with a spherical wrist ---------------------------------------------


def _anthropomorphic_6r(q1, q2, q3, d6, wrist=((-PI, PI),) * 3):
    rows = [
        (PI / 2, 0, 0, q1),
        (0, 0.4, 0, q2),
        (PI / 2, 0, 0, q3),
        (-PI / 2, 0, 0.4, wrist[0]),
        (PI / 2, 0, 0, wrist[1]),
        (0, 0, d6, wrist[2]),
    ]
    return _robot(
        [{"alpha": al, "a": a, "d": d, "theta": 0, "limits": list(lim)} for al, a, d, lim in rows]
    )


@pytest.mark.slow
def test_full_range_6r_is_the_ball_and_the_estimate_covers():
    robot = _anthropomorphic_6r((-PI, PI), (-PI, PI), (-PI, PI), 0.1)
    exact = 4 / 3 * PI * 0.9**3  # wrist centres fill the ball 0.8, the tool 0.9
    ws = workspace(robot)
    rf = ws.refinement
    assert rf.membership == "wrist_directions" and rf.directions == 128
    assert abs(ws.measure / exact - 1) < 0.01
    assert abs(ws.measure - exact) <= ws.error_estimate
    for seed in (1, 2):
        coarse = workspace(robot, samples=2**15, seed=seed)
        assert abs(coarse.measure - exact) <= coarse.error_estimate, seed


LIM2, LIM3 = (-0.3, 2.0), (-2.5, 0.5)


def _centre_section(rho, z):
    """Wrist centre (rho, z) in the arm's plane: 0.4 e^{i q2} + 0.4 e^{i (q2 + q3 - pi/2)}."""
    return two_link_member(rho, z, 0.4, 0.4, LIM2, (LIM3[0] - PI / 2, LIM3[1] - PI / 2))


def test_centre_section_formula_matches_forward_kinematics():
    robot = _anthropomorphic_6r((-PI, PI), LIM2, LIM3, 0.0)
    rng = np.random.default_rng(3)
    Q = robot.lower + rng.random((500, 6)) * (robot.upper - robot.lower)
    Q[:, 0] = 0.0
    P = robot.fk_batch(Q)[:, :3, 3]
    c = 0.4 * np.exp(1j * Q[:, 1]) + 0.4 * np.exp(1j * (Q[:, 1] + Q[:, 2] - PI / 2))
    assert np.allclose(P[:, 0], c.real, atol=1e-12) and np.allclose(P[:, 2], c.imag, atol=1e-12)
    assert np.allclose(P[:, 1], 0.0, atol=1e-12)


def _centre_boundary(n):
    """Points on the boundary of the 2R section S: images of the joint box's edges and of
    the critical set (elbow straight or folded), which hold the boundary of the image."""
    lo3, hi3 = LIM3[0] - PI / 2, LIM3[1] - PI / 2
    q2s, q3s = np.linspace(*LIM2, n), np.linspace(lo3, hi3, n)
    curves = [(q2s, np.full(n, lo3)), (q2s, np.full(n, hi3))]
    curves += [(np.full(n, LIM2[0]), q3s), (np.full(n, LIM2[1]), q3s)]
    for crit in (0.0, PI, -PI):
        if lo3 <= crit <= hi3:
            curves.append((q2s, np.full(n, crit)))
    c = np.concatenate([0.4 * np.exp(1j * a) + 0.4 * np.exp(1j * (a + b)) for a, b in curves])
    return np.unique(np.round(np.column_stack([c.real, c.imag]), 12), axis=0)


def _offset_reference(boundary, inside, d, extent, h=2e-3):
    """Volume of the tool set of a full-wrist arm with tool offset d, from its centres.

    The wrist centres fill a solid of revolution Wc (section S in the arm's plane, x
    signed); the tool point p = c + d u with u any direction, so p is reachable iff the
    sphere (p, d) meets Wc, i.e. (Wc connected) min |c - p| <= d <= max |c - p| over Wc.
    For p = (rho, z), p~ = (-rho, z): min = dist to S of p or p~ (0 inside S), max = max
    over S of (rho + |x|)^2 + (z - z_c)^2, a convex function: at a vertex of S's hull.
    ``boundary(n)``: points on S's boundary (n per curve, ~5e-4 m apart: at a distance d
    the nearest one is off by < 2e-7 m) in a k-d tree; V = sum 2 pi rho h^2 over a grid
    of side h on [0, extent] x [-extent, extent].
    """
    from scipy.spatial import ConvexHull, cKDTree

    tree = cKDTree(boundary(4000))
    coarse = boundary(300)
    coarse[:, 0] = np.abs(coarse[:, 0])  # folded to x >= 0
    hull = coarse[ConvexHull(coarse).vertices]  # arcs at 0.015 rad: max off by < 3e-5 m
    rho = np.arange(0, extent, h) + h / 2
    zs = np.arange(-extent, extent, h) + h / 2
    R, Zp = np.meshgrid(rho, zs, indexing="ij")
    P = np.column_stack([R.ravel(), Zp.ravel()])
    M = P * [-1, 1]
    dmin = np.minimum(*(tree.query(X, distance_upper_bound=2 * d)[0] for X in (P, M)))
    dmin[inside(P[:, 0], P[:, 1]) | inside(M[:, 0], M[:, 1])] = 0.0
    near = np.flatnonzero(dmin <= d)
    dmax2 = np.concatenate(
        [
            np.max((Pk[:, :1] + hull[:, 0]) ** 2 + (Pk[:, 1:] - hull[:, 1]) ** 2, axis=1)
            for Pk in np.array_split(P[near], max(1, len(near) // 2048))
        ]
    )
    member = near[dmax2 >= d * d]
    return float(np.sum(2 * PI * P[member, 0])) * h * h


def _offset_6r_reference(d):
    return _offset_reference(_centre_boundary, _centre_section, d, 0.8 + d)


@pytest.mark.slow
def test_limited_6r_with_tool_offset_against_a_section_reference():
    d = 0.15
    robot = _anthropomorphic_6r((-PI, PI), LIM2, LIM3, d)
    ref = _offset_6r_reference(d)
    ws = workspace(robot)
    rf = ws.refinement
    assert ws.chart.kind == "axis" and rf.membership == "wrist_directions"
    assert abs(ws.measure / ref - 1) < 0.01
    assert abs(ws.measure - ref) <= ws.error_estimate
    assert ws.error_estimate < 0.02 * ref


@pytest.mark.slow
def test_6r_tool_at_wrist_centre_is_exact_against_the_half_space_reference():
    # q1 in [-pi/2, pi/2]: V = pi * integral over the section of |r| (as test_refine.py)
    robot = _anthropomorphic_6r((-PI / 2, PI / 2), LIM2, LIM3, 0.0)
    h = 1e-3
    xs = np.arange(-0.8, 0.8, h) + h / 2
    X, Z = np.meshgrid(xs, xs, indexing="ij")
    ref = PI * float(np.sum(np.abs(X) * _centre_section(X, Z))) * h * h
    ws = workspace(robot)
    assert ws.chart.kind == "space" and ws.refinement.membership == "wrist_centre"
    assert abs(ws.measure / ref - 1) < 0.01
    assert abs(ws.measure - ref) <= ws.error_estimate


@pytest.mark.slow
def test_6r_without_spherical_wrist_is_not_refined_by_default():
    import robokin

    robot = robokin.load("ur5")
    ws = workspace(robot, samples=2**14)
    assert ws.refinement is None


# the catalog's Stanford arm: d2 = 0.154, d3 in [0.3, 1.0], d6 = 0.263, full revolute ranges
D2, D3, D6 = 0.154, (0.3, 1.0), 0.263


def _stanford_section(rho, z):
    """Wrist centres c = d2 e_shoulder + d3 u (u normal to the shoulder axis): in (rho, z),
    rho >= d2 and d2^2 + d3lo^2 <= rho^2 + z^2 <= d2^2 + d3hi^2."""
    r2 = rho**2 + z**2
    return (rho >= D2) & (r2 >= D2**2 + D3[0] ** 2) & (r2 <= D2**2 + D3[1] ** 2)


def _stanford_boundary(n):
    out = []
    for d3 in D3:  # the arcs |c| = sqrt(d2^2 + d3^2) with rho >= d2
        r = np.hypot(D2, d3)
        a = np.linspace(-np.arccos(D2 / r), np.arccos(D2 / r), n)
        out.append(np.column_stack([r * np.cos(a), r * np.sin(a)]))
    zs = np.linspace(D3[0], D3[1], n)  # the segment rho = d2, |z| = d3
    out += [np.column_stack([np.full(n, D2), zs]), np.column_stack([np.full(n, D2), -zs])]
    return np.concatenate(out)


@pytest.mark.slow
def test_stanford_catalog_against_its_section_reference():
    import robokin

    robot = robokin.load("stanford")
    ref = _offset_reference(_stanford_boundary, _stanford_section, D6, np.hypot(D2, 1.0) + D6)
    ws = workspace(robot)
    rf = ws.refinement
    assert ws.chart.kind == "axis" and rf.membership == "wrist_directions"
    assert abs(ws.measure / ref - 1) < 0.01
    assert abs(ws.measure - ref) <= ws.error_estimate
    unrefined = workspace(robot, refine="none")
    assert abs(unrefined.measure / ref - 1) > 0.03  # what the refinement fixes


@pytest.mark.slow
def test_sampled_refinement_is_identical_through_the_process_executor():
    from robokin.parallel import LocalExecutor

    robot = _anthropomorphic_6r((-PI, PI), LIM2, LIM3, 0.15)
    here = workspace(robot, samples=2**12, seed=5)
    with LocalExecutor(2) as ex:
        there = workspace(robot, samples=2**12, seed=5, executor=ex)
    assert here.refinement.membership == "wrist_directions"
    assert there.measure == here.measure and there.error_estimate == here.error_estimate


@pytest.mark.slow
def test_wrist_limits_are_honoured_against_numerical_ik():
    from robokin.analysis.ik_oracle import IKOracle
    from robokin.analysis.wrist_membership import wrist_membership

    wrist = ((-1.0, 2.0), (0.3, 1.8), (-PI, PI))
    robot = _anthropomorphic_6r((-1.0, 1.0), LIM2, LIM3, 0.15, wrist)
    full = _anthropomorphic_6r((-1.0, 1.0), LIM2, LIM3, 0.15)
    rng = np.random.default_rng(7)
    test, test_full = wrist_membership(robot.table), wrist_membership(full.table)
    Q = robot.lower + rng.random((400, 6)) * (robot.upper - robot.lower)
    P = robot.fk_batch(Q)[:, :3, 3]
    assert test.reachable(targets(P, np.eye(3)[None]), rng)[:, -1].mean() > 0.97
    X = P.min(axis=0) + rng.random((150, 3)) * (P.max(axis=0) - P.min(axis=0))
    Ts = targets(X, np.eye(3)[None])
    sampled, sampled_full = test.reachable(Ts, rng)[:, -1], test_full.reachable(Ts, rng)[:, -1]
    assert not np.any(sampled & ~sampled_full)  # limits only remove points
    assert sampled.mean() < sampled_full.mean() - 0.02  # and here they do
    numerical = IKOracle(robot, "position", "numerical", restarts=8).reachable(Ts, rng)
    assert np.sum(sampled & ~numerical) <= 2  # numerical IK confirms the hits
    assert np.sum(numerical & ~sampled) <= 0.05 * len(X)  # the sampled test misses little
