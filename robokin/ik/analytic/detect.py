"""Which closed form fits an arm: recognised from its geometry, never its name.

The arm is read as joint axis lines at q = 0 (:class:`AxisLines`): from a DH
table (any convention, offsets, fixed rows, base and tool poses), or from a
robot's kinematic model, ``robot.chain(robot.default_frame)``, whatever it was
loaded from (table, calibrated table with Hayati rows, URDF). Then, by joint
count:

- 2: two parallel revolute axes -> ``planar_2r``;
- 3: three parallel revolute axes -> ``planar_3r``; three revolute axes
  through one point -> ``spherical_wrist``; else revolute joints 1, 2 and a
  revolute or prismatic joint 3 placing the tool0 origin by Pieper's
  reduction -> ``elbow_3r``, ``spherical_rrp`` (or ``general_3r``,
  ``general_rrp`` for other axis layouts);
- 6: axes 4, 5, 6 through one point (the wrist centre) and joints 1-3 as
  above -> ``elbow_spherical_wrist`` (the anthropomorphic 6R, the PUMA 560),
  ``stanford``, ``general_spherical_wrist``; axes 2, 3, 4 parallel, axis 1 not,
  axes 5 and 6 meeting -> ``ur_parallel``, axes 5 and 6 skew ->
  ``ur_parallel_skew`` (16 branches); axes 1, 2, 3 parallel, axis 4
  not, axes 5 and 6 meeting -> ``base_parallel``;
- 6, none of these: the same tests on the arm read backwards (tool0 to base,
  :mod:`robokin.ik.analytic.reverse`) -> ``reversed_<structure>``: a
  spherical wrist at the base (axes 1-3 through one point), or axes 1, 2
  meeting with axes 3-5 parallel (a UR type reversed);
- 6, still none, but within 1e-2 of a spherical wrist or a UR type (a
  calibrated arm): ``near_<structure>``, the idealised arm's closed form
  polished on the arm (:mod:`robokin.ik.analytic.nearby`), together with
  the general 6R solver's candidates;
- 6 revolute, none of these: ``general_6r``, every solution (up to 16) by
  Raghavan and Roth's elimination (:mod:`robokin.ik.analytic.general6r`), or
  ``reversed_general_6r`` when its self-check at construction fails on the
  arm but not on the arm read backwards (a special geometry, such as the
  Panda with one of joints 1-3 held); None when both fail.

Anything else (the Panda's 7 joints, a tree, a closed chain, a 6-joint arm
with a prismatic joint and no structure, degenerate layouts) has no solver
here: :func:`solver_for` returns None.
"""

from __future__ import annotations

from robokin.dh.table import DHTable
from robokin.errors import RobokinError
from robokin.ik.analytic.arms import Decoupled, PositionArm
from robokin.ik.analytic.base import AnalyticSolver, Unsolvable
from robokin.ik.analytic.base_parallel import BaseParallel
from robokin.ik.analytic.chain import AxisLines, common_point, parallel
from robokin.ik.analytic.general6r import GeneralSixR
from robokin.ik.analytic.nearby import Nearby, spherical_wrist_nearby, ur_nearby
from robokin.ik.analytic.planar import Planar
from robokin.ik.analytic.reverse import Reversed, reversed_lines
from robokin.ik.analytic.ur import ThreeParallel
from robokin.ik.analytic.ur_skew import ThreeParallelSkew
from robokin.ik.analytic.wrist import SphericalWrist


def solver_for(source) -> AnalyticSolver | None:
    """The closed-form solver of a table or a robot, or None when its structure has none.

    Args:
        source: A DH table (``dh`` or ``mdh``), or a :class:`robokin.kinematics.Robot`
            (loaded from anything: table, calibrated table, URDF), read through
            its kinematic model (``robot.chain(robot.default_frame)``).

    Returns:
        An :class:`AnalyticSolver` (``structure``, ``task``, ``solve``,
        ``solve_batch``), or None.

    """
    if isinstance(source, DHTable):
        name, chain = source.name, AxisLines.from_table(source)
    else:
        name, chain = source.name, lines_of_robot(source)
    return None if chain is None else solver_for_lines(name, chain)


def solver_for_lines(name: str, chain: AxisLines) -> AnalyticSolver | None:
    """The closed-form solver of an arm given as axis lines, or None."""
    solver = _attempt(name, chain)
    if solver is None and chain.n == 6:  # special axes at the base: read the arm backwards
        inner = _attempt(name, reversed_lines(chain))
        if inner is not None:
            solver = Reversed(name, chain, inner)
    if solver is None and chain.n == 6:  # a calibrated arm: near an exact structure
        general = _general(name, chain)
        for ideal in (spherical_wrist_nearby(chain), ur_nearby(chain)):
            inner = None if ideal is None else _attempt(name, ideal)
            if inner is not None:
                return Nearby(name, chain, inner, general)
        return general  # any other 6R arm
    return solver


def solver_like(name: str, chain: AxisLines, structure: str) -> AnalyticSolver | None:
    """The solver of ``structure`` (as solver_for_lines named it) on this arm, tried alone.

    For a family of arms that share a structure (a 7-axis arm with a middle
    joint held at one value after another): the other structures' attempts,
    and a general 6R self-check that fails, are not repeated. Where
    ``structure`` does not fit this arm (a ``near_`` one, a special value),
    :func:`solver_for_lines` decides.
    """
    inner = structure.removeprefix("reversed_")
    lines = reversed_lines(chain) if inner != structure else chain
    try:
        solver = GeneralSixR(name, lines) if inner == "general_6r" else _solver(name, lines)
    except Unsolvable:
        solver = None
    if solver is None or solver.structure != inner:
        return solver_for_lines(name, chain)
    return solver if inner == structure else Reversed(name, chain, solver)


def _general(name: str, chain: AxisLines) -> AnalyticSolver | None:
    """The general 6R solver, on the arm or (its self-check failed) on the arm reversed."""
    if any(chain.prismatic):
        return None
    try:
        return GeneralSixR(name, chain)
    except Unsolvable:  # e.g. the Panda with joint 1 held: the reversed grouping works
        pass
    try:
        return Reversed(name, chain, GeneralSixR(name, reversed_lines(chain)))
    except Unsolvable:
        return None


def _attempt(name: str, chain: AxisLines) -> AnalyticSolver | None:
    try:
        return _solver(name, chain)
    except Unsolvable:
        return None


def lines_of_robot(robot) -> AxisLines | None:
    """The axis lines of a robot's default frame (None: a closed chain, or not serial)."""
    if robot.is_closed_chain:
        return None
    try:
        chain = robot.chain(robot.default_frame)
    except RobokinError:
        return None
    return AxisLines.from_model(chain, robot.lower, robot.upper)


def _all_parallel(chain: AxisLines, idx) -> bool:
    return all(parallel(chain.w[idx[0]], chain.w[i]) for i in idx[1:])


def _solver(name: str, chain: AxisLines) -> AnalyticSolver | None:
    revolute = [not p for p in chain.prismatic]
    n = chain.n
    if n in (2, 3) and all(revolute) and _all_parallel(chain, range(n)):
        return Planar(name, chain)
    if n == 3:
        if all(revolute) and common_point(chain.p, chain.w) is not None:
            return SphericalWrist(name, chain)
        return PositionArm(name, chain)
    if n == 6 and all(revolute[3:]):
        centre = common_point(chain.p[3:], chain.w[3:])
        if centre is not None:
            return Decoupled(name, chain, centre)
        if (
            all(revolute)
            and _all_parallel(chain, (1, 2, 3))
            and not parallel(chain.w[0], chain.w[1])
        ):
            try:
                return ThreeParallel(name, chain)
            except Unsolvable:  # axes 5, 6 skew
                return ThreeParallelSkew(name, chain)
    if n == 6 and all(revolute) and _all_parallel(chain, (0, 1, 2)):
        if not parallel(chain.w[0], chain.w[3]):
            return BaseParallel(name, chain)
    return None
