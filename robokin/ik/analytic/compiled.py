"""The compiled path of the closed forms: one target (``ik_all``) or a batch, one kernel call.

:func:`compiled_for` packs a solver's geometry once into the arrays of
:mod:`robokin.ik.analytic._compiled_kernels` (``ur_parallel``,
``elbow_spherical_wrist``, ``stanford`` and ``general_spherical_wrist`` with
axes 1, 2 meeting or parallel; None for the other structures, whose numpy
solvers answer). :class:`CompiledClosedForm` then gives

- :meth:`~CompiledClosedForm.solve_batch`: what
  :meth:`AnalyticSolver.solve_batch <robokin.ik.analytic.base.AnalyticSolver.solve_batch>`
  returns, the same arithmetic compiled;
- :meth:`~CompiledClosedForm.ik_all`: what :func:`robokin.ik.all_solutions.ik_all`
  returns for one target (distinct configurations, labels, q0's copies and order).

No silent compilation (:mod:`robokin.jit`): :func:`ready` is True only when
numba's cache of the kernel is warm, or for a batch of at least ``COLD_MIN``
targets (after the one-line compile notice). ``python -m robokin.precompile``
fills the cache. This module imports without numba; the kernel module (and
its layout constants) is imported only once :func:`ready` said it may run.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from robokin import jit
from robokin.ik.analytic import base, subproblems
from robokin.limits import MAX_TARGET_COORDINATE

KERNELS = jit.CLOSED_FORM_KERNELS
ENTRY = "solve_closed_form"
#: The single call's entry (one target, scratch from the caller, one int back).
ONE = "solve_one"
#: The branch labels of given solutions (read lazily by the single call's result).
LABEL_ROWS = "label_rows"
#: A cold kernel is compiled for a batch of at least this many targets (its compilation
#: took 45-80 s on the loaded 2-core machine; the numpy solvers do ~1e5 targets/s).
COLD_MIN = 200_000
#: Labels by branch index shoulder_right * 4 + elbow_up * 2 + noflip.
LABELS = tuple(
    f"{s}-{e}-{w}" for s in ("left", "right") for e in ("down", "up") for w in ("flip", "noflip")
)


def ready(rows: int, entry: str = ENTRY) -> bool:
    """Whether the compiled ``entry`` may run a job of ``rows`` targets now (no silent compile)."""
    return jit.use_numba(rows, 1, COLD_MIN, KERNELS, entry)


_KERNEL: dict = {}


def kernel(entry: str = ENTRY):
    """The compiled ``entry`` (imports numba; announces a cold compilation once)."""
    try:
        return _KERNEL[entry]
    except KeyError:
        jit.announce(KERNELS, entry, "closed-form IK kernel")
        from robokin.ik.analytic import _compiled_kernels

        return _KERNEL.setdefault(entry, getattr(_compiled_kernels, entry))


class CompiledClosedForm:
    """One solver's geometry packed for the kernel.

    Attributes:
        solver: The numpy solver it mirrors.
        F: float64 constants (tolerances, axis lines, limits, the structure's).
        flags: int64 flags (structure, joint kinds).
        labelled: Whether the structure names its branches.

    """

    def __init__(self, solver, F: np.ndarray, flags: np.ndarray):
        self.solver, self.F, self.flags = solver, F, flags
        self.labelled = bool(flags[1])
        self._q0 = np.zeros(6)
        self._labels = LABELS if self.labelled else (None,) * len(LABELS)
        from robokin.ik.analytic import _compiled_kernels as L

        self._info = L.INFO_SIZE
        self._ok = slice(L.INFO_OK, L.INFO_OK + L.BRANCHES)
        self._scratch_size = L.SCRATCH

    def solve_batch(self, Ts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """As ``solver.solve_batch`` for checked targets Ts (N, 4, 4) (C order, float64)."""
        N = len(Ts)
        Q, R, info = (
            np.empty((N, 8, 6)),
            np.empty((1, 8, 6)),
            np.empty((N, self._info), dtype=np.int64),
        )
        S = np.empty(self._scratch_size)
        kernel()(Ts, self.F, self.flags, self._q0, 0, S, Q, R, info)
        return Q, info[:, self._ok].astype(bool)

    def ik_all(self, T: np.ndarray, q0: np.ndarray | None):
        """(solutions, labels) of one target T (4, 4), or None: T fails a check.

        T is a writeable C-order float64 (4, 4) array, q0 a float64 (6,) one or None.
        """
        return self.single(lambda qs, labeller: (list(qs), labeller(qs)))(T, q0)

    def single(self, make):
        """The one-target entry ``one(T, q0=None)``: ``make(Q, labeller)``, or None.

        None when T is not a (4, 4) array of numbers or fails a check of
        :func:`robokin.ik.target.check_targets` (the caller's full path then
        raises the error). q0 is None or a checked float64 (6,) array. Built
        once per ``make`` by the caller and kept (``robot.ik_all``'s per-call
        path): everything it needs is bound here, nothing is looked up per call.
        The kernel (``solve_one``, called on its compiled entry:
        :func:`robokin.jit.direct_entry`; T is checked here to be the float64
        C-order (4, 4) array it takes; the GIL is held, so the one buffer of
        constants and scratch serves every thread) answers the count n, Q is a
        new (n, 6) array of the solutions (make takes its rows as the q), and
        ``labeller(qs)`` names the branches of solutions qs when asked
        (:meth:`labeller`).
        """
        from robokin.ik.analytic import _compiled_kernels as L

        B = np.empty(L.B_SIZE)  # the kernel's buffer: F, flags, scratch (see solve_one)
        B[: L.B_FLAGS] = self.F
        B[L.B_FLAGS : L.B_INT].view(np.int64)[:] = self.flags
        B[L.B_KEEP : L.B_OK].view(np.int64)[:] = 1  # keep's task mask (its first 8 are set)
        zero, labeller = self._q0, self.labeller()
        call = jit.direct_entry(kernel(ONE), np.eye(4), B, zero, 1, np.empty((8, 6)))
        float64, ndarray, empty = np.dtype("float64"), np.ndarray, np.empty
        as_one_target = _target().as_one_target

        def one(T, q0=None):
            if not (
                type(T) is ndarray
                and T.dtype is float64
                and T.shape == (4, 4)
                and T.flags.c_contiguous
            ):  # the entry's exact argument type (read-only is fine: T is only read)
                T = as_one_target(T)
                if T is None:
                    return None
            R = empty((8, 6))  # the solutions returned: a new array per call
            if q0 is None:
                n = call(T, B, zero, 1, R)
            else:
                n = call(T, B, q0, 2, R)
            return None if n < 0 else make(R[:n], labeller)

        return one

    def labeller(self):
        """``labeller(qs)``: the branch labels of solutions qs (a list of (6,) q).

        On the kernel (``label_rows``) when its cache is warm, else on the
        numpy labels (:func:`robokin.ik.analytic.labels.labels`); None each for
        a structure without branch names.
        """
        if not self.labelled:
            return lambda qs: [None] * len(qs)
        names, F, flags = self._labels, self.F, self.flags
        if ready(1, LABEL_ROWS):
            rows = kernel(LABEL_ROWS)

            def labeller(qs):
                Q = np.array(qs, dtype=np.float64).reshape(len(qs), 6)
                lab = np.empty(len(Q), dtype=np.int64)
                rows(Q, F, flags, lab)
                return [names[k] for k in lab.tolist()]

            return labeller
        from robokin.ik.analytic.labels import labels

        solver = self.solver
        return lambda qs: labels(solver, np.array(qs, dtype=np.float64).reshape(len(qs), 6))


#: A batch is split over the cores from this many targets per thread.
THREAD_MIN = 4096


def compiled_batch(solver, Ts: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """``solver.solve_batch(Ts)`` on the kernel, or None (not ready, or not compiled).

    Ts: checked finite (N, 4, 4) targets. From THREAD_MIN targets per thread the
    batch is split over the cores (the kernel releases the GIL).
    """
    if not ready(len(Ts)):
        return None
    packed = compiled_for(solver)
    if packed is None:
        return None
    Ts = np.ascontiguousarray(Ts, dtype=np.float64)
    if not Ts.flags.writeable:  # a read-only array is another type to numba: no recompile
        Ts = Ts.copy()
    parts = min(os.cpu_count() or 1, len(Ts) // THREAD_MIN)
    if parts <= 1:
        return packed.solve_batch(Ts)
    chunks = np.array_split(Ts, parts)
    with ThreadPoolExecutor(max_workers=parts) as pool:
        done = list(pool.map(packed.solve_batch, chunks))
    return np.concatenate([d[0] for d in done]), np.concatenate([d[1] for d in done])


def compiled_for(solver, robot=None) -> CompiledClosedForm | None:
    """The packed solver (built once, kept on it), or None for a structure not compiled.

    Args:
        solver: A closed-form solver of :mod:`robokin.ik.analytic`.
        robot: For ``ik_all``: the robot (its revolute joints and limits); None:
            the solver's own (``solve_batch``).
    """
    key = "_compiled" if robot is None else "_compiled_robot"
    try:
        return getattr(solver, key)
    except AttributeError:
        pass
    packed = _pack(solver, robot)
    setattr(solver, key, packed)
    return packed


def _pack(solver, robot) -> CompiledClosedForm | None:
    from robokin.ik.analytic import _compiled_kernels as L
    from robokin.ik.analytic.arms import Decoupled
    from robokin.ik.analytic.labels import SPATIAL
    from robokin.ik.analytic.ur import ThreeParallel

    kind = {ThreeParallel: L.KIND_UR, Decoupled: L.KIND_DECOUPLED}.get(type(solver))
    chain = getattr(solver, "chain", None)
    if kind is None or chain is None or chain.n != 6 or solver.task != "pose":
        return None
    if kind == L.KIND_DECOUPLED and solver.position.kind not in ("intersect", "parallel"):
        return None
    F = np.zeros(L.SIZE)
    F[: L.P_ORTHO + 1] = [
        subproblems.ROOT_TOL, subproblems.ZERO_TOL, base.LIMIT_TOL, base.VERIFY_TOL,
        base.DUPLICATE_TOL, solver.polish_from, solver.polish_steps, _polish().DAMPING,
        _polish().DONE_TOL, _all().SAME_TOL, _all().MATCH_TOL, MAX_TARGET_COORDINATE,
        _target().ORTHONORMAL_TOL,
    ]  # fmt: skip
    F[L.O_W : L.O_W + 18] = chain.w.ravel()
    F[L.O_P : L.O_P + 18] = chain.p.ravel()
    F[L.O_M : L.O_M + 16] = chain.M.ravel()
    F[L.O_MINV : L.O_MINV + 16] = np.linalg.inv(chain.M).ravel()
    for off, v in ((L.O_LO, solver.lower), (L.O_HI, solver.upper), (L.O_MID, solver.middle)):
        F[off : off + 6] = v
    F[L.O_REF : L.O_REF + 6] = solver.ref
    flags = np.zeros(L.I_SIZE, dtype=np.int64)
    flags[L.I_KIND] = kind
    flags[L.I_LABEL] = solver.structure in SPATIAL
    flags[L.I_PRIS : L.I_PRIS + 6] = chain.prismatic
    if robot is None:
        revolute, lower, upper = solver.revolute, solver.lower, solver.upper
        raw_lo, raw_hi = lower, upper
    else:
        revolute, lower, upper = _all().joint_ranges(robot)
        raw_lo, raw_hi = robot.lower, robot.upper
    flags[L.I_REV : L.I_REV + 6] = revolute
    for off, v in ((L.O_RLO, lower), (L.O_RHI, upper), (L.O_ULO, raw_lo), (L.O_UHI, raw_hi)):
        F[off : off + 6] = v
    S = F[L.O_S :]
    if kind == L.KIND_UR:
        pair = solver.pair
        values = {
            L.U_N0: solver.n0, L.U_S: solver.s, L.U_P0: solver.P0, L.U_DELTA: solver.delta,
            L.U_PN: pair.n, L.U_SB: pair.sb, L.U_E1: pair.e1, L.U_E2: pair.e2,
            L.U_PP0: pair.P0, L.U_A2B2: pair.A2B2, L.U_ABRE: pair.AB.real,
            L.U_ABIM: pair.AB.imag, L.U_E: solver.e, L.U_Q1A: solver.q1A, L.U_Q1B: solver.q1B,
            L.U_K5: solver.k5, L.U_G5: solver.g5,
        }  # fmt: skip
    else:
        pos, wrist, w = solver.position, solver.wrist, chain.w
        j = 0 if pos.kind == "intersect" else 1
        flags[L.I_POS], flags[L.I_J] = j, j
        values = {
            L.D_CT: solver.c_tool, L.D_O1: pos.o1, L.D_O2: pos.o2, L.D_U: pos.u,
            L.D_EA: pos.ea, L.D_EB: pos.eb, L.D_CJ: pos.Cj, L.D_UHAT: pos.Uhat,
            L.D_UNORM: pos.Unorm, L.D_X6: wrist.x6, L.D_C45: wrist.c45, L.D_W45: wrist.w45,
            L.D_CENTRE: pos.P0, L.D_UU: pos.u @ pos.u, L.D_W1U: w[0] @ pos.u,
            L.D_UW2: pos.u @ w[1], L.D_W1W2: w[0] @ w[1], L.D_W6W5: w[5] @ w[4],
            L.D_W45SQ: wrist.w45 @ wrist.w45,
        }  # fmt: skip
    for off, v in values.items():
        v = np.ravel(np.asarray(v, dtype=float))
        S[off : off + len(v)] = v
    return CompiledClosedForm(solver, F, flags)


def _polish():
    from robokin.ik.analytic import polish

    return polish


def _all():
    from robokin.ik import all_solutions

    return all_solutions


def _target():
    from robokin.ik import target

    return target
