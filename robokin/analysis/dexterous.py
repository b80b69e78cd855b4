"""The dexterous workspace (notes 2.10.1: "przestrzen robocza manipulacyjna").

Definition used here: the points the tool point can reach with *every*
orientation the task allows: every in-plane orientation phi for a planar arm,
every orientation R in SO(3) for a spatial arm.

Criterion (exact when its premise holds):

- planar arm whose last joint is revolute with a full turn: the tool point
  moves on a circle of radius r about the last joint's axis, and the tool
  orientation is free once the wrist point w (the axis' trace in the plane) is
  placed. So p is dexterous iff w = p - r (cos phi, sin phi) is reachable by
  the first N-1 joints for every phi: D = {p : circle(p, r) in W_w}, the
  erosion of the wrist set W_w by a circle.
- spatial arm ending in a spherical wrist (the last three axes meet at the
  wrist centre c) with full-turn wrist joints: the wrist gives every R, and
  p = c + R t for the fixed offset t of the tool from c, so
  D = {p : sphere(p, |t|) in W_c}, W_c the reachable set of wrist centres.

Other arms (no full-turn last joint, no spherical wrist, fewer than 6 joints in
space) get no dexterous measure: ``criterion`` says why.

Numerically both sets are occupancy grids at the workspace resolution h; a
candidate cell (a reachable cell) is dexterous when every point of the circle
or sphere about its centre (spacing <= h/2) falls in an occupied wrist cell.
The measure is Richardson-extrapolated over h and 2h; the eroded boundary
moves by O(h^2) (a circle tangent to the wrist set's boundary must fit inside
the occupied band over an arc ~ h long), so the extrapolation uses order 2:
(4 m(h) - m(2h)) / 3. In a (rho, z) chart the sphere becomes, per polar angle,
a segment in rho that is checked cell by cell with prefix sums.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robokin.analysis.grid import Occupancy, grid_origin
from robokin.analysis.workspace import FULL_TURN, Chart, WorkspaceResult, tool_positions

TOL = 1e-7


@dataclass
class DexterousResult:
    """The dexterous workspace.

    Attributes:
        criterion: ``circle`` (planar), ``sphere`` (spherical wrist) or ``none``.
        reason: Why (the premise checked, or why none applies).
        radius: r = |tool point - wrist point| [m].
        measure: Area [m^2] / volume [m^3] (Richardson h, 2h), or None.
        raw_measure: Cell measure at h.
        mask: Boolean mask over the reachable occupancy grid (dexterous cells).
        wrist: Occupancy grid of the wrist points (same chart and h).
    """

    criterion: str
    reason: str
    radius: float | None = None
    measure: float | None = None
    raw_measure: float | None = None
    mask: np.ndarray | None = None
    wrist: Occupancy | None = None

    def to_dict(self) -> dict:
        """JSON-ready summary."""
        return {
            "criterion": self.criterion,
            "reason": self.reason,
            "radius": self.radius,
            "measure": self.measure,
            "raw_measure": self.raw_measure,
        }


def _axis_line(J: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray] | None:
    """(point, unit direction) of joint k's axis from a WORLD Jacobian, None if prismatic."""
    v, w = J[:3, k], J[3:, k]
    n = np.linalg.norm(w)
    if n < 1e-9:
        return None
    return np.cross(w / n, v / n), w / n


def _full_turn(robot, joints) -> bool:
    return all(robot.upper[k] - robot.lower[k] >= FULL_TURN for k in joints)


def wrist_offset(robot, chart: Chart, frame: str | None = None, seed: int = 0):
    """(criterion, reason, t_local): tool -> wrist offset in the tool frame, or None.

    The premise is checked at three seeded random configurations.
    """
    n = robot.nq
    rng = np.random.default_rng(seed)
    qs = robot.lower + rng.random((3, n)) * (robot.upper - robot.lower)
    if chart.kind == "plane":
        if n < 1 or not _full_turn(robot, [n - 1]):
            return "none", "the last joint does not turn a full circle", None
        offsets = []
        for q in qs:
            line = _axis_line(robot.jacobian(q, frame, "world"), n - 1)
            if line is None:
                return "none", "the last joint is not revolute", None
            c, w = line
            T = robot.fk(q, frame)
            p = T[:3, 3]
            foot = c + np.dot(p - c, w) * w  # the circle's centre on the axis
            offsets.append(T[:3, :3].T @ (foot - p))
        reason = "planar arm, last joint revolute with a full turn: circle erosion of the wrist set"
        crit = "circle"
    else:
        if n < 6:
            return "none", f"{n} joints cannot give every orientation in space", None
        if not _full_turn(robot, [n - 3, n - 2, n - 1]):
            return "none", "the wrist joints do not all turn a full circle", None
        offsets = []
        for q in qs:
            J = robot.jacobian(q, frame, "world")
            lines = [_axis_line(J, k) for k in (n - 3, n - 2, n - 1)]
            if any(line is None for line in lines):
                return "none", "the last three joints are not all revolute", None
            A = sum(np.eye(3) - np.outer(w, w) for _, w in lines)
            b = sum((np.eye(3) - np.outer(w, w)) @ c for c, w in lines)
            x = np.linalg.lstsq(A, b, rcond=None)[0]
            miss = max(np.linalg.norm((np.eye(3) - np.outer(w, w)) @ (x - c)) for c, w in lines)
            if miss > TOL:
                return "none", "the last three axes do not meet (no spherical wrist)", None
            T = robot.fk(q, frame)
            offsets.append(T[:3, :3].T @ (x - T[:3, 3]))
        reason = "spherical wrist with full-turn joints: sphere erosion of the wrist-centre set"
        crit = "sphere"
    offsets = np.array(offsets)
    if np.max(np.abs(offsets - offsets[0])) > TOL * (1 + np.abs(offsets).max()):
        return "none", "the tool offset from the wrist point is not constant", None
    return crit, reason, offsets[0]


def _directions(chart: Chart, crit: str, r: float, h: float) -> np.ndarray:
    """World offsets r*u on the circle (in the plane) or the sphere, spacing <= h/2."""
    if r <= 0:
        return np.zeros((1, 3))
    if crit == "circle":
        k = max(8, int(np.ceil(2 * np.pi * r / (0.5 * h))))
        phi = 2 * np.pi * np.arange(k) / k
        return r * (np.outer(np.cos(phi), chart.basis[0]) + np.outer(np.sin(phi), chart.basis[1]))
    k = max(32, int(np.ceil(4 * np.pi * r**2 / (0.5 * h) ** 2)))
    i = np.arange(k) + 0.5
    z = 1 - 2 * i / k
    phi = np.pi * (1 + 5**0.5) * i
    s = np.sqrt(1 - z**2)
    return r * np.column_stack([s * np.cos(phi), s * np.sin(phi), z])


def _eroded(
    cand: Occupancy, wrist: Occupancy, chart: Chart, U: np.ndarray, chunk: int = 4096
) -> np.ndarray:
    """Mask of candidate cells whose centre + every offset in U is a wrist cell."""
    idx = np.argwhere(cand.occupied)
    keep = np.zeros(len(idx), dtype=bool)
    centres = chart.from_chart(cand.origin + (idx + 0.5) * cand.h)
    for k in range(0, len(idx), chunk):
        C = centres[k : k + chunk]
        pts = (C[:, None, :] + U[None, :, :]).reshape(-1, 3)
        ok = wrist.contains(chart.to_chart(pts)).reshape(len(C), len(U))
        keep[k : k + chunk] = ok.all(axis=1)
    mask = np.zeros_like(cand.occupied)
    mask[tuple(idx[keep].T)] = True
    return mask


def _eroded_axis(cand: Occupancy, wrist: Occupancy, r: float) -> np.ndarray:
    """Sphere erosion in a (rho, z) section of solids of revolution.

    The sphere of radius r about (rho, 0, z) meets the section in the union over
    theta of the segments rho' in [|rho - r sin theta|, rho + r sin theta] at
    height z + r cos theta; each must lie in occupied wrist cells (checked with
    prefix sums along rho, so every cell of a segment is tested).
    """
    h = cand.h
    occ = wrist.occupied
    csum = np.concatenate(
        [np.zeros((1, occ.shape[1]), int), np.cumsum(occ.astype(int), axis=0)], axis=0
    )  # rows: rho
    idx = np.argwhere(cand.occupied)
    X = cand.origin + (idx + 0.5) * h
    k = max(8, int(np.ceil(np.pi * r / (0.5 * h))))
    theta = np.pi * np.arange(k + 1) / k
    ok = np.ones(len(idx), dtype=bool)
    for t in theta:
        lo = np.abs(X[:, 0] - r * np.sin(t))
        hi = X[:, 0] + r * np.sin(t)
        z = X[:, 1] + r * np.cos(t)
        i0 = np.floor((lo - wrist.origin[0]) / h).astype(int)
        i1 = np.floor((hi - wrist.origin[0]) / h).astype(int)
        j = np.floor((z - wrist.origin[1]) / h).astype(int)
        inside = (i0 >= 0) & (i1 < occ.shape[0]) & (j >= 0) & (j < occ.shape[1])
        good = np.zeros(len(idx), dtype=bool)
        a, b, c = i0[inside], i1[inside], j[inside]
        # column c of csum along rho: count of occupied cells in rows a..b
        good[inside] = (csum[b + 1, c] - csum[a, c]) == (b - a + 1)
        ok &= good
    mask = np.zeros_like(cand.occupied)
    mask[tuple(idx[ok].T)] = True
    return mask


def dexterous(
    robot,
    ws: WorkspaceResult,
    Q: np.ndarray | None = None,
    frame: str | None = None,
    max_directions: int = 20000,
    method: str = "auto",
    orientations: int = 50,
    executor=None,
) -> DexterousResult:
    """The dexterous workspace of ``robot`` beside its reachable one ``ws``.

    Args:
        robot: The robot.
        ws: Its :func:`~robokin.analysis.workspace.workspace` result.
        Q: The joint samples ``ws`` used (regenerated from ws.method/seed if None).
        frame: The tool frame.
        max_directions: Cap on the circle/sphere discretisation.
        method: Spatial arms: ``ik`` (the definition, by IK over ``orientations``
            sampled orientations: :mod:`robokin.analysis.dexterous_ik`),
            ``erosion`` (the wrist-centre criterion below), or ``auto`` (``ik``
            when the arm has a closed-form pose IK, else ``erosion``). Planar
            arms always use the exact circle criterion.
        orientations: K for ``ik``.
        executor: A :class:`robokin.parallel.Executor` for ``ik``.
    """
    from robokin.analysis.sampling import SamplingError, joint_samples

    if method not in ("auto", "ik", "erosion"):
        raise SamplingError(f"unknown dexterous method {method!r}; valid: auto, ik, erosion")
    if (
        ws.chart.kind != "plane"
        and method != "erosion"
        and (frame or robot.default_frame) == robot.default_frame
    ):
        from robokin.analysis.dexterous_ik import dexterous_by_ik, pose_oracle
        from robokin.analysis.ik_oracle import IKOracle

        # auto: closed form only (speed); ik: the closed form if any, else numerical
        oracle = pose_oracle(robot, "auto") if method == "auto" else IKOracle(robot, "pose")
        if oracle is not None:
            return dexterous_by_ik(robot, ws, oracle, orientations, ws.seed, executor)

    crit, reason, t = wrist_offset(robot, ws.chart, frame)
    if t is None:
        return DexterousResult("none", reason)
    if Q is None:
        Q = ws.Q if ws.Q is not None else joint_samples(robot, ws.samples, ws.method, ws.seed)
    W = ws.chart.to_chart(tool_positions(robot, Q, frame, offset=t))
    r = float(np.linalg.norm(t))
    radial = ws.chart.kind == "axis"
    P = (
        ws.X
        if ws.X is not None and Q is ws.Q
        else ws.chart.to_chart(tool_positions(robot, Q, frame))
    )
    values = []
    for h in (ws.resolution, 2.0 * ws.resolution):
        origin = grid_origin(np.vstack([P, W]), 2.0 * ws.resolution, radial)
        cand = Occupancy.from_points(P, h, origin, radial)
        wrist = Occupancy.from_points(W, h, origin, radial)
        if radial:
            mask = _eroded_axis(cand, wrist, r)
        else:
            U = _directions(ws.chart, crit, r, h)
            U = U[np.linspace(0, len(U) - 1, min(len(U), max_directions)).astype(int)]
            mask = _eroded(cand, wrist, ws.chart, U)
        values.append((cand.measure(mask), mask, wrist, cand))
    (m1, mask, wrist, cand), (m2, _, _, _) = values
    # the eroded boundary moves by O(h^2) (see docs/workspace.md): extrapolate with p = 2
    return DexterousResult(crit, reason, r, max(0.0, (4 * m1 - m2) / 3), m1, mask, wrist)


def planar_3r_dexterous_radii(a1: float, a2: float, a3: float) -> list[tuple[float, float]]:
    """Exact dexterous set of a full-range planar 3R: a union of rings [(r_in, r_out)].

    The wrist (origin of frame 2) reaches the annulus |a1 - a2| <= |w| <= a1 + a2.
    The circle of radius a3 about p (|p| = rho) spans distances
    [|rho - a3|, rho + a3] from the base, so p is dexterous iff
    rho + a3 <= a1 + a2 and |rho - a3| >= |a1 - a2|, i.e.
    rho in [a3 + |a1-a2|, a1 + a2 - a3]  or  rho in [0, a3 - |a1-a2|] (and <= a1+a2-a3).
    """
    r_min, r_max = abs(a1 - a2), a1 + a2
    rings = []
    outer = r_max - a3
    if a3 + r_min <= outer:
        rings.append((a3 + r_min, outer))
    inner_top = min(a3 - r_min, outer)
    if inner_top >= 0:
        rings.append((0.0, inner_top))
    return rings


__all__ = ["DexterousResult", "dexterous", "planar_3r_dexterous_radii", "wrist_offset"]
