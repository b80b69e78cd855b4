"""Boundary refinement of a workspace measure by a membership test.

The occupancy grid of forward-kinematics samples (:mod:`robokin.analysis.grid`)
locates the workspace W to within a cell; its error is a boundary layer of
cells that are only partly in W (and, under joint limits, boundary pieces the
samples reach only sparsely). Refinement replaces the guess in that layer by
a measurement with a membership test "is p in W?" (some configuration inside
the joint limits puts the tool at p; the tests are listed below):

- strata: the *band* B = cells within two cells of an occupied cell, minus the
  cells whose whole neighbourhood is occupied; the *interior* I = those cells;
- every band cell gets M uniform points, f_c = hits / M;
- the interior gets one uniform point in each of (a seeded subset of) its cells,
  p_I = hits / n_I (holes in the sampled set are measured, not assumed away);
- |W| ~ h^d sum_B f_c + |I|-measure x p_I: unbiased over B and I, whatever the shape;
- error estimate = 3 sigma + the outer-shell term: sigma^2 = h^2d sum_B
  f'(1 - f') / M + (h^d |I|)^2 p'(1 - p') / n_I with f' = (k + 1) / (M + 2)
  (Laplace, so an all-in or all-out cell still counts), and the shell of cells
  just outside B is tested with one point per cell and bounded by
  3 h^d |S| (hits_S + 1) / n_S. With an exact membership test this is a
  bound on the true error at ~3 sigma confidence.

In the ``axis`` chart (joint 1 turns fully: a solid of revolution) the same
is done in the (rho, z) section, each point tested at azimuth 0 and weighed
2 pi rho, so the sums above carry that weight (cell-centre weights in the
variances).

The membership tests (:func:`membership_oracle`, chosen from the geometry):

- ``analytic``: the closed-form IK of the position (3-joint positional
  arms) or planar (2R) task, :class:`~robokin.analysis.ik_oracle.IKOracle`;
- ``planar_3r``: a planar 3R's exact test over the tool angle
  (:mod:`robokin.analysis.planar_membership`);
- ``wrist_centre``: a spherical-wrist 6-joint arm with tool0 at the centre
  (exact) and ``wrist_directions``: with tool0 offset along axis 6, a test
  over K = 128 sampled tool directions (:mod:`robokin.analysis.wrist_membership`).
  A sampled test only misses, so the measure m(K) is low by a bias b(K)
  that falls like K^-alpha (alpha = 1 when the feasible directions of a
  point at depth e inside the boundary cover an area ~ e; measured 0.7-0.9
  on the test arms at K = 32..512). The test also answers with its first
  K/4 directions, D = m(K) - m(K/4), and b(K) = D / (4^alpha - 1) lies in
  [0, 4 D / 3] for every alpha >= 0.4: the refinement reports the middle,
  m = m(K) + 2 D / 3 (``sampling_bias`` = 2 D / 3), and adds 2 |D| / 3 to the
  error estimate. That term is a model-based estimate, not a proof: its
  coverage is tested against exact references (tests/analysis);
- ``numerical``: numerical IK (slow; can only miss, no bias term: opt-in).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robokin.analysis.ik_oracle import IKOracle, IKUnavailable, targets
from robokin.parallel import LocalExecutor, chunk_seeds, chunk_slices, run_job
from robokin.parallel.robots import robot_from_spec, spec_from_robot
from robokin.registry import Registry

BUDGET = {"analytic": 4.0e5, "numerical": 3.0e4}  # membership queries per refinement
POINTS_PER_CELL = (8, 256)
PAD = 3


@dataclass
class Refinement:
    """A refined measure.

    Attributes:
        measure: Area [m^2] or volume [m^3].
        error_estimate: Bound on |measure - exact| (3 sigma + outer shell
            + the sampled test's bias term).
        sigma: Standard deviation of the estimate.
        band_cells: Number of boundary cells tested.
        interior_cells: Number of interior cells (|I|).
        points_per_cell: M.
        queries: Membership queries (points) made.
        membership: The test (one of :data:`KINDS`).
        h: Cell side [m].
        directions: Tool directions sampled per point (0: an exact test).
        sampling_bias: The sampled test's bias correction 2 (m(K) - m(K/4)) / 3,
            already added to ``measure`` and to ``error_estimate`` [m^2 or m^3]
            (0 for an exact test).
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
    directions: int = 0
    sampling_bias: float = 0.0

    def to_dict(self) -> dict:
        """JSON-ready summary."""
        return dict(self.__dict__)


def membership_task(chart) -> str:
    """IK task of the membership test: ``planar`` in a plane, ``position`` in space."""
    return "planar" if chart.kind == "plane" else "position"


def _ik_test(robot, chart, kind: str):
    """The IK oracle of ``kind`` (``analytic`` or ``numerical``) if it applies."""
    if chart.kind == "plane" and abs(abs(chart.basis[2][2]) - 1.0) > 1e-9:
        return None  # the planar IK task is x, y: the arm's plane must be z = const
    try:
        oracle = IKOracle(robot, membership_task(chart), kind)
    except IKUnavailable:
        return None
    return oracle if oracle.kind == kind else None


def _planar_3r_test(robot, chart, kind: str):
    """The exact planar 3R test, in the arm's plane."""
    from robokin.analysis.planar_membership import Planar3RMembership, planar_3r_chain

    chain = planar_3r_chain(robot.table) if chart.kind == "plane" else None
    try:
        return Planar3RMembership(chain) if chain is not None else None
    except ValueError:
        return None


def _wrist_test(robot, chart, kind: str):
    """The spherical-wrist tests (``wrist_centre``, ``wrist_directions``), in space."""
    from robokin.analysis.wrist_membership import wrist_membership

    test = wrist_membership(robot.table) if chart.kind != "plane" else None
    return test if test is not None and test.kind == kind else None


#: The membership tests, closed forms first: ``build(robot, chart, kind) -> test or None``.
MEMBERSHIP_TESTS: Registry = Registry("membership test")
MEMBERSHIP_TESTS.register("analytic", _ik_test)
MEMBERSHIP_TESTS.register("planar_3r", _planar_3r_test)
MEMBERSHIP_TESTS.register("wrist_centre", _wrist_test)
MEMBERSHIP_TESTS.register("wrist_directions", _wrist_test)
MEMBERSHIP_TESTS.register("numerical", _ik_test)
KINDS: tuple[str, ...] = MEMBERSHIP_TESTS.registered()


def membership_for(robot, chart, kind: str):
    """The membership test ``kind`` for ``robot`` in ``chart``, or None if it does not apply.

    Raises:
        ChoiceError: ``kind`` is not one of :data:`KINDS`.
    """
    return MEMBERSHIP_TESTS.get(kind, source=robot.source)(robot, chart, kind)


def membership_oracle(robot, chart, engine: str = "auto"):
    """The membership test for ``robot`` in ``chart``, or None if none applies.

    ``auto`` and ``analytic`` take the first closed-form test that fits the
    arm's geometry (``analytic``, ``planar_3r``, ``wrist_centre``,
    ``wrist_directions``); ``auto`` gives None when there is none, ``analytic``
    raises. ``numerical`` asks for the numerical IK (1-7 ms per unreachable
    target, so the ~1e4 queries of a refinement take minutes): never chosen
    by ``auto``.

    Raises:
        IKUnavailable: ``analytic`` or ``numerical`` asked for and not available.
    """
    kinds = ("numerical",) if engine == "numerical" else KINDS[:-1]
    for kind in kinds:
        test = membership_for(robot, chart, kind)
        if test is not None:
            return test
    if engine != "auto":
        raise IKUnavailable(
            f"no {engine} membership test for this arm in the {chart.kind} chart",
            source=robot.source,
        )
    return None


def _budget(test) -> float:
    return float(getattr(test, "budget", None) or BUDGET[test.kind])


def _cells_chunk(task) -> tuple[np.ndarray, np.ndarray]:
    """Worker side: per cell of one chunk, (weighted hits, hits) of M uniform points, per level."""
    spec, kind, chart, lows, h, m, seedseq = task
    test = membership_for(robot_from_spec(spec), chart, kind)
    rng = np.random.default_rng(seedseq)
    d = lows.shape[1]
    X = (lows[:, None, :] + h * rng.random((len(lows), m, d))).reshape(-1, d)
    ok = test.reachable(targets(chart.from_chart(X), np.eye(3)[None]), rng)
    ok = np.asarray(ok, bool).reshape(len(X), -1)
    w = _weights(chart, X)[:, None]
    L = ok.shape[1]
    return (w * ok).reshape(len(lows), m, L).sum(axis=1), ok.reshape(len(lows), m, L).sum(axis=1)


def _weights(chart, X: np.ndarray) -> np.ndarray:
    """Measure weight of chart points: 2 pi rho in the axis chart, else 1."""
    return 2.0 * np.pi * np.abs(X[:, 0]) if chart.kind == "axis" else np.ones(len(X))


def _hits(robot, kind, chart, lows, h, m, seed, executor, levels):
    """(weighted hits, hits) per cell (lower corners ``lows``), M points each."""
    slices = chunk_slices(len(lows), m, 2.0e4)
    seeds = chunk_seeds(seed, len(slices))
    spec = spec_from_robot(robot)
    tasks = [(spec, kind, chart, lows[s], h, m, seeds[k]) for k, s in enumerate(slices)]
    parts = run_job(executor, _cells_chunk, tasks, lambda acc, x: acc + [x], [], "workspace")
    if not parts:
        return np.zeros((0, levels)), np.zeros((0, levels))
    return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])


def refine(
    robot,
    occupancy,
    chart,
    oracle,
    seed: int | None = 0,
    executor=None,
) -> Refinement:
    """Refine an occupancy grid's measure at the boundary with a membership test.

    Args:
        robot: The robot.
        occupancy: :class:`~robokin.analysis.grid.Occupancy` of the FK samples
            (plane, axis or space chart).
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
    if chart.kind == "axis":  # rho >= 0: no cells across the axis
        near[: int(round(-origin[0] / h))] = False
    shell = binary_dilation(near, full) & ~near
    if chart.kind == "axis":
        shell[: int(round(-origin[0] / h))] = False
    interior = binary_erosion(occ, full, border_value=0)
    band = near & ~interior
    cell = h**d
    lows_b = origin + np.argwhere(band) * h
    nb = len(lows_b)
    budget = _budget(oracle)
    levels = int(getattr(oracle, "levels", 1))
    m = int(np.clip(budget / max(nb, 1), *POINTS_PER_CELL))
    own = executor is None
    executor = LocalExecutor(1) if own else executor
    ss = np.random.SeedSequence(seed).spawn(4)
    kind = oracle.kind  # workers rebuild the same test
    try:
        s_b, k_b = _hits(robot, kind, chart, lows_b, h, m, ss[0], executor, levels)
        idx_i = np.argwhere(interior)
        n_i_max = int(max(1, budget // 4))
        if len(idx_i) > n_i_max:
            pick = np.random.default_rng(ss[1]).choice(len(idx_i), n_i_max, replace=False)
            idx_i = idx_i[np.sort(pick)]
        s_i, k_i = _hits(robot, kind, chart, origin + idx_i * h, h, 1, ss[2], executor, levels)
        idx_s = np.argwhere(shell)
        _, k_s = _hits(robot, kind, chart, origin + idx_s * h, h, 1, ss[3], executor, levels)
    finally:
        if own:
            executor.close()
    n_int = int(interior.sum())
    n_ip = max(len(idx_i), 1)  # sampled interior cells
    w_b = _weights(chart, lows_b + 0.5 * h)  # cell-centre weights
    w_i = _weights(chart, origin + (np.argwhere(interior) + 0.5) * h)
    w_s = _weights(chart, origin + (idx_s + 0.5) * h)
    # interior: its exact measure W_I (2 pi rho is linear: the centre weight is exact)
    # times the weighted hit fraction of its sampled points (a ratio estimator)
    W_I = cell * float(w_i.sum())
    w_tot = float(_weights(chart, origin + (idx_i + 0.5) * h).sum()) if len(idx_i) else 1.0
    per_level = cell * s_b.sum(axis=0) / m + W_I * s_i.sum(axis=0) / max(w_tot, 1e-300)
    measure, bias = float(per_level[-1]), 0.0
    if levels > 1:  # a sampled test: m(K) is low by b K^-alpha, alpha in [0.4, inf)
        bias = 2.0 * float(per_level[-1] - per_level[0]) / 3.0
        measure += bias
    f = (k_b[:, -1] + 1.0) / (m + 2.0)
    pl = (k_i[:, -1].sum() + 1.0) / (len(k_i) + 2.0)
    var = cell**2 * np.sum(w_b**2 * f * (1 - f)) / m + W_I**2 * pl * (1 - pl) / n_ip
    shell_bound = 3.0 * cell * w_s.sum() * (k_s[:, -1].sum() + 1.0) / max(len(idx_s), 1)
    sigma = float(np.sqrt(max(var, 0.0)))
    queries = int(nb * m + len(k_i) + len(k_s))
    return Refinement(
        measure=measure,
        error_estimate=float(3 * sigma + shell_bound + abs(bias)),
        sigma=sigma,
        band_cells=nb,
        interior_cells=n_int,
        points_per_cell=m,
        queries=queries,
        membership=kind,
        h=h,
        directions=int(getattr(oracle, "directions", 0)),
        sampling_bias=bias,
    )


__all__ = [
    "KINDS",
    "Refinement",
    "membership_for",
    "membership_oracle",
    "membership_task",
    "refine",
]
