"""The necessary reach test: never turns a reachable point away, turns far ones away."""

import numpy as np
from parallelogram_reference import LIMIT_CRANK, LIMIT_UPPER, reachable, tool_point
from scipy.spatial import cKDTree

import robokin
from robokin.analysis.reach_bound import reach_bound


def _box_configurations(robot, rng, n):
    """Random q in the joint box, q on its faces (one joint at a limit) and its corners."""
    lo, hi = robot.lower, robot.upper
    inside = rng.uniform(lo, hi, (n, robot.nq))
    faces = rng.uniform(lo, hi, (n, robot.nq))
    joint = rng.integers(0, robot.nq, n)
    at_upper = rng.random(n) < 0.5
    faces[np.arange(n), joint] = np.where(at_upper, hi[joint], lo[joint])
    corners = np.stack(np.meshgrid(*zip(lo, hi, strict=True), indexing="ij"), -1)
    return np.vstack([inside, faces, corners.reshape(-1, robot.nq)])


def test_closed_chain_bound_admits_every_reachable_point_and_rejects_far_ones():
    robot = robokin.load("parallelogram")
    bound = reach_bound(robot, "planar")
    assert bound is not None and 0 < bound.radius < 0.015  # m: tight on a 256 x 256 grid
    rng = np.random.default_rng(0)
    Q = _box_configurations(robot, rng, 2000)
    P = robot.fk_batch(Q)[:, :3, 3]
    assert np.allclose(P[:, :2], tool_point(Q), atol=1e-9)  # the reference model holds
    assert bound.admits(P).all()
    # the workspace densely, from the closed form (1000 x 1000: points ~1 mm apart)
    a = np.linspace(-LIMIT_CRANK, LIMIT_CRANK, 1000)
    b = np.linspace(-LIMIT_UPPER, LIMIT_UPPER, 1000)
    dense = tool_point(np.stack(np.meshgrid(a, b, indexing="ij"), -1).reshape(-1, 2))
    X = rng.uniform([-0.2, -0.3, 0.0], [1.3, 1.2, 0.0], (3000, 3))
    inside = np.array([reachable(p) for p in X])
    distance, _ = cKDTree(dense).query(X[:, :2])
    admitted = bound.admits(X)
    assert inside.sum() > 300 and admitted[inside].all()
    far = distance > 0.02  # more than 2 cm - 1 mm from the workspace
    assert far.sum() > 1000 and not admitted[far].any()


def test_no_bound_where_it_would_not_be_tight():
    assert reach_bound(robokin.load("puma560"), "pose") is None  # 6 joints: 6 nodes per joint
    planar = reach_bound(robokin.load("planar_2r"), "planar")
    assert planar is not None and np.array_equal(planar.axes, [0, 1])
