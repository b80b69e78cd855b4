"""``ik_all``: every solution inside the limits, from a closed-form solver.

The solver comes from :func:`robokin.ik.analytic.solver_for` (detected from the
axis lines of the kinematic model, ``robot.chain(frame)``, whatever it was
loaded from: table, calibrated table or URDF; never from the name). It solves
its arm's natural task ``s.task`` (``pose``, ``position``, ``planar``,
``planar_pose`` or an orientation-only list). For a requested task:

- every coordinate of ``s.task`` is requested (the same task or a larger
  one): solve on ``s.task`` and keep the solutions whose pose matches the
  target on the requested task's coordinates within MATCH_TOL;
- the request leaves a coordinate of ``s.task`` free (e.g. ``position`` on a
  6R arm whose closed form is for ``pose``): the solutions form a continuum,
  and :class:`robokin.NotSupported` is raised (use :func:`robokin.ik.ik`).

The result is distinct configurations: one q per branch, the 2 pi copies of
a revolute angle inside limits wider than 2 pi merged into one (the copy
nearest ``q0`` when given, else the copy in [-pi, pi] when the limits allow
it, else the one nearest the middle of the limits); ``copies=True`` lists
every copy. It is a :class:`Solutions`, a plain list of q arrays that also
carries ``labels``, the branch name of each solution where the structure
defines one (``right-up-noflip``; see :mod:`robokin.ik.analytic.labels`).
"""

from __future__ import annotations

import warnings
import weakref

import numpy as np

from robokin import jit
from robokin.errors import ChoiceError, NotSupported, RobokinError
from robokin.ik.target import check_targets, error_norms
from robokin.kinematics.task import task_error_from_poses, task_mask, task_rows

#: Largest position [m] / orientation [rad] error of a kept closed-form solution.
MATCH_TOL = 1e-9
#: Revolute angles [rad] (mod 2 pi) and prismatic values [m] closer than this are one solution.
SAME_TOL = 1e-7
TWO_PI = 2.0 * np.pi


class Solutions(list):
    """The solutions, a list of q (nq,) arrays, with a label per solution.

    Attributes:
        labels: Per solution, its branch label (``"right-up-noflip"``, ``"up"``)
            or None where the structure names no branches. The compiled single
            call (``robot.ik_all(T)``) names them when ``labels`` is first read
            (about 1 us of the call's 10 otherwise), for the solutions in the
            list then.
        structure: The closed form's structure (``ur_parallel``, ...).

    List operations that build a new list (slicing, ``+``) return a plain list.
    """

    __slots__ = ("_labels", "_labeller", "structure")

    def __init__(self, qs=(), labels=None, structure: str = ""):
        super().__init__(qs)
        self._labels = list(labels) if labels is not None else [None] * len(self)
        self._labeller = None
        self.structure = structure

    @property
    def labels(self) -> list:
        """Per solution, its branch label or None (see the class)."""
        if self._labels is None:
            self._labels, self._labeller = self._labeller(self), None
        return self._labels

    @labels.setter
    def labels(self, value) -> None:
        self._labels, self._labeller = list(value), None

    def __reduce__(self):  # copies and pickles carry the labels, never the labeller
        return (Solutions, (list(self), self.labels, self.structure))


_SOLVERS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def solver_of(robot):
    """The closed-form solver of ``robot`` (None: no closed form), built once per robot."""
    try:
        return _SOLVERS[robot]
    except (KeyError, TypeError):
        pass
    solver = _build_solver(robot)
    try:
        _SOLVERS[robot] = solver
    except TypeError:  # not weak-referenceable: built per call
        pass
    return solver


def _build_solver(robot):
    if robot.is_closed_chain:
        return None
    try:
        from robokin.ik.analytic import solver_for
    except ModuleNotFoundError as err:  # the closed-form package is not installed
        if err.name != "robokin.ik.analytic":
            raise
        return None
    return solver_for(robot)


def ik_all(
    robot,
    T,
    frame: str | None = None,
    task: str = "pose",
    *,
    q0=None,
    copies: bool = False,
    free: dict | None = None,
    engine: str = "auto",
) -> Solutions:
    """Every solution q (nq,) inside the limits that puts ``frame`` at T on ``task``.

    Args:
        robot: A :class:`robokin.kinematics.Robot`.
        T: Target (4, 4) pose of ``frame`` in base_link [m].
        frame: None or the robot's default frame (tool0).
        task: As for :func:`robokin.ik.ik`.
        q0: Optional (nq,) configuration [rad, m]: each solution takes its 2 pi
            copy nearest q0, and the solutions are sorted by distance to q0.
        copies: List every 2 pi copy inside the limits, not one per configuration.
        free: ``{j: value}``: hold joint j (0-based index into q) at ``value``
            [rad or m] and solve for the others (IKFast's free joint: a 7-axis
            arm such as the Panda becomes a 6-axis one, so a caller can sweep
            its redundancy); the solutions have q[j] == value exactly.
        engine: ``auto`` (the compiled kernel when numba's cache of it is warm:
            :mod:`robokin.ik.analytic.compiled`) or ``numpy`` (never numba: a
            one-shot command, where importing numba would cost more).

    Returns:
        A :class:`Solutions` (possibly empty: unreachable), one q per
        configuration, with ``labels``; a continuum (an aligned wrist) gives
        one representative per branch.

    Raises:
        NotSupported: No closed form for this robot, another frame, or a task
            that leaves a continuum of solutions.
        TargetError: Malformed T.
        TaskError: Unknown task.
        JointError: q0 of the wrong length or not finite.
        ChoiceError: Unknown engine.

    """
    if engine not in ("auto", "numpy"):
        raise ChoiceError(
            f"unknown ik_all engine {engine!r}; valid: auto, numpy",
            source=robot.source,
            where="engine",
        )
    if engine == "numpy":  # no kernel anywhere below: solver build, checks, labels
        with jit.numpy_only():
            return _ik_all(robot, T, frame, task, q0, copies, free, fast=False)
    return _ik_all(robot, T, frame, task, q0, copies, free, fast=True)


def _ik_all(robot, T, frame, task, q0, copies, free, fast: bool) -> Solutions:
    """:func:`ik_all` on the checked engine (``fast``: kernels allowed)."""
    if fast and free is None and not copies and (frame is None or frame == robot.default_frame):
        answer = _compiled_ik_all(robot, T, task, q0)
        if answer is not None:
            return answer
    mask = task_mask(task)
    Ts = check_targets(T, source=robot.source)
    if np.ndim(T) != 2:
        raise NotSupported("ik_all takes one (4, 4) target", source=robot.source)
    if q0 is not None:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            q0 = robot.check_q(q0, strict=False)
    if frame is not None and frame != robot.default_frame:
        robot.frame_id(frame)
        raise NotSupported(
            f"closed-form IK is for the default frame {robot.default_frame!r}, not {frame!r}",
            source=robot.source,
        )
    solver, fixed, move = solver_of(robot), None, None
    if free is not None:  # the arm with joint j held solves the target moved: L T R
        from robokin.ik.free_joint import held_solver

        solver, fixed, move = held_solver(robot, free)
    if solver is None:
        raise NotSupported(
            "no closed-form inverse kinematics for this arm's geometry; use robot.ik",
            source=robot.source,
        )
    free = set(task_rows(solver.task)) - set(task_rows(task))
    if free:
        raise NotSupported(
            f"task {task!r} leaves coordinates of the closed form's task {solver.task!r} free "
            "(a continuum of solutions); use robot.ik",
            source=robot.source,
        )
    from robokin.ik.analytic.base import angle_copies
    from robokin.ik.analytic.labels import labels as branch_labels

    revolute, lower, upper = joint_ranges(robot)
    if fixed is not None:  # the held joint keeps its value, no copies of it
        revolute[fixed[0]] = False
    if hasattr(solver, "solve_batch"):  # one copy per branch
        # numpy: the solver's own vectorised pass (solve_batch takes the kernel when warm)
        Tm = Ts[:1] if move is None else move[0] @ Ts[:1] @ move[1]
        Qb, ok = solver.solve_batch(Tm) if fast else solver.solve_chunk(Tm)
        Q = Qb[0][ok[0]]
        if fixed is not None:
            Q = np.insert(Q, fixed[0], fixed[1], axis=1)
    else:
        Q = np.array(solver.solve(Ts[0]), dtype=float).reshape(-1, robot.nq)
    Q = distinct(revolute, Q)
    if len(Q):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            poses = _poses(robot, Q, fast)
        pe, oe = error_norms(
            task_error_from_poses(poses, np.broadcast_to(Ts[0], poses.shape)), mask
        )
        inside = np.all((Q >= robot.lower - 1e-12) & (Q <= robot.upper + 1e-12), axis=1)
        Q = Q[(pe <= MATCH_TOL) & (oe <= MATCH_TOL) & inside]
    own = Q if fixed is None else np.delete(Q, fixed[0], axis=1)  # the solver's joints
    names = branch_labels(solver, own) if hasattr(solver, "chain") else [None] * len(Q)
    out, labels = [], []
    if copies:
        for q, name in zip(Q, names, strict=True):
            choices = angle_copies(q, lower, upper, revolute)
            out.extend(choices)
            labels.extend([name] * len(choices))
    else:
        out, labels = list(representatives(revolute, lower, upper, Q, q0)), list(names)
    if q0 is not None and out:
        order = np.argsort([float(np.linalg.norm(q - q0)) for q in out], kind="stable")
        out, labels = [out[k] for k in order], [labels[k] for k in order]
    return Solutions(out, labels, solver.structure)


#: [compiled_for] once the kernel's cache was found warm (it stays warm), else empty
_READY: list = []


def single_call(robot):
    """``robot``'s entry ``one(T, q0=None)`` -> Solutions | None for one target on the kernel.

    Built once per robot (kept with its solver) and called by ``robot.ik_all``
    for every target: the kernel checks T (a None sends the call to the numpy
    path, which raises the error) and returns ik_all's answer for ``task=pose``
    on the default frame. None: numba's cache of the kernel is not warm (no
    compilation for one call: asked again next time); False: no kernel for
    this arm (no closed form, or a structure the kernel does not cover).
    """
    if not _READY:
        from robokin.ik.analytic.compiled import ONE, compiled_for, ready

        if not ready(1, ONE):
            return None
        _READY.append(compiled_for)
    solver = solver_of(robot)
    fast = None if solver is None else _READY[0](solver, robot)
    if fast is None:
        return _nearby_call(solver, robot)
    try:
        return fast.one
    except AttributeError:
        fast.one = fast.single(_maker(solver.structure))
        return fast.one


def _nearby_call(solver, robot):
    """A calibrated arm's single call (:mod:`robokin.ik.analytic.nearby_single`), None, False."""
    if solver is None or not solver.structure.startswith("near_"):
        return False
    try:
        return _NEARBY_CALLS[solver]
    except KeyError:
        pass
    from robokin.ik.analytic import nearby_single

    one = nearby_single.single(solver, robot, _maker(solver.structure))
    if one is not None:  # None: a cache is cold (asked again)
        _NEARBY_CALLS[solver] = one
    return one


#: A calibrated arm's single call, per solver (built once)
_NEARBY_CALLS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _maker(structure: str):
    """make(Q, labeller) -> Solutions(Q's rows, structure=structure), labelled when read.

    Q: the solutions (n, nq) (its rows, views, are the q); ``labeller(solutions)``
    gives the labels the first time ``labels`` is read; no copies of __init__.
    """
    new = list.__new__

    def make(qs: np.ndarray, labeller) -> Solutions:
        out = new(Solutions)
        out += qs
        out._labels, out._labeller, out.structure = None, labeller, structure
        return out

    return make


def _compiled_ik_all(robot, T, task, q0) -> Solutions | None:
    """``ik_all`` of one target on the compiled kernel, or None (the numpy path answers).

    None when numba's cache of the kernel is not warm (no compilation for one
    call), the structure has no kernel, or anything needs the numpy path's
    checks and messages (a malformed T, q0 or task).
    """
    one = single_call(robot)
    if not one:
        return None
    if task != "pose":
        try:
            if not np.all(task_mask(task)):  # the kernel checks every pose row
                return None
        except RobokinError:
            return None
    if q0 is not None:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                q0 = np.array(robot.check_q(q0, strict=False), dtype=np.float64)
        except RobokinError:
            return None
    return one(T, q0)


def _poses(robot, Q: np.ndarray, fast: bool) -> np.ndarray:
    """FK (S, 4, 4) of the default frame at Q (S, nq), for ik_all's check on the robot.

    ``robot.fk_batch`` on numpy, or (``fast`` and its cache warm) the same chain
    arrays through the compiled serial FK: ~0.3 ms less per call, its checks and
    warnings (solutions are finite and inside the limits) skipped.
    """
    from robokin.kinematics import engines

    kernel = "fk_chain_serial"
    if not (fast and jit.use_numba(len(Q), 1, 1 << 62, jit.FK_KERNELS, kernel)):
        return robot.fk_batch(Q, robot.default_frame, engine="numpy")
    c = robot.chain(robot.default_frame)  # an open serial chain: its columns are q's
    out, free = np.empty((len(Q), 4, 4)), np.full(robot.nq, np.inf)
    Q = np.ascontiguousarray(Q, dtype=float)
    engines.numba_kernels().fk_chain_serial(
        Q, c.R, c.p, c.kind, c.axis, c.column, c.R_frame, c.p_frame, -free, free, out
    )
    return out


def joint_ranges(robot) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(revolute (nq,) bool, lower, upper); an unbounded revolute joint gets [-pi, pi]."""
    from robokin.kinematics.tree import PRISMATIC

    chain = robot.chain(robot.default_frame)
    revolute = np.ones(robot.nq, dtype=bool)
    revolute[chain.column[chain.kind == PRISMATIC]] = False
    lower, upper = robot.lower, robot.upper
    unbounded = revolute & ~(np.isfinite(lower) & np.isfinite(upper))
    return revolute, np.where(unbounded, -np.pi, lower), np.where(unbounded, np.pi, upper)


def distinct(revolute: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """The rows of Q (S, nq) that are distinct configurations (revolute angles mod 2 pi)."""
    d = Q[:, None] - Q[None]  # every pair at once, then the first of each group kept
    d = np.where(revolute, np.mod(d + np.pi, TWO_PI) - np.pi, d)
    same = np.all(np.abs(d) < SAME_TOL, axis=-1).tolist()
    keep: list[int] = []
    for i in range(len(Q)):
        if not any(same[i][k] for k in keep):
            keep.append(i)
    return Q[keep].reshape(-1, Q.shape[-1])


def representatives(revolute, lower, upper, Q: np.ndarray, q0) -> np.ndarray:
    """The 2 pi copy of each row of Q (S, nq) inside the limits nearest q0, else in [-pi, pi].

    Joint by joint (the criteria are sums over joints): each revolute angle
    takes, among its copies q_i + 2 pi k inside [lower_i, upper_i], the one
    nearest q0_i, or else one in [-pi, pi] nearest the middle of the limits,
    or else the one nearest the middle. Every joint at once: (S, J, K) arrays
    over the rows, the joints with limits wider than 2 pi and the copies k.
    """
    out = np.array(Q, dtype=float).reshape(-1, len(lower))
    cols = np.flatnonzero(revolute & (upper - lower > TWO_PI))
    if not len(cols) or not len(out):
        return out
    q, lo, hi = out[:, cols], lower[cols][:, None], upper[cols][:, None]
    k0 = np.ceil((lo[:, 0] - 1e-10 - q) / TWO_PI)[..., None]
    k1 = np.floor((hi[:, 0] + 1e-10 - q) / TWO_PI)[..., None]
    k = np.arange(k0.min(), k1.max() + 1)  # the copies, k ascending (ties: the first)
    inside = (k >= k0) & (k <= k1)  # (S, J, K); every (row, joint) has one (width > 2 pi)
    c = np.clip(q[..., None] + TWO_PI * k, lo, hi)
    if q0 is not None:
        key = np.where(inside, np.abs(c - np.asarray(q0)[cols][:, None]), np.inf)
    else:  # first a copy in [-pi, pi], then the one nearest the middle
        prefer = inside & (np.abs(c) <= np.pi + 1e-12)
        pool = np.where(np.any(prefer, axis=-1, keepdims=True), prefer, inside)
        key = np.where(pool, np.abs(c - 0.5 * (lo + hi)), np.inf)
    out[:, cols] = np.take_along_axis(c, np.argmin(key, axis=-1)[..., None], axis=-1)[..., 0]
    return out
