"""Dexterous workspace of a spatial arm from its definition: every orientation reachable.

A point p is dexterous when tool0 reaches (R, p) inside the joint limits for
every R in SO(3). Here SO(3) is represented by K orientations spread over it
(:func:`robokin.analysis.orientations.spatial_orientations`), and a cell of
the workspace grid is dexterous when the IK (closed form if the arm has one)
reaches its centre in all K of them. In the axis chart (joint 1 turns fully)
the set is a solid of revolution (the orientation set is only a sample, the
dexterous set is invariant), so the (rho, z) section is tested at azimuth 0
and weighted 2 pi rho.

Two stages keep it cheap: every reachable cell is tried with the first few
orientations, and only the survivors with the rest.

Errors, both documented in docs/workspace.md: K orientations can only miss a
failing orientation, so the set is over-estimated by the points that fail only
between samples (it shrinks towards the truth as K grows); the cell-centre
classification adds an O(h) boundary error of either sign.
"""

from __future__ import annotations

import numpy as np

from robokin.analysis.dexterous import DexterousResult
from robokin.analysis.grid import Occupancy
from robokin.analysis.ik_oracle import IKOracle, IKUnavailable
from robokin.analysis.orientations import rotations, spatial_orientations
from robokin.analysis.reachability import orientation_counts
from robokin.parallel import LocalExecutor, chunk_seeds, chunk_slices, run_job
from robokin.parallel.robots import spec_from_robot

DEFAULT_ORIENTATIONS = 50
FIRST_STAGE = 6


def pose_oracle(robot, engine: str = "auto") -> IKOracle | None:
    """The pose IK for the definition, or None (``auto``: closed form only: speed)."""
    try:
        oracle = IKOracle(robot, "pose", engine)
    except IKUnavailable:
        if engine != "auto":
            raise
        return None
    if engine == "auto" and oracle.kind != "analytic":
        return None
    return oracle


def _all_reached(robot, engine, P, R, seed, executor) -> np.ndarray:
    """(n,) True where every rotation of R is reached at P (n, 3)."""
    slices = chunk_slices(len(P), len(R), 2.0e4)
    seeds = chunk_seeds(seed, len(slices))
    spec = spec_from_robot(robot)
    tasks = [
        (spec, "pose", engine, 4, np.arange(s.start, s.stop), P[s], R, seeds[k])
        for k, s in enumerate(slices)
    ]
    parts = run_job(executor, orientation_counts, tasks, lambda a, x: a + [x[1]], [], "dexterous")
    counts = np.concatenate(parts) if parts else np.zeros(0, int)
    return counts == len(R)


def dexterous_by_ik(
    robot,
    ws,
    oracle: IKOracle,
    orientations: int = DEFAULT_ORIENTATIONS,
    seed: int | None = 0,
    executor=None,
    coarsen: int = 2,
) -> DexterousResult:
    """Dexterous cells of ``ws``'s grid: centres reached in all K orientations.

    Args:
        robot: The robot.
        ws: Its :class:`~robokin.analysis.workspace.WorkspaceResult` (axis or
            space chart).
        oracle: The pose IK (:func:`pose_oracle`).
        orientations: K.
        seed: Orientation set's seed.
        executor: A :class:`robokin.parallel.Executor` (default: in-process).
        coarsen: Test cells ``coarsen`` times the workspace cell (cost / 4 per
            factor 2 in a section); the mask is mapped back onto the fine grid
            and cut to its reachable cells.
    """
    fine = ws.occupancy
    radial = ws.chart.kind == "axis"
    if ws.X is not None and coarsen > 1:  # cells coarsen x the workspace grid's, same origin
        occ = Occupancy.from_points(ws.X, coarsen * fine.h, fine.origin, radial)
    else:
        occ, coarsen = fine, 1
    idx = np.argwhere(occ.occupied)
    P = ws.chart.from_chart(occ.origin + (idx + 0.5) * occ.h)
    R = rotations(spatial_orientations(int(orientations), seed))
    first = min(FIRST_STAGE, len(R))
    own = executor is None
    executor = LocalExecutor(1) if own else executor
    ss = np.random.SeedSequence(seed).spawn(2)
    try:
        keep = _all_reached(robot, oracle.kind, P, R[:first], ss[0], executor)
        if first < len(R) and keep.any():
            sub = np.flatnonzero(keep)
            keep[sub] = _all_reached(robot, oracle.kind, P[sub], R[first:], ss[1], executor)
    finally:
        if own:
            executor.close()
    coarse = np.zeros_like(occ.occupied)
    coarse[tuple(idx[keep].T)] = True
    up = coarse
    for axis in range(coarse.ndim):
        up = np.repeat(up, coarsen, axis=axis)
    mask = np.zeros_like(fine.occupied)
    common = tuple(slice(0, min(a, b)) for a, b in zip(up.shape, mask.shape, strict=True))
    mask[common] = up[common]
    mask &= fine.occupied
    m = fine.measure(mask)
    reason = (
        f"definition: all {len(R)} sampled orientations reached by {oracle.kind} IK "
        "inside the limits at the cell centre"
    )
    return DexterousResult("ik", reason, None, m, m, mask, None)


__all__ = ["DEFAULT_ORIENTATIONS", "dexterous_by_ik", "pose_oracle"]
