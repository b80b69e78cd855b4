"""Arms near a decomposable structure (calibrated arms): the structure's closed form, polished.

After calibration no arm has an exactly spherical wrist or exactly parallel
axes (every DH parameter moves by ~1e-3), and the closed forms' detection
(1e-9) refuses it. Such an arm is solved in two steps:

1. its axis lines are idealised to the nearest exact structure, when one is
   within NEAR_TOL: axes 4-6 moved onto their least-squares common point
   (a spherical wrist; joints 1-3 keep their exact, possibly skew, geometry,
   which the 3-joint position solver handles exactly), or axes 3, 4 turned
   parallel to axis 2 and axis 6 shifted to meet axis 5 (a UR type);
2. the idealised arm's closed form gives one candidate per branch, each
   within ~ the perturbation of a solution of the real arm, and Gauss-Newton
   steps on the real arm's lines (:mod:`robokin.ik.analytic.polish`) bring it
   onto that solution; the base class checks every result by FK (1e-9) and
   drops duplicates.

The candidates of the general 6R elimination
(:mod:`robokin.ik.analytic.general6r`, all 16 roots) join those of the
idealised arm when every joint is revolute: near an exact structure the
elimination's pencil is nearly singular (the 16 roots degenerate to the
structure's 8), and each method then covers the other's misses.

What it guarantees: every returned q is a solution (checked). What the
idealised arm's candidates alone can miss: a solution of the real arm with
no counterpart among the idealised arm's branches (a general 6R can have up
to 16; those beyond the structure's 8 appear only far from the ideal
geometry, e.g. near a singularity of it), a branch whose polishing does not
converge (a target close to a singular configuration, where two branches
meet), and a branch the idealised arm cannot reach for that target (its
roots complex: the target near the boundary of the workspace). The tests
compare the result with a 256-start numerical search on catalog arms
perturbed by 1e-3.

The compiled path: when numba's caches are warm (``python -m
robokin.precompile``; :mod:`robokin.jit`, no silent compilation), the
idealised arm's candidates come from its closed form's kernel
(:mod:`robokin.ik.analytic.compiled`; checked on the idealised arm, so a raw
candidate that is no solution of it is not tried) or its own compiled
``_candidates``, the elimination's roots from
:meth:`GeneralSixR.compiled_roots`, and the join below runs target by target
in :func:`robokin.ik.analytic._nearby_kernels.nearby_candidates`; otherwise
(and inside :func:`robokin.jit.numpy_only`) :meth:`Nearby.numpy_candidates`.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from robokin import jit
from robokin.ik.analytic import general6r
from robokin.ik.analytic import polish as _polish
from robokin.ik.analytic.base import VERIFY_TOL, AnalyticSolver, Derived, wrap
from robokin.ik.analytic.chain import AxisLines, closest_points
from robokin.ik.analytic.general6r import GeneralSixR, compact
from robokin.ik.analytic.polish import polish, pose_errors
from robokin.ik.analytic.reverse import Reversed

NEAR_TOL = 1e-2  # [m] and [rad]: how far from an exact structure an arm may be
POLISH_FROM = 0.5  # [m] / [rad]: candidates are polished from this far
STEPS = 8
FULL_STEPS = 30  # Newton steps of the idealised candidates joined to the general roots
COVERED = 0.05  # [rad]: an idealised candidate this close to a general root is not polished
KERNELS, ENTRY = jit.NEARBY_KERNELS, "nearby_candidates"
#: a cold kernel is compiled for a batch of at least this many targets (as the closed forms')
COLD_MIN = 200_000


def spherical_wrist_nearby(chain: AxisLines) -> AxisLines | None:
    """The lines with axes 4-6 moved onto their least-squares common point, if within NEAR_TOL."""
    if chain.n != 6 or any(chain.prismatic[3:]):
        return None
    A, b = np.zeros((3, 3)), np.zeros(3)
    for p, w in zip(chain.p[3:], chain.w[3:], strict=True):
        P = np.eye(3) - np.outer(w, w)
        A += P
        b += P @ p
    if np.linalg.svd(A, compute_uv=False)[-1] < 1e-3:
        return None  # parallel wrist axes: no point
    x = np.linalg.solve(A, b)
    p = chain.p.copy()
    for i in range(3, 6):
        r = x - p[i]
        off = r - chain.w[i] * (r @ chain.w[i])
        if np.linalg.norm(off) > NEAR_TOL:
            return None
        p[i] = p[i] + off
    return replace(chain, p=p)


def ur_nearby(chain: AxisLines) -> AxisLines | None:
    """The lines with axes 3, 4 parallel to axis 2 and axis 6 through axis 5, if within NEAR_TOL."""
    if chain.n != 6 or any(chain.prismatic):
        return None
    w, p = chain.w.copy(), chain.p.copy()
    for i in (2, 3):
        s = np.sign(w[i] @ w[1])
        if np.linalg.norm(np.cross(w[i], w[1])) > NEAR_TOL:
            return None
        w[i] = s * w[1]
    a5, a6 = closest_points(p[4], w[4], p[5], w[5])
    if np.linalg.norm(a5 - a6) > NEAR_TOL:
        return None
    p[5] = p[5] + (a5 - a6)
    return replace(chain, w=w, p=p)


class Nearby(Derived):
    """An arm solved by the closed form of an idealised copy, polished on the arm itself.

    Args:
        name: The arm's name.
        chain: The arm's axis lines.
        inner: The closed form of the idealised lines.
        general: The arm's general 6R solver, or None (a prismatic joint).

    """

    polish_from = POLISH_FROM
    polish_steps = STEPS
    prefix = "near"

    def __init__(self, name: str, chain: AxisLines, inner: AnalyticSolver, general=None):
        super().__init__(name, chain, inner)
        self.general = general
        if general is not None:
            self.branches = inner.branches + general.branches

    def _candidates(self, Ts):
        if self.general is not None and (packed := self.kernel_ready(len(Ts))) is not None:
            return self.compiled_candidates(Ts, packed)
        return self.numpy_candidates(Ts)

    def numpy_candidates(self, Ts):
        """(Q (N, branches, 6), ok): the two candidate sets joined in numpy (the reference)."""
        Q, ok = self.inner._candidates(Ts)
        if self.general is None:
            return Q, ok
        if hasattr(self.general, "roots"):  # polished, FK error computed
            Qg, okg, err_g = self.general.roots(Ts)
            err_g = np.where(okg, err_g, np.inf)
        else:  # the elimination on the arm read backwards
            Qg, okg = self.general._candidates(Ts)
            n, b = np.nonzero(okg)
            err_g = np.full(okg.shape, np.inf)
            err_g[n, b] = self.task_error(self.chain.fk(Qg[n, b]), Ts[n])
        good = err_g <= VERIFY_TOL
        # an idealised candidate next to a root already found would only converge to it
        d = np.abs(wrap(Q[:, :, None] - Qg[:, None], 0.0)).max(axis=-1)  # (N, S, S_general)
        ok = ok & np.all(np.isfinite(Q), axis=-1) & ~np.any(good[:, None] & (d < COVERED), -1)
        n, b = np.nonzero(ok)  # the others, polished to the end as the general roots are
        Q[n, b] = polish(self.chain, self.task, Q[n, b], Ts[n], FULL_STEPS)
        err = np.full(ok.shape, np.inf)
        fast = pose_errors(self.chain, Q[n, b], Ts[n]) if self.task == "pose" else None
        err[n, b] = self.task_error(self.chain.fk(Q[n, b]), Ts[n]) if fast is None else fast
        Q, ok, err = (np.concatenate(v, axis=1) for v in ((Qg, Q), (okg, ok), (err_g, err)))
        return compact(Q, ok, err, self.branches)  # the sharpest copy of a root first

    def kernel_ready(self, rows: int):
        """The compiled path's arrays when its kernels may run ``rows`` targets now, else None.

        The kernels: :func:`~robokin.ik.analytic._nearby_kernels.nearby_candidates` and
        the general 6R elimination's (warm caches, or a batch of COLD_MIN targets).
        """
        general, reverse = self.general, isinstance(self.general, Reversed)
        if reverse:
            general = general.inner
        if not (
            isinstance(general, GeneralSixR)
            and jit.use_numba(rows, 1, COLD_MIN, KERNELS, ENTRY)
            and jit.use_numba(rows, 1, general6r.COLD_MIN, general6r.KERNELS, general6r.ENTRY)
        ):
            return None
        try:
            return self._packed
        except AttributeError:
            pass
        from robokin.ik.analytic import _nearby_kernels as K

        F = np.zeros(K.N_SIZE)
        F[[K.N_VERIFY, K.N_COVERED, K.N_STEPS, K.N_DAMP, K.N_DONE, K.N_GENERAL]] = [
            VERIFY_TOL, COVERED, FULL_STEPS, _polish.DAMPING, _polish.DONE_TOL, general.branches
        ]  # fmt: skip
        W, P, M, _ = self.chain.kernel_arrays
        self._packed = general, reverse, (W, P, M, F)
        return self._packed

    def compiled_candidates(self, Ts, packed):
        """:meth:`numpy_candidates` on the kernels, the same steps (the compiled path).

        The idealised arm's candidates come from its closed form's kernel
        (:mod:`robokin.ik.analytic.compiled`, checked on the idealised arm:
        a candidate that is not a solution of it within its polishing is left
        out, where the numpy path polishes it on the arm), else from its own
        ``_candidates``; the elimination's roots from
        :meth:`GeneralSixR.compiled_roots`; the rest from
        :func:`~robokin.ik.analytic._nearby_kernels.nearby_candidates`.
        """
        jit.announce(KERNELS, ENTRY, "calibrated arms' kernel")
        from robokin.ik.analytic._nearby_kernels import nearby_candidates

        general, reverse, arm = packed
        Ts = np.array(Ts, dtype=float, order="C")
        Qi, oki = self._idealised_candidates(Ts)
        Qr, real, err_r, _ = general.compiled_roots(np.linalg.inv(Ts) if reverse else Ts)
        N, width = len(Ts), general.branches + oki.shape[1]
        Q, ok, err = np.empty((N, width, 6)), np.empty((N, width), dtype=bool), np.empty((N, width))
        nearby_candidates(Ts, Qi, oki, Qr, real, err_r, reverse, *arm, Q, ok, err)
        return Q, ok

    def _idealised_candidates(self, Ts):
        """The idealised arm's candidates (C order): its closed form's kernel when warm."""
        from robokin.ik.analytic import compiled

        if compiled.ready(len(Ts)) and (fast := compiled.compiled_for(self.inner)) is not None:
            Q, ok = fast.solve_batch(Ts)
        else:
            Q, ok = self.inner._candidates(Ts)
        return np.ascontiguousarray(Q, dtype=float), np.ascontiguousarray(ok, dtype=bool)


def compile_kernels() -> None:
    """Compile (or load) the calibrated arms' kernel on dummy inputs (precompile)."""
    from robokin.ik.analytic import _nearby_kernels as K

    S, R, G = 8, general6r.EIGENVALUES, general6r.BRANCHES
    Ts, W = np.tile(np.eye(4), (1, 1, 1)), np.eye(3)[[2, 1, 1, 2, 1, 2]]
    K.nearby_candidates(
        Ts, np.zeros((1, S, 6)), np.zeros((1, S), dtype=bool), np.zeros((1, R, 6)),
        np.zeros((1, R), dtype=bool), np.zeros((1, R)), False, W, np.zeros((6, 3)), np.eye(4),
        np.zeros(K.N_SIZE), np.empty((1, G + S, 6)), np.empty((1, G + S), dtype=bool),
        np.empty((1, G + S)),
    )  # fmt: skip
