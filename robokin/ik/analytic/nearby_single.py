"""The single call ``robot.ik_all(T)`` of a calibrated arm (``near_<structure>``), compiled.

:func:`single` packs once per robot every array the kernels of the batch path
take for one target (:class:`~robokin.ik.analytic.nearby.Nearby`'s, the
idealised arm's closed form's, the general 6R elimination's, ``finish_pose``'s)
and ik_all's own (limits, revolute joints, tolerances), with the buffers, and
returns ``one(T, q0=None)``: one call of
:func:`robokin.ik.analytic._nearby_kernels.nearby_one` on its compiled entry
(:func:`robokin.jit.direct_entry`), no numpy step per call. It answers what
:func:`robokin.ik.all_solutions.ik_all` answers for ``task=pose`` on the
default frame (the same kernels, then ik_all's steps compiled), or None: T
fails a check (the numpy path raises the error) or the kernel left the answer
to the numpy path (a failed LAPACK call, a solution near the check's
tolerance). No silent compilation: None from :func:`single` until every
kernel's cache is warm (``python -m robokin.precompile``). The kernel keeps
the GIL (a call of ~0.2 ms), so the one set of buffers serves every thread.
"""

from __future__ import annotations

import numpy as np

from robokin import jit
from robokin.ik.analytic import base, general6r
from robokin.ik.analytic.general6r import GeneralSixR
from robokin.limits import MAX_TARGET_COORDINATE

KERNELS = jit.NEARBY_KERNELS
ENTRY = "nearby_one"


def ready() -> bool:
    """Whether the single call's kernel may run now (its cache warm: never compiled for one)."""
    return jit.use_numba(1, 1, 1 << 62, KERNELS, ENTRY)


def single(solver, robot, make):
    """``one(T, q0=None)`` -> ``make(Q, labeller)`` | None for ``robot``'s Nearby solver.

    Returns None while the kernel's cache is cold (asked again next time) and
    False when this solver has no single call (no general 6R elimination, or
    the idealised arm's candidates in numpy only). q0 is None or a checked
    float64 (6,) array; T anything (checked here, then by the kernel).
    ``labeller(qs)`` names the branches of the solutions qs when ``labels`` is
    read (:func:`robokin.ik.analytic.labels.labels`).
    """
    if not ready():
        return None
    packed = _pack(solver, robot)
    if not packed:
        return packed
    from robokin.ik import target
    from robokin.ik.analytic import _nearby_kernels as K
    from robokin.ik.analytic.labels import labels

    args, width = packed
    call = jit.direct_entry(K.nearby_one, np.eye(4), np.zeros(6), 1, *args, np.empty((width, 6)))
    zero, as_one_target = np.zeros(6), target.as_one_target

    def labeller(qs):
        return labels(solver, np.array(qs, dtype=np.float64).reshape(len(qs), 6))

    def one(T, q0=None):
        T = as_one_target(T)  # the entry's exact argument type (T itself when it is one)
        if T is None:
            return None
        R = np.empty((width, 6))  # the solutions returned: a new array per call
        if q0 is None:
            n = call(T, zero, 1, *args, R)
        else:
            n = call(T, np.array(q0, dtype=np.float64), 2, *args, R)
        return None if n < 0 else make(R[:n], labeller)

    return one


def _pack(solver, robot):
    """(nearby_one's arguments after ``full``, the width), None (a kernel cold), False (none)."""
    from robokin.ik.all_solutions import MATCH_TOL, SAME_TOL, joint_ranges
    from robokin.ik.analytic import _compiled_kernels as L
    from robokin.ik.analytic import compiled
    from robokin.ik.analytic.reverse import Reversed
    from robokin.ik.target import ORTHONORMAL_TOL

    general = getattr(solver, "general", None)
    reverse = isinstance(general, Reversed)
    if reverse:
        general = general.inner
    inner = solver.inner
    if not isinstance(general, GeneralSixR) or solver.task != "pose" or robot.nq != 6:
        return False
    if not (
        jit.cache_warm(jit.NEARBY_KERNELS, "nearby_candidates")
        and jit.cache_warm(general6r.KERNELS, general6r.ENTRY)
        and jit.cache_warm(base.KERNELS, "finish_pose")
    ):
        return None
    closed = compiled.ready(1) and compiled.compiled_for(inner) is not None
    skew = inner.skew_packed() if hasattr(inner, "skew_packed") and not closed else None
    if not closed and skew is None:
        return False  # the idealised candidates in numpy only
    F, flags = np.zeros(L.SIZE), np.zeros(L.I_SIZE, dtype=np.int64)
    F[[L.P_SAME, L.P_MATCH, L.P_MAXC, L.P_ORTHO]] = [
        SAME_TOL, MATCH_TOL, MAX_TARGET_COORDINATE, ORTHONORMAL_TOL
    ]  # fmt: skip
    revolute, lower, upper = joint_ranges(robot)
    for off, v in (
        (L.O_RLO, lower),
        (L.O_RHI, upper),
        (L.O_ULO, robot.lower),
        (L.O_UHI, robot.upper),
    ):
        F[off : off + 6] = v
    flags[L.I_REV : L.I_REV + 6] = revolute
    fast = compiled.compiled_for(inner) if closed else None
    ideal = (
        (fast.F, fast.flags) if closed else (np.zeros(L.SIZE), np.zeros(L.I_SIZE, dtype=np.int64))
    ) + (
        np.zeros(6),
        np.empty(L.SCRATCH),
        np.empty((1, 8, 6)),
        np.empty((1, L.INFO_SIZE), np.int64),
    )
    if closed:  # decoupled_skew's arrays, unused: of the types the entry takes
        skew = (
            np.zeros(1),
            np.zeros((6, 3)),
            np.zeros((6, 3)),
            np.eye(4),
            np.zeros(6),
            np.zeros(6),
        )
    _, _, (W, P, M, Fn) = solver.kernel_ready(1)
    S, G = inner.branches, general.branches
    width = G + S
    finish = solver.finish_arrays()
    work = (
        np.empty((1, S, 6)), np.empty((1, S), dtype=bool), np.empty((1, general6r.EIGENVALUES, 6)),
        np.empty((1, general6r.EIGENVALUES), dtype=bool), np.empty((1, general6r.EIGENVALUES)),
        np.empty(1, dtype=np.int64), np.empty((1, width, 6)), np.empty((1, width), dtype=bool),
        np.empty((1, width)), np.empty(width, dtype=np.int64),
    )  # fmt: skip
    arm = (W, P, M, Fn)
    args = ((F, flags), closed, ideal, skew, general.kernel_args, reverse, arm, finish, work)
    return args, width


def compile_kernels(robot, solver) -> None:
    """Compile (or load) :func:`nearby_one` for ``robot``'s Nearby solver (precompile)."""
    from robokin.ik.analytic import _nearby_kernels as K

    packed = _pack(solver, robot)
    if not packed:
        raise RuntimeError(f"no single call for {solver!r}: a kernel it calls is cold")
    args, width = packed
    K.nearby_one(np.eye(4), np.zeros(6), 1, *args, np.empty((width, 6)))
