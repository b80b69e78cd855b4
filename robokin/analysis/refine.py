"""Boundary refinement of a workspace measure by an exact membership test.

The occupancy grid of forward-kinematics samples (:mod:`robokin.analysis.grid`)
locates the workspace W to within a cell; its error is a boundary layer of
cells that are only partly in W (and, under joint limits, boundary pieces the
samples reach only sparsely). Refinement replaces the guess in that layer by
a measurement with an exact membership test "is p in W?" (IK inside the joint
limits, :class:`robokin.analysis.ik_oracle.IKOracle`, task ``position`` for a
spatial arm, ``planar`` for a planar one):

- strata: the *band* B = cells within two cells of an occupied cell, minus the
  cells whose whole neighbourhood is occupied; the *interior* I = those cells;
- every band cell gets M uniform points, f_c = hits / M;
- the interior gets one uniform point in each of (a seeded subset of) its cells,
  p_I = hits / n_I (holes in the sampled set are measured, not assumed away);
- |W| ~ h^d (sum_B f_c + |I| p_I): unbiased over B and I, whatever the shape;
- error estimate = 3 sigma + the outer-shell term: sigma^2 = h^2d sum_B
  f'(1 - f') / M + (h^d |I|)^2 p'(1 - p') / n_I with f' = (k + 1) / (M + 2)
  (Laplace, so an all-in or all-out cell still counts), and the shell of cells
  just outside B is tested with one point per cell and bounded by
  3 h^d |S| (hits_S + 1) / n_S. The membership test being exact, this is a
  bound on the true error at ~3 sigma confidence.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robokin.analysis.ik_oracle import IKOracle, IKUnavailable, targets
from robokin.parallel import LocalExecutor, chunk_seeds, chunk_slices, run_job
from robokin.parallel.robots import robot_from_spec, spec_from_robot

BUDGET = {"analytic": 4.0e5, "numerical": 3.0e4}  # membership queries per refinement
POINTS_PER_CELL = (8, 256)
PAD = 3


@dataclass
class Refinement:
    """A refined measure.

    Attributes:
        measure: Area [m^2] or volume [m^3].
        error_estimate: Bound on |measure - exact| (3 sigma + outer shell).
        sigma: Standard deviation of the estimate.
        band_cells: Number of boundary cells tested.
        interior_cells: Number of interior cells (|I|).
        points_per_cell: M.
        queries: Membership queries made.
        membership: ``analytic`` or ``numerical`` (the IK engine).
        h: Cell side [m].
    """

    measure: float
    error_estimate: float
    sigma: float
    band_cells: int
    interior_cells: int
    points_per_cell: int
    queries: int
    membership: str
    h: float

    def to_dict(self) -> dict:
        """JSON-ready summary."""
        return dict(self.__dict__)


def membership_task(chart) -> str:
    """IK task of the membership test: ``planar`` in a plane, ``position`` in space."""
    return "planar" if chart.kind == "plane" else "position"


def membership_oracle(robot, chart, engine: str = "auto") -> IKOracle | None:
    """The membership test for ``robot`` in ``chart``, or None if IK cannot answer.

    ``auto`` takes the closed form when the arm has one for the task, and
    nothing otherwise: the numerical solver spends 1-7 ms per query (an
    unreachable target runs to its iteration limit), so the ~1e4 queries of a
    refinement take minutes. ``numerical`` asks for it explicitly.
    """
    if chart.kind == "axis":
        return None
    if chart.kind == "plane" and abs(abs(chart.basis[2][2]) - 1.0) > 1e-9:
        return None  # the planar task is x, y: the arm's plane must be z = const
    try:
        oracle = IKOracle(robot, membership_task(chart), engine)
    except IKUnavailable:
        if engine != "auto":
            raise
        return None
    if engine == "auto" and oracle.kind == "numerical":
        return None
    return oracle


def _cells_chunk(task) -> np.ndarray:
    """Worker side: hits per cell of M uniform points in each cell of one chunk."""
    spec, engine, chart, lows, h, m, seedseq = task
    robot = robot_from_spec(spec)
    oracle = IKOracle(robot, membership_task(chart), engine)
    rng = np.random.default_rng(seedseq)
    X = (lows[:, None, :] + h * rng.random((len(lows), m, lows.shape[1]))).reshape(
        -1, lows.shape[1]
    )
    P = chart.from_chart(X)
    ok = oracle.reachable(targets(P, np.eye(3)[None]), rng)
    return ok.reshape(len(lows), m).sum(axis=1)


def _hits(robot, engine, chart, lows, h, m, seed, executor) -> np.ndarray:
    """Hits per cell (lower corners ``lows``), M points each, through the executor."""
    slices = chunk_slices(len(lows), m, 2.0e4)
    seeds = chunk_seeds(seed, len(slices))
    spec = spec_from_robot(robot)
    tasks = [(spec, engine, chart, lows[s], h, m, seeds[k]) for k, s in enumerate(slices)]
    parts = run_job(executor, _cells_chunk, tasks, lambda acc, x: acc + [x], [], "workspace")
    return np.concatenate(parts) if parts else np.zeros(0, int)


def refine(
    robot,
    occupancy,
    chart,
    oracle: IKOracle,
    seed: int | None = 0,
    executor=None,
) -> Refinement:
    """Refine an occupancy grid's measure at the boundary with ``oracle``.

    Args:
        robot: The robot.
        occupancy: :class:`~robokin.analysis.grid.Occupancy` of the FK samples
            (plane or space chart, not radial).
        chart: Its :class:`~robokin.analysis.workspace.Chart`.
        oracle: The membership test (:func:`membership_oracle`).
        seed: Seed of the test points.
        executor: A :class:`robokin.parallel.Executor` (default: in-process).

    Returns:
        A :class:`Refinement`.
    """
    from scipy.ndimage import binary_dilation, binary_erosion

    h, d = occupancy.h, occupancy.occupied.ndim
    occ = np.pad(occupancy.occupied, PAD)
    origin = occupancy.origin - PAD * h
    full = np.ones((3,) * d, bool)
    near = binary_dilation(occ, full, iterations=2)
    shell = binary_dilation(near, full) & ~near
    interior = binary_erosion(occ, full, border_value=0)
    band = near & ~interior
    cell = h**d
    lows_b = origin + np.argwhere(band) * h
    nb = len(lows_b)
    budget = BUDGET[oracle.kind]
    m = int(np.clip(budget / max(nb, 1), *POINTS_PER_CELL))
    own = executor is None
    executor = LocalExecutor(1) if own else executor
    ss = np.random.SeedSequence(seed).spawn(4)
    eng = oracle.kind  # workers rebuild the same engine
    try:
        k_b = _hits(robot, eng, chart, lows_b, h, m, ss[0], executor)
        idx_i = np.argwhere(interior)
        n_i_max = int(max(1, budget // 4))
        if len(idx_i) > n_i_max:
            pick = np.random.default_rng(ss[1]).choice(len(idx_i), n_i_max, replace=False)
            idx_i = idx_i[np.sort(pick)]
        k_i = _hits(robot, eng, chart, origin + idx_i * h, h, 1, ss[2], executor)
        idx_s = np.argwhere(shell)
        k_s = _hits(robot, eng, chart, origin + idx_s * h, h, 1, ss[3], executor)
    finally:
        if own:
            executor.close()
    n_int = int(interior.sum())
    p_i = k_i.sum() / max(len(k_i), 1)
    measure = cell * (k_b.sum() / m + n_int * p_i)
    f = (k_b + 1.0) / (m + 2.0)
    pl = (k_i.sum() + 1.0) / (len(k_i) + 2.0)
    var = cell**2 * np.sum(f * (1 - f)) / m + (cell * n_int) ** 2 * pl * (1 - pl) / max(len(k_i), 1)
    shell_bound = 3.0 * cell * len(idx_s) * (k_s.sum() + 1.0) / max(len(idx_s), 1)
    sigma = float(np.sqrt(var))
    queries = int(nb * m + len(k_i) + len(k_s))
    return Refinement(
        float(measure), float(3 * sigma + shell_bound), sigma, nb, n_int, m, queries, oracle.kind, h
    )


__all__ = ["Refinement", "membership_oracle", "membership_task", "refine"]
