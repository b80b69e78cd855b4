"""Which closed form fits a table: recognised from its geometry, never its name.

The table is read as joint axes at q = 0 (:class:`Chain`, any convention,
offsets, fixed rows, base and tool poses). Then, by joint count:

- 2: two parallel revolute axes -> ``planar_2r``;
- 3: three parallel revolute axes -> ``planar_3r``; three revolute axes
  through one point -> ``spherical_wrist``; else revolute joints 1, 2 and a
  revolute or prismatic joint 3 placing the tool0 origin by Pieper's
  reduction -> ``elbow_3r``, ``spherical_rrp`` (or ``general_3r``,
  ``general_rrp`` for other axis layouts);
- 6: axes 4, 5, 6 through one point (the wrist centre) and joints 1-3 as
  above -> ``elbow_spherical_wrist`` (the anthropomorphic 6R, the PUMA 560),
  ``stanford``, ``general_spherical_wrist``; axes 2, 3, 4 parallel, axis 1 not,
  axes 5 and 6 meeting -> ``ur_parallel``.

Anything else (the Panda's 7 joints, a tree, a closed chain, degenerate
layouts) has no solver here: :func:`solver_for` returns None.
"""

from __future__ import annotations

from robokin.dh.table import DHTable
from robokin.ik.analytic.arms import Decoupled, PositionArm
from robokin.ik.analytic.base import AnalyticSolver, Unsolvable
from robokin.ik.analytic.chain import Chain, common_point, parallel
from robokin.ik.analytic.planar import Planar
from robokin.ik.analytic.ur import ThreeParallel
from robokin.ik.analytic.wrist import SphericalWrist


def solver_for(table: DHTable) -> AnalyticSolver | None:
    """The closed-form solver of a table, or None when its structure has none.

    Args:
        table: A DH table (``dh`` or ``mdh``).

    Returns:
        An :class:`AnalyticSolver` (``structure``, ``task``, ``solve``,
        ``solve_batch``), or None.

    """
    chain = Chain.from_table(table)
    if chain is None:
        return None
    try:
        return _solver(table, chain)
    except Unsolvable:
        return None


def _all_parallel(chain: Chain, idx) -> bool:
    return all(parallel(chain.w[idx[0]], chain.w[i]) for i in idx[1:])


def _solver(table: DHTable, chain: Chain) -> AnalyticSolver | None:
    revolute = [not p for p in chain.prismatic]
    n = chain.n
    if n in (2, 3) and all(revolute) and _all_parallel(chain, range(n)):
        return Planar(table, chain)
    if n == 3:
        if all(revolute) and common_point(chain.p, chain.w) is not None:
            return SphericalWrist(table, chain)
        return PositionArm(table, chain)
    if n == 6 and all(revolute[3:]):
        centre = common_point(chain.p[3:], chain.w[3:])
        if centre is not None:
            return Decoupled(table, chain, centre)
        if (
            all(revolute)
            and _all_parallel(chain, (1, 2, 3))
            and not parallel(chain.w[0], chain.w[1])
        ):
            return ThreeParallel(table, chain)
    return None
