"""The numerical IK engines: one signature, one registry (:class:`robokin.registry.Registry`).

Every engine is ``engine(robot, frame, chain, Ts, seeds, mask, opts) -> lm.Raw``:
it solves targets Ts (N, 4, 4) of ``frame`` from seeds (N, nq) on the task's
rows ``mask`` with the options ``opts`` (:class:`robokin.ik.lm.Options`).

- ``numba``: the compiled Levenberg-Marquardt kernel on the chain arrays
  ``chain`` (``pip install 'robokin[fast]'``);
- ``numpy``: the same algorithm vectorised over targets (:mod:`robokin.ik.lm`);
- ``auto``: numba for large batches or a warm cache (:func:`robokin.jit.use_numba`,
  ``IK_WARM_MIN`` / ``IK_COLD_MIN``), else numpy.

A closed chain has no chain arrays (``chain`` is None): :func:`solve_closed_chain`
runs the numpy algorithm over ``robot.fk`` / ``robot.jacobian``, which close the loop.
"""

from __future__ import annotations

from robokin import jit
from robokin.errors import OptionalDependencyError
from robokin.ik import lm
from robokin.ik.evaluate import chain_evaluator, joint_periods, robot_evaluator
from robokin.kinematics import engines as fk_engines
from robokin.registry import Registry


def solve_numba(robot, frame, chain, Ts, seeds, mask, opts) -> lm.Raw:
    """The compiled engine (parallel over targets from ``PARALLEL_MIN`` targets)."""
    if not fk_engines.numba_available():
        raise OptionalDependencyError("numba", "fast", "the compiled IK engine")
    from robokin.ik._lm_numba import PARALLEL_MIN
    from robokin.ik._lm_numba import solve_numba as solve_compiled

    kernel = "solve_parallel" if len(seeds) >= PARALLEL_MIN else "solve_serial"
    jit.announce(jit.IK_KERNELS, kernel, "IK kernel")
    return solve_compiled(chain, Ts, seeds, robot.lower, robot.upper, mask, opts)


def solve_numpy(robot, frame, chain, Ts, seeds, mask, opts) -> lm.Raw:
    """The numpy engine on the chain arrays (revolute joints wrap by 2 pi)."""
    evaluate, period = chain_evaluator(chain, robot.nq), joint_periods(chain, robot.nq)
    return lm.solve(evaluate, Ts, seeds, robot.lower, robot.upper, mask, opts, period)


def solve_closed_chain(robot, frame, chain, Ts, seeds, mask, opts) -> lm.Raw:
    """The numpy algorithm over ``robot.fk`` / ``robot.jacobian`` (no joint wraps)."""
    evaluate = robot_evaluator(robot, frame)
    return lm.solve(evaluate, Ts, seeds, robot.lower, robot.upper, mask, opts, None)


def _auto(rows: int = 1) -> str:
    # every auto batch of numba's size runs the parallel kernel
    fast = jit.use_numba(rows, jit.IK_WARM_MIN, jit.IK_COLD_MIN, jit.IK_KERNELS, "solve_parallel")
    return "numba" if fast and fk_engines.numba_available() else "numpy"


#: The IK engines by name (``engine=`` of :func:`robokin.ik.ik_batch`).
IK_ENGINES: Registry = Registry("IK engine", auto=_auto)
IK_ENGINES.register("numba", solve_numba, lambda: fk_engines.numba_available())
IK_ENGINES.register("numpy", solve_numpy)

__all__ = ["IK_ENGINES", "solve_closed_chain", "solve_numba", "solve_numpy"]
