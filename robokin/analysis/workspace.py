"""The reachable workspace (notes 2.10.1: "przestrzen robocza osiagalna").

The workspace is fixed by the geometry and the joint box q_im <= q_i <= q_iM
and computed from forward kinematics: sample the box, map every sample to the
tool position p(q) with ``robot.fk_batch``, and measure the set of points with
an occupancy grid and Richardson extrapolation (:mod:`robokin.analysis.grid`).

The set is measured in a *chart* that fits the arm:

- ``plane``: every tool position lies in one plane (a planar arm): 2-D
  coordinates in that plane, measure = area [m^2], dimension 2.
- ``axis``: joint 1 is revolute with a full turn (range >= 2 pi): the
  workspace is a solid of revolution about joint 1's axis, so it is measured
  by its (rho, z) section with weight 2 pi rho (Pappus): volume [m^3].
- ``space``: otherwise, a 3-D grid in world coordinates: volume [m^3].

Default settings (2**18 Sobol' samples, 16 samples per occupied cell) land
within 1 % of the exact area/volume of the test arms measured in 2-D charts
(plane, axis); docs/workspace.md tabulates the convergence. Under joint
limits the occupancy estimate is refined at the boundary by a membership
test when the arm's geometry has one (:mod:`robokin.analysis.refine`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from robokin.analysis.grid import Occupancy, resolution_for, richardson, space_measure
from robokin.analysis.sampling import joint_samples

DEFAULT_SAMPLES = 2**18
SAMPLES_PER_CELL = {2: 16.0, 3: 16.0}
CHUNK = 2**16
FULL_TURN = 2.0 * np.pi - 1e-9
#: A space-chart measure whose indicator |R(h) - R(1.5 h)| exceeds this
#: fraction of it is reported unconverged (too few samples).
SPACE_UNCERTAIN = 0.1
REFINE: tuple[str, ...] = ("auto", "analytic", "numerical", "none")


@dataclass
class Chart:
    """Coordinates in which a workspace is measured.

    Attributes:
        kind: ``plane``, ``axis`` or ``space``.
        origin: A point of the plane / of the axis (world, m); zeros for space.
        basis: (3, 3) rows e1, e2, e3: plane axes and normal (plane); e1, e2
            and the axis direction (axis); identity (space).
    """

    kind: str
    origin: np.ndarray = field(default_factory=lambda: np.zeros(3))
    basis: np.ndarray = field(default_factory=lambda: np.eye(3))

    @property
    def dim(self) -> int:
        """Dimension of the chart coordinates."""
        return 3 if self.kind == "space" else 2

    @property
    def labels(self) -> tuple[str, ...]:
        """Axis labels for plots."""
        if self.kind == "space":
            return ("x", "y", "z")
        if self.kind == "axis":
            return ("rho (distance from joint-1 axis)", "z (along joint-1 axis)")
        names = {0: "x", 1: "y", 2: "z"}
        lab = []
        for e in self.basis[:2]:
            k = int(np.argmax(np.abs(e)))
            lab.append(names[k] if abs(abs(e[k]) - 1) < 1e-12 else "in-plane")
        return tuple(lab)

    def to_chart(self, P: np.ndarray) -> np.ndarray:
        """World points (n, 3) to chart coordinates (n, dim)."""
        L = (np.asarray(P) - self.origin) @ self.basis.T
        if self.kind == "plane":
            return L[:, :2]
        if self.kind == "axis":
            return np.column_stack([np.hypot(L[:, 0], L[:, 1]), L[:, 2]])
        return L

    def from_chart(self, X: np.ndarray) -> np.ndarray:
        """Chart coordinates to a world point (for ``axis``: at azimuth 0)."""
        X = np.atleast_2d(X)
        if self.kind == "space":
            L = X
        elif self.kind == "plane":
            L = np.column_stack([X, np.zeros(len(X))])
        else:
            L = np.column_stack([X[:, 0], np.zeros(len(X)), X[:, 1]])
        return self.origin + L @ self.basis


@dataclass
class WorkspaceResult:
    """The reachable workspace of a tool point.

    Attributes:
        samples: Number of joint configurations evaluated.
        dimension: 2 (planar arm, measure = area m^2) or 3 (volume m^3).
        measure: Richardson-extrapolated area or volume.
        bounds: (2, 3) world bounding box [min, max] of the sampled tool points.
        raw_measure: Occupied-cell measure at the resolution h (before extrapolation).
        error_estimate: |R(h) - R(1.5 h)|, an a-posteriori error indicator.
        resolution: Cell side h [m].
        chart: The :class:`Chart` used.
        occupancy: The occupancy grid at h (membership tests, plots).
        method: Joint sampling design.
        seed: Its seed.
        points: A subsample (<= 20000) of tool points in chart coordinates.
        Q: The joint samples (not serialised).
        X: Every tool point in chart coordinates (not serialised).
        world: A subsample (<= 50000) of tool points in world coordinates.
        refinement: The boundary refinement by IK membership, if one was made
            (then ``measure`` and ``error_estimate`` are the refined ones).
        converged: False when the samples were too few to extrapolate: the
            extrapolation came out at or below zero for a set of positive
            measure (the arm's tool point moves in every direction of its
            space), so the fine grid left interior cells empty. ``measure`` is
            then the raw occupied measure and ``error_estimate`` as large. In
            the space chart also when ``error_estimate`` exceeds
            SPACE_UNCERTAIN of ``measure`` (both as computed).
    """

    samples: int
    dimension: int
    measure: float
    bounds: np.ndarray
    raw_measure: float
    error_estimate: float
    resolution: float
    chart: Chart
    occupancy: Occupancy
    method: str
    seed: int | None
    points: np.ndarray
    Q: np.ndarray | None = None
    X: np.ndarray | None = None
    world: np.ndarray | None = None
    refinement: object | None = None
    converged: bool = True

    @property
    def unit(self) -> str:
        """``m^2`` or ``m^3``."""
        return "m^2" if self.dimension == 2 else "m^3"

    def contains(self, P: np.ndarray) -> np.ndarray:
        """Whether world points (n, 3) fall in an occupied cell (resolution h)."""
        return self.occupancy.contains(self.chart.to_chart(np.atleast_2d(P)))

    @property
    def measured_bounds(self) -> np.ndarray:
        """(2, dimension) bounds [min, max] of the measured set, in its own coordinates.

        3-D: the world box (x, y, z). Planar arm: the two in-plane coordinates;
        for a plane spanned by world axes (the usual xy plane) these are the
        world coordinates (x, y), else the chart's in-plane axes e1, e2 measured
        from the foot of the plane's normal through the world origin.
        """
        if self.dimension == 3:
            return self.bounds
        X = self.X if self.X is not None else self.chart.to_chart(self.world)
        return np.vstack([X.min(axis=0), X.max(axis=0)])

    def to_dict(self) -> dict:
        """The contract's JSON object plus the estimator's details."""
        est = {
            "name": "occupancy grid + Richardson extrapolation (h, 2h)",
            "chart": self.chart.kind,
            "resolution": self.resolution,
            "raw_measure": self.raw_measure,
            "error_estimate": self.error_estimate,
            "sampling": self.method,
            "seed": self.seed,
            "converged": self.converged,
        }
        if self.refinement is not None:
            est["name"] = "occupancy grid + boundary refinement by IK membership"
            est["refinement"] = self.refinement.to_dict()
        return {
            "samples": self.samples,
            "dimension": self.dimension,
            "measure": self.measure,
            "bounds": self.measured_bounds.tolist(),
            "bounds_world": self.bounds.tolist(),
            "unit": self.unit,
            "estimator": est,
        }


def tool_positions(
    robot,
    Q: np.ndarray,
    frame: str | None = None,
    offset: np.ndarray | None = None,
    chunk: int = CHUNK,
) -> np.ndarray:
    """Positions (n, 3) of ``frame`` (plus ``R @ offset`` if given) over Q, in chunks."""
    out = np.empty((len(Q), 3))
    for k in range(0, len(Q), chunk):
        T = robot.fk_batch(Q[k : k + chunk], frame=frame)
        out[k : k + chunk] = T[:, :3, 3]
        if offset is not None:
            out[k : k + chunk] += T[:, :3, :3] @ offset
    return out


def plane_chart(P: np.ndarray, tol: float = 1e-9) -> Chart | None:
    """The plane holding every point of P, or None when the points span 3-D."""
    centre = P.mean(axis=0)
    D = P - centre
    sub = D[:: max(1, len(D) // 20000)]
    _, s, Vt = np.linalg.svd(sub, full_matrices=False)
    if len(s) < 3 or s[0] == 0.0:
        return None
    n = Vt[2]
    scale = float(np.max(np.linalg.norm(D, axis=1))) + 1.0
    if np.max(np.abs(D @ n)) > tol * scale:
        return None
    k = int(np.argmax(np.abs(n)))
    if abs(abs(n[k]) - 1.0) < 1e-9:  # a world-axis plane: keep world axes
        n = np.eye(3)[k]
        e1, e2 = np.eye(3)[[i for i in range(3) if i != k]]
    else:
        e1, e2 = Vt[0], np.cross(n, Vt[0])
    origin = np.outer(np.ones(1), centre)[0]
    origin = origin - np.dot(origin, e1) * e1 - np.dot(origin, e2) * e2  # foot on the normal
    return Chart("plane", origin, np.vstack([e1, e2, n]))


def first_axis(robot) -> tuple[np.ndarray, np.ndarray] | None:
    """(point, unit direction) of joint 1's axis if it is revolute, else None."""
    q = 0.5 * (np.asarray(robot.lower) + np.asarray(robot.upper))
    J = robot.jacobian(q, None, "world")
    v, w = J[:3, 0], J[3:, 0]
    nw = np.linalg.norm(w)
    if nw < 1e-9:
        return None
    w = w / nw
    return np.cross(w, v / nw), w  # WORLD: v = c x w at the origin -> c = w x v


def axis_chart(robot) -> Chart | None:
    """The (rho, z) chart about joint 1 when it turns through >= 2 pi, else None."""
    if robot.nq < 1 or robot.upper[0] - robot.lower[0] < FULL_TURN:
        return None
    axis = first_axis(robot)
    if axis is None:
        return None
    c, w = axis
    ref = np.eye(3)[int(np.argmin(np.abs(w)))]
    e1 = ref - np.dot(ref, w) * w
    e1 /= np.linalg.norm(e1)
    if abs(abs(w[2]) - 1.0) < 1e-12:
        e1 = np.array([1.0, 0.0, 0.0])
    return Chart("axis", c, np.vstack([e1, np.cross(w, e1), w]))


def choose_chart(robot, P: np.ndarray, symmetry: bool = True) -> Chart:
    """``plane`` if P is planar, else ``axis`` if allowed and possible, else ``space``."""
    plane = plane_chart(P)
    if plane is not None:
        return plane
    if symmetry:
        chart = axis_chart(robot)
        if chart is not None:
            return chart
    return Chart("space")


def positive_measure(
    robot, Q: np.ndarray, frame: str | None, chart: Chart, probes: int = 8
) -> bool:
    """Whether the tool point sweeps a set of positive area (plane) or volume.

    True when the position Jacobian reaches rank 2 (plane chart) or 3 at one of
    ``probes`` of the samples Q: the tool point then moves in every direction
    of its space there, so its workspace has an interior. A 1-joint arm's arc
    (rank 1) has measure zero, which the extrapolation rightly gives as 0.
    The rows are the LOCAL_WORLD_ALIGNED ones, dp/dq of the tool point (the
    WORLD rows move the point at the world origin: rank 1 for an arm whose
    axes all pass through it).
    """
    need = 2 if chart.kind == "plane" else 3
    for q in Q[:: max(1, len(Q) // probes)][:probes]:
        J = robot.jacobian(q, frame, "local_world_aligned")[:3]
        if np.linalg.matrix_rank(J, tol=1e-9 * max(1.0, float(np.abs(J).max()))) >= need:
            return True
    return False


def measure_points(
    X: np.ndarray,
    dim: int,
    radial: bool,
    samples_per_cell: float | None = None,
    prefix_sampled: bool = True,
) -> tuple[float, float, float, float, Occupancy]:
    """(measure, raw, error indicator, h, occupancy) of chart points X.

    A 3-D (space chart) set is measured in a generic rotated grid, its m(2h)
    on the first eighth of a ``prefix_sampled`` X (:func:`grid.space_measure`);
    the occupancy returned (plots, refinement, ``contains``) stays in chart axes.
    """
    k = SAMPLES_PER_CELL[dim] if samples_per_cell is None else samples_per_cell
    h = resolution_for(X, k, radial)
    R1, m1, occ = richardson(X, h, radial)
    if dim == 3 and not radial:
        R1 = space_measure(X, h, prefix_sampled)
        R15 = space_measure(X, 1.5 * h, prefix_sampled)
    else:
        R15, _, _ = richardson(X, 1.5 * h, radial)
    return max(R1, 0.0), m1, abs(R1 - R15), h, occ


def workspace(
    robot,
    samples: int = DEFAULT_SAMPLES,
    seed: int | None = 0,
    method: str = "sobol",
    frame: str | None = None,
    symmetry: bool = True,
    samples_per_cell: float | None = None,
    refine: str = "auto",
    executor=None,
) -> WorkspaceResult:
    """Sample the joint box and measure the reachable workspace of ``frame``.

    Args:
        robot: A :class:`robokin.kinematics.robot.RobotModel`.
        samples: Number of joint configurations.
        seed: Seed of the sampling design.
        method: ``sobol`` | ``halton`` | ``random`` | ``grid``.
        frame: The frame whose origin is the tool point.
        symmetry: Use the solid-of-revolution chart when joint 1 turns fully.
        samples_per_cell: Resolution control (default 8 in 2-D charts, 16 in 3-D).
        refine: Boundary refinement by a membership test
            (:mod:`robokin.analysis.refine`): ``auto`` (when the geometry
            gives a closed-form test: 3-joint positional arms, planar 2R and
            3R, 6-joint arms with a spherical wrist; every chart),
            ``analytic`` (the same, an error when there is none),
            ``numerical`` (numerical IK, slow: ~ms per query) or ``none``.
        executor: A :class:`robokin.parallel.Executor` for the membership queries.

    Returns:
        A :class:`WorkspaceResult` (area m^2 for a planar arm, else volume m^3).
    """
    if refine not in REFINE:
        from robokin.analysis.sampling import SamplingError

        raise SamplingError(f"unknown refinement {refine!r}; valid: {', '.join(REFINE)}")
    Q = joint_samples(robot, samples, method, seed)
    P = tool_positions(robot, Q, frame)
    chart = choose_chart(robot, P, symmetry)
    X = chart.to_chart(P)
    radial = chart.kind == "axis"
    measure, raw, err, h, occ = measure_points(
        X, chart.dim, radial, samples_per_cell, prefix_sampled=method != "grid"
    )
    # the space chart's m(2h) on a prefix keeps R(h) > 0 when samples are too
    # few, so there an indicator above SPACE_UNCERTAIN of the measure says it
    uncertain = chart.kind == "space" and err > SPACE_UNCERTAIN * measure
    converged = (measure > 0.0 and not uncertain) or not positive_measure(robot, Q, frame, chart)
    if not converged:
        import warnings

        from robokin.errors import RobokinWarning

        if measure > 0.0:
            what = f"(+- {err:.3g}, more than {SPACE_UNCERTAIN:.0%} of {measure:.3g})"
        else:  # 2 m(h) - m(2h) <= 0 for a solid set: the grid is too fine for Q
            measure, err = raw, raw
            what = (
                f"(the grid at h = {h:.3g} m leaves inside cells empty); the raw occupied "
                f"measure {raw:.3g} is given, +- as much"
            )
        warnings.warn(
            f"workspace of {robot.name}: {len(Q)} samples are too few to extrapolate its "
            f"{'area' if chart.kind == 'plane' else 'volume'} {what}: use more samples "
            "(--samples, 4x or more)",
            RobokinWarning,
            stacklevel=2,
        )
    refinement = None
    if refine != "none":
        from robokin.analysis.refine import membership_oracle
        from robokin.analysis.refine import refine as refine_measure

        oracle = membership_oracle(robot, chart, refine)
        if oracle is not None:
            refinement = refine_measure(robot, occ, chart, oracle, seed, executor)
            measure, err = refinement.measure, refinement.error_estimate
    return WorkspaceResult(
        samples=len(Q),
        dimension=2 if chart.kind == "plane" else 3,
        measure=measure,
        bounds=np.vstack([P.min(axis=0), P.max(axis=0)]),
        raw_measure=raw,
        error_estimate=err,
        resolution=h,
        chart=chart,
        occupancy=occ,
        method=method,
        seed=seed,
        points=X[:: max(1, len(X) // 20000)],
        Q=Q,
        X=X,
        world=P[:: max(1, len(P) // 50000)],
        refinement=refinement,
        converged=converged or refinement is not None,
    )


__all__ = [
    "Chart",
    "WorkspaceResult",
    "axis_chart",
    "choose_chart",
    "first_axis",
    "measure_points",
    "plane_chart",
    "tool_positions",
    "workspace",
]
