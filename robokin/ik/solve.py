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

import math
import struct
import weakref
from dataclasses import replace

import numpy as np

from robokin import jit
from robokin.errors import RobokinError
from robokin.ik import lm
from robokin.ik import restarts as _restarts
from robokin.ik.engines import IK_ENGINES, solve_closed_chain
from robokin.ik.evaluate import chain_evaluator, joint_periods, robot_evaluator
from robokin.ik.nullspace import refine_toward
from robokin.ik.result import IKBatchResult, IKResult
from robokin.ik.target import (
    ORTHONORMAL_TOL,
    TargetError,
    as_one_target,
    check_seeds,
    check_solver_counts,
    check_targets,
)
from robokin.kinematics import engines as _engines
from robokin.kinematics.task import task_mask
from robokin.limits import MAX_TARGET_COORDINATE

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
    if N == 0:  # as fk_batch: no targets, empty results
        if q_preferred is not None:
            check_seeds(q_preferred, N, lower, upper, source=robot.source)
        empty = np.zeros(0)
        return IKBatchResult(
            np.zeros(0, bool), seeds, empty, empty.copy(), np.zeros(0, int), frame, task
        )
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

    ``q0`` is (nq,); the keyword options are those of :func:`ik_batch`. With
    the numba kernel's cache warm, one call goes straight to the serial kernel
    on arguments cached per robot, frame and task (:mod:`robokin.ik.single`):
    the same algorithm and result as the batch with N = 1.
    """
    result = _fast_ik(robot, T, frame, q0, task, options)
    if result is not None:
        return result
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


# ---------------------------------------------------------------- one call, compiled

#: The options :func:`_fast_ik` passes on (any other goes through :func:`ik_batch`).
_FAST_OPTIONS = frozenset(("tol_position", "tol_orientation", "max_iterations", "restarts", "seed"))
_DEFAULTS = lm.Options()
_MASK64 = 0xFFFFFFFFFFFFFFFF
_DEFAULT_SETTINGS = (
    _DEFAULTS.tol_position, _DEFAULTS.tol_orientation, _DEFAULTS.max_iterations,
    _DEFAULTS.restarts, np.uint64((_DEFAULTS.seed * 0x9E3779B97F4A7C15) & _MASK64),
)  # fmt: skip
_ARGS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
_WARM = [False]


class _Cached:
    """The serial kernel's constant arguments for one robot, frame and task."""

    __slots__ = ("chain", "limits", "lower", "upper", "mask", "mid", "params", "frame", "task")

    def __init__(self, robot, frame: str, task: str):
        from robokin.ik._lm_numba import _params

        c = robot.chain(frame)
        lower, upper = robot.lower, robot.upper
        box_lo, box_hi = _restarts.sampling_box(lower, upper)
        # the types solve_numba passes (one compiled specialisation serves both)
        self.chain = (c.R, c.p, c.kind, c.axis, c.column, c.R_frame, c.p_frame)
        self.limits = (lower, upper, box_lo, box_hi, joint_periods(c, robot.nq))
        self.lower, self.upper, self.params = lower, upper, _params()
        self.mask = np.asarray(task_mask(task), dtype=np.int64)
        self.mid = check_seeds(None, 1, lower, upper)
        self.frame, self.task = frame, task


def _rigid(T) -> np.ndarray | None:
    """T as a (1, 4, 4) float64 array when it passes every check of check_targets, else None."""
    T = as_one_target(T)
    if T is None:
        return None
    v = T.ravel().tolist()
    if not all(map(math.isfinite, v)) or v[12:] != [0.0, 0.0, 0.0, 1.0]:
        return None
    if max(abs(v[3]), abs(v[7]), abs(v[11])) > MAX_TARGET_COORDINATE:
        return None
    c = (v[0:12:4], v[1:12:4], v[2:12:4])  # the columns of R
    for i in range(3):
        for k in range(i, 3):
            d = c[i][0] * c[k][0] + c[i][1] * c[k][1] + c[i][2] * c[k][2]
            if abs(d - (i == k)) > ORTHONORMAL_TOL:
                return None
    x, y, z = c
    det = (
        x[0] * (y[1] * z[2] - y[2] * z[1])
        - y[0] * (x[1] * z[2] - x[2] * z[1])
        + z[0] * (x[1] * y[2] - x[2] * y[1])
    )
    if det < 0:
        return None
    return T[None]


def _settings(robot, options: dict) -> tuple | None:
    """The kernel's settings tuple (as solve_numba builds it), or None: ik_batch reports."""
    try:
        counts = {k: v for k, v in options.items() if k not in ("tol_position", "tol_orientation")}
        check_solver_counts(robot.source, **counts)
        o = replace(_DEFAULTS, **options)
        tol_p, tol_o = float(o.tol_position), float(o.tol_orientation)
    except (RobokinError, TypeError, ValueError):
        return None
    base = np.uint64((int(o.seed) * _restarts.GOLDEN) & _MASK64)
    return (tol_p, tol_o, int(o.max_iterations), int(o.restarts), base)


def target_key(T: np.ndarray) -> np.ndarray:
    """(1,) uint64: :func:`robokin.ik.restarts.target_keys` of one target T (4, 4), in Python ints.

    The same splitmix64 hash of the 12 numbers of T's top rows, without numpy's
    per-call cost on 12 numbers (about 25 small array operations).
    """
    acc = 0
    words = struct.unpack("=12Q", T[:3].tobytes())
    for j, word in enumerate(words, start=1):
        acc ^= (_mix64((word + j * _restarts.GOLDEN) & _MASK64) * _restarts.K_JOINT) & _MASK64
    return np.array([_mix64(acc)], dtype=np.uint64)


def _mix64(z: int) -> int:
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & _MASK64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & _MASK64
    return z ^ (z >> 31)


def _fast_ik(robot, T, frame, q0, task, options) -> IKResult | None:
    """One solve on the serial kernel, or None: then ik_batch answers.

    None for a cold cache, a closed chain, a null-space goal, another engine,
    or an input whose error ik_batch reports.
    """
    if options and not _FAST_OPTIONS.issuperset(options):
        engine = options.get("engine", "auto")
        if engine not in ("auto", "numba") or not _FAST_OPTIONS.issuperset(
            k for k in options if k != "engine"
        ):
            return None
        options = {k: v for k, v in options.items() if k != "engine"}
    if not _WARM[0]:
        # auto's choice for one target (solve_parallel's cache, as _engine asks), and
        # the kernel that runs it warm too: no compilation
        if not jit.use_numba(1, jit.IK_WARM_MIN, jit.IK_COLD_MIN, jit.IK_KERNELS, "solve_parallel"):
            return None
        if not jit.cache_warm(jit.IK_KERNELS, "solve_serial"):
            return None
        if not _engines.numba_available():
            return None
        _WARM[0] = True
    frame = robot.default_frame if frame is None else frame
    try:
        per_robot = _ARGS[robot]
    except KeyError:
        per_robot = _ARGS.setdefault(robot, {})
    except TypeError:  # not weak-referenceable
        return None
    cached = per_robot.get((frame, task))
    if cached is None:
        if robot.is_closed_chain or frame not in robot.frame_names:
            return None
        try:
            cached = _Cached(robot, frame, task)
        except RobokinError:  # an unknown task, or a frame off the chain: ik_batch says so
            return None
        per_robot[(frame, task)] = cached
    Ts = _rigid(T)
    if Ts is None:
        return None
    if q0 is None:
        seeds = cached.mid
    else:
        if np.ndim(q0) != 1:
            return None
        try:
            seeds = check_seeds(q0, 1, cached.lower, cached.upper)
        except RobokinError:
            return None
        seeds.setflags(write=False)  # as the mid-limits seeds: one compiled type
    settings = _DEFAULT_SETTINGS
    if options:
        settings = _settings(robot, options)
        if settings is None:
            return None
    from robokin.ik._lm_numba import solve_serial

    n = robot.nq
    Q, PE, OE = np.empty((1, n)), np.empty(1), np.empty(1)
    IT, OK = np.empty(1, dtype=np.int64), np.empty(1, dtype=np.bool_)
    index = target_key(Ts[0])
    c = cached
    solve_serial(
        c.chain, Ts, seeds, c.limits, c.mask, settings, index, c.params, (Q, PE, OE, IT, OK)
    )
    return IKResult(bool(OK[0]), Q[0], float(PE[0]), float(OE[0]), int(IT[0]), frame, task)
