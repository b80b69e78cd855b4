"""The public IK entry points: ``ik_batch`` (the one algorithm) and ``ik`` (N = 1).

Engines, chosen by name (``engine=``):

- ``numba``: the compiled Levenberg-Marquardt kernel, parallel over targets,
  on the chain arrays of ``robot.chain(frame)`` (``pip install 'robokin[fast]'``);
- ``numpy``: the same algorithm vectorised over targets (:mod:`robokin.ik.lm`);
- ``auto``: numba for large batches or a warm cache (:func:`robokin.jit.use_numba`,
  ``IK_WARM_MIN`` / ``IK_COLD_MIN``), else numpy (no compilation for a few targets).

Closed chains (no chain arrays: passive joints) always run the numpy engine
over ``robot.fk`` / ``robot.jacobian``, which solve the loop closure.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from robokin.ik import lm
from robokin.ik.engines import IK_ENGINES, solve_closed_chain
from robokin.ik.evaluate import chain_evaluator, robot_evaluator
from robokin.ik.nullspace import refine_toward
from robokin.ik.result import IKBatchResult, IKResult
from robokin.ik.target import TargetError, check_seeds, check_solver_counts, check_targets
from robokin.kinematics.task import task_mask

ENGINES: tuple[str, ...] = IK_ENGINES.names()
#: Iterations of the correction after each null-space step (no restarts).
CORRECTION_ITERATIONS = 30


def _engine(robot, frame: str, engine: str, rows: int = 1):
    """(name, chain or None) of the engine that will run."""
    IK_ENGINES.check(engine, source=robot.source, where="engine")
    if robot.is_closed_chain:  # closed chain: fk/jacobian close the loop
        return "robot", None
    return IK_ENGINES.resolve(engine, rows=rows), robot.chain(frame)


def run_engine(robot, frame, name, chain, Ts, seeds, mask, opts) -> lm.Raw:
    """Run one engine on targets Ts (N, 4, 4) from seeds (N, nq)."""
    solve = solve_closed_chain if chain is None else IK_ENGINES.get(name)
    return solve(robot, frame, chain, Ts, seeds, mask, opts)


def ik_batch(
    robot,
    Ts,
    frame: str | None = None,
    q0=None,
    task: str = "pose",
    *,
    tol_position: float = 1e-6,
    tol_orientation: float = 1e-6,
    max_iterations: int = 30,
    restarts: int = 100,
    seed: int = 0,
    q_preferred=None,
    engine: str = "auto",
) -> IKBatchResult:
    """Solve the IK of ``frame`` for many targets.

    Args:
        robot: A :class:`robokin.kinematics.robot.RobotModel`.
        Ts: Targets (N, 4, 4) (or one (4, 4)): poses of ``frame`` in base_link [m].
        frame: The frame (None: ``robot.default_frame``, tool0 for robokin's models).
        q0: Seeds (nq,) or (N, nq), SI; default mid-limits.
        task: ``pose``, ``position``, ``planar``, ``planar_pose`` or a comma list
            of x,y,z,wx,wy,wz (as for ``redundancy``).
        tol_position: Success tolerance [m] on the task's position rows.
        tol_orientation: Success tolerance [rad] on its orientation rows.
        max_iterations: Iterations per attempt before a restart.
        restarts: Random restarts (inside the limits) after the seed fails.
        seed: Seed of the restart draws (per target, reproducible).
        q_preferred: Optional preferred q (nq,) or (N, nq): for a redundant
            task, solved targets are then moved toward it in the null space of
            the task (the task stays within the tolerances).
        engine: ``auto``, ``numba`` or ``numpy``.

    Returns:
        An :class:`IKBatchResult`; unreachable targets are reported as not
        solved, with the best q found and its errors (nothing raises).

    Raises:
        TargetError: Malformed targets or seeds.
        TaskError: Unknown task.
        FrameNotFound: Unknown frame.
        ChoiceError: Unknown engine.

    """
    Ts = check_targets(Ts, source=robot.source)
    frame = robot.default_frame if frame is None else frame
    robot.frame_id(frame)
    mask = task_mask(task)
    N = len(Ts)
    lower, upper = robot.lower, robot.upper
    seeds = check_seeds(q0, N, lower, upper, source=robot.source)
    check_solver_counts(robot.source, restarts=restarts, max_iterations=max_iterations, seed=seed)
    opts = lm.Options(
        float(tol_position), float(tol_orientation), int(max_iterations), int(restarts), int(seed)
    )
    name, chain = _engine(robot, frame, engine, N)
    raw = run_engine(robot, frame, name, chain, Ts, seeds, mask, opts)
    if q_preferred is not None:
        preferred = check_seeds(q_preferred, N, lower, upper, source=robot.source)

        quick = replace(opts, restarts=0, max_iterations=CORRECTION_ITERATIONS)

        def correct(Ts_, seeds_):
            return run_engine(robot, frame, name, chain, Ts_, seeds_, mask, quick)

        evaluate = chain_evaluator(chain, robot.nq) if chain is not None else None
        evaluate = evaluate or robot_evaluator(robot, frame)
        raw = refine_toward(raw, preferred, Ts, mask, evaluate, correct, lower, upper)
    return IKBatchResult(
        raw.success, raw.q, raw.position_error, raw.orientation_error, raw.iterations, frame, task
    )


def ik(robot, T, frame: str | None = None, q0=None, task: str = "pose", **options) -> IKResult:
    """Solve the IK of ``frame`` for one target T (4, 4): :func:`ik_batch` with N = 1.

    ``q0`` is (nq,); the keyword options are those of :func:`ik_batch`.
    """
    try:
        shape = np.shape(T)
    except ValueError:  # ragged nested lists
        shape = None
    if shape != (4, 4):
        raise TargetError(f"a target is a (4, 4) matrix, got shape {shape}", source=robot.source)
    for name in ("q0", "q_preferred"):
        value = q0 if name == "q0" else options.get(name)
        if value is not None and np.ndim(value) != 1:
            raise TargetError(f"{name} must be ({robot.nq},)", source=robot.source, where=name)
    Ts = T[None] if isinstance(T, np.ndarray) else [T]
    return ik_batch(robot, Ts, frame, q0, task, **options)[0]
