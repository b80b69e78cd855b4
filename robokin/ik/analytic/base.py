"""What every closed-form solver shares: limits, 2 pi copies, checks, duplicates.

A structure's solver only writes :meth:`AnalyticSolver._candidates`: for N
targets, S branch candidates (N, S, nq) and a flag per candidate. This class
then, in one vectorised pass,

- brings each revolute angle to the copy nearest the middle of its limits
  (the copy inside the limits whenever one exists) and drops candidates
  outside the limits (with a rounding slack of ``LIMIT_TOL``, then clipped);
- checks every candidate against its target by the chain's forward
  kinematics on the task's coordinates (``VERIFY_TOL``), so a root that is
  not a solution (an unreachable target's complex pair) is never returned;
- drops duplicates (branches that meet at a singular target).

:meth:`solve` is :meth:`solve_batch` with N = 1, plus every further 2 pi copy
of a revolute angle inside limits wider than 2 pi.
"""

from __future__ import annotations

import itertools
import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from robokin import jit
from robokin.errors import RobokinError, TargetError, Unsolvable  # noqa: F401 (re-exported)
from robokin.ik.analytic.chain import AxisLines, perpendicular_unit

LIMIT_TOL = 1e-10  # [rad] or [m]: rounding slack at a joint limit
VERIFY_TOL = 1e-9  # [m] and [rad]: a candidate's task error must be below this
DUPLICATE_TOL = 1e-7  # [rad] or [m]: candidates this close are one solution
TWO_PI = 2.0 * np.pi


CHUNK = 2048  # targets per vectorised pass (kept in cache, one per thread)
KERNELS = jit.GENERAL_6R_KERNELS  # solve_chunk's checks compiled (finish_pose)
COLD_MIN = 200_000  # targets from which a cold kernel is compiled (as the closed forms')


class AnalyticSolver:
    """Every inverse-kinematics solution of one arm, in closed form.

    Attributes:
        structure: The recognised structure (``planar_2r``, ``elbow_3r``, ...).
        task: The natural task the targets are matched on (``pose``,
            ``position``, ``planar``, ``planar_pose``, ``wx,wy,wz``).
        name: The arm's name.
        chain: Its joint axes at q = 0.
        branches: S, the most solutions one target can have (before 2 pi copies).

    """

    structure: str = ""
    task: str = ""
    branches: int = 0
    #: candidates off by VERIFY_TOL ... polish_from [m, rad] get polish_steps Newton steps
    polish_from: float = 1e-3
    polish_steps: int = 4

    def __init__(self, name: str, chain: AxisLines):
        self.name = name
        self.chain = chain
        self.nq = chain.n
        #: per joint: revolute (True) or prismatic; the limits [rad or m] and their middle
        self.revolute = ~np.array(chain.prismatic, dtype=bool)
        self.lower, self.upper = chain.lower, chain.upper
        self.middle = 0.5 * (self.lower + self.upper)
        #: a free joint (continuum) takes its middle of limits
        self.ref = np.where(self.revolute, wrap(self.middle, 0.0), self.middle)
        self.normal = chain.w[0]  # plane normal of the planar tasks

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.structure} of {self.name!r}, task {self.task}>"

    def _candidates(self, Ts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError

    def solve_batch(self, Ts) -> tuple[np.ndarray, np.ndarray]:
        """Every solution for many targets at once.

        Args:
            Ts: (N, 4, 4) targets of tool0 in base_link [m].

        Returns:
            (Q (N, S, nq), valid (N, S)): one entry per branch; entries that
            are not solutions (unreachable, outside the limits, duplicates)
            have valid False and q = 0. Revolute angles are the 2 pi copy
            nearest the middle of the limits.

        Raises:
            TargetError: Ts is not (N, 4, 4) or not finite.

        """
        Ts = np.asarray(Ts, dtype=float)
        if Ts.ndim != 3 or Ts.shape[1:] != (4, 4):
            raise TargetError(f"expected targets of shape (N, 4, 4), got {Ts.shape}")
        if not np.all(np.isfinite(Ts)):
            raise TargetError("a target has NaN or inf entries")
        if len(Ts) == 0:
            return np.zeros((0, self.branches, self.nq)), np.zeros((0, self.branches), bool)
        from robokin.ik.analytic.compiled import compiled_batch

        fast = compiled_batch(self, Ts)  # the same arithmetic compiled, when its cache is warm
        if fast is not None:
            return fast
        if len(Ts) <= CHUNK:
            return self.solve_chunk(Ts)
        # chunks stay in cache; numpy releases the GIL, so threads share the cores
        chunks = [Ts[i : i + CHUNK] for i in range(0, len(Ts), CHUNK)]
        with ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
            parts = list(pool.map(self.solve_chunk, chunks))
        return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])

    def solve_chunk(self, Ts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`solve_batch` on one chunk of targets, on the calling thread.

        On the ``pose`` task the checks after :meth:`_candidates` run compiled
        when numba's cache of them is warm (the same arithmetic).
        """
        Q, ok = self._candidates(Ts)
        if self.task == "pose" and jit.use_numba(len(Ts), 1, COLD_MIN, KERNELS, "finish_pose"):
            return self._finish_compiled(Q, ok, Ts)
        ok = ok & np.all(np.isfinite(Q), axis=-1)
        if self.task in ("pose", "position"):
            Q = self._polish_near_misses(Q, ok, Ts)
        Q = np.where(self.revolute, wrap(Q, self.middle), Q)
        ok &= np.all((Q >= self.lower - LIMIT_TOL) & (Q <= self.upper + LIMIT_TOL), axis=-1)
        Q = np.clip(np.where(ok[..., None], Q, 0.0), self.lower, self.upper)
        Q = np.where(ok[..., None], Q, 0.0)
        n, b = np.nonzero(ok)  # check only the candidates still standing
        ok[n, b] = self.task_error(self.chain.fk(Q[n, b]), Ts[n]) <= VERIFY_TOL
        for i in range(Q.shape[1] - 1):  # a later copy of a kept candidate goes
            same = np.all(np.abs(Q[:, i + 1 :] - Q[:, i : i + 1]) < DUPLICATE_TOL, axis=-1)
            ok[:, i + 1 :] &= ~(ok[:, i : i + 1] & same)
        Q = np.where(ok[..., None], Q, 0.0)
        return Q, ok

    def _finish_compiled(self, Q, ok, Ts):
        """The rest of :meth:`solve_chunk` on the kernel (``pose`` task)."""
        from robokin.ik.analytic._general6r_kernels import finish_pose

        Q = np.array(Q, dtype=float, order="C")
        ok = np.array(ok, dtype=bool, order="C")
        finish_pose(Q, ok, np.array(Ts, dtype=float, order="C"), *self.finish_arrays())
        return Q, ok

    def finish_arrays(self) -> tuple:
        """``finish_pose``'s arrays after Ts (axis lines, kinds, limits, tolerances), kept."""
        try:
            return self._finish_packed
        except AttributeError:
            pass
        from robokin.ik.analytic import polish

        c = self.chain
        F = [LIMIT_TOL, VERIFY_TOL, DUPLICATE_TOL, self.polish_from, self.polish_steps]
        F += [polish.DAMPING, polish.DONE_TOL]
        packed = tuple(
            np.array(a, dtype=float, order="C")  # writable: one numba type
            for a in (c.w, c.p, c.M, np.zeros(0), self.middle, self.lower, self.upper, F)
        )
        kinds = np.array(c.prismatic, dtype=bool), np.array(self.revolute, dtype=bool)
        self._finish_packed = packed[:3] + kinds + packed[4:]
        return self._finish_packed

    def _polish_near_misses(self, Q, ok, Ts):
        """Q with the candidates off by VERIFY_TOL ... polish_from polished (see polish)."""
        from robokin.ik.analytic.polish import polish

        Q = np.where(ok[..., None], Q, 0.0)
        n, b = np.nonzero(ok)
        err = self.task_error(self.chain.fk(Q[n, b]), Ts[n])
        near = (err > VERIFY_TOL) & (err < self.polish_from)
        if np.any(near):
            Q = Q.copy()
            n, b = n[near], b[near]
            Q[n, b] = polish(self.chain, self.task, Q[n, b], Ts[n], self.polish_steps)
        return Q

    def solve(self, T) -> list[np.ndarray]:
        """Every solution inside the limits for one target (4, 4) of tool0.

        Returns:
            A list of (nq,) arrays (empty when the target is unreachable),
            with each 2 pi copy of a revolute angle that fits in its limits.

        Raises:
            TargetError: T is not (4, 4) or not finite.

        """
        T = np.asarray(T, dtype=float)
        if T.shape != (4, 4):
            raise TargetError(f"expected a target of shape (4, 4), got {T.shape}")
        Q, ok = self.solve_batch(T[None])
        out = []
        for q in Q[0][ok[0]]:
            out.extend(self.copies(q))
        return out

    def copies(self, q: np.ndarray) -> list[np.ndarray]:
        """Every 2 pi copy of solution q (nq,) inside the limits (q itself among them)."""
        return angle_copies(q, self.lower, self.upper, self.revolute)

    def task_error(self, T: np.ndarray, Tt: np.ndarray) -> np.ndarray:
        """Largest error [m] or [rad] of poses T against targets Tt on the task."""
        dp = T[..., :3, 3] - Tt[..., :3, 3]
        n = self.normal
        if self.task in ("planar", "planar_pose"):
            dp = dp - np.multiply.outer(dp @ n, n)
        err_p = np.sqrt(dp[..., 0] ** 2 + dp[..., 1] ** 2 + dp[..., 2] ** 2)
        if self.task in ("position", "planar"):
            return err_p
        if self.task == "planar_pose":
            e = perpendicular_unit(n)
            a = T[..., :3, :3] @ (self.chain.M[:3, :3].T @ e)
            b = Tt[..., :3, :3] @ (self.chain.M[:3, :3].T @ e)
            b = b - np.multiply.outer(b @ n, n)
            err_r = np.abs(np.arctan2(np.cross(a, b) @ n, np.sum(a * b, axis=-1)))
        else:
            # per entry: numpy's loops then run over the batch, not over 3 x 3
            sq = sum((T[..., r, k] - Tt[..., r, k]) ** 2 for r in range(3) for k in range(3))
            err_r = np.sqrt(sq / 2.0)
        if self.task == "wx,wy,wz":
            return err_r
        return np.maximum(err_p, err_r)


class Derived(AnalyticSolver):
    """A solver built on another structure's solver (``inner``), named ``<prefix>_<structure>``.

    Args:
        name: The arm's name.
        chain: The arm's axis lines (candidates are checked on these).
        inner: The solver whose candidates it adapts.

    """

    prefix = ""

    def __init__(self, name: str, chain: AxisLines, inner: AnalyticSolver):
        super().__init__(name, chain)
        self.inner = inner
        self.structure = f"{self.prefix}_{inner.structure}"
        self.task = inner.task
        self.branches = inner.branches

    def _candidates(self, Ts):
        return self.inner._candidates(Ts)


def angle_copies(q, lower, upper, revolute) -> list[np.ndarray]:
    """Every q + 2 pi k (k per revolute joint) inside [lower, upper] (within LIMIT_TOL)."""
    choices = []
    for i, v in enumerate(q):
        if not revolute[i] or upper[i] - lower[i] <= TWO_PI + LIMIT_TOL:
            choices.append([v])
            continue
        k0 = int(np.ceil((lower[i] - LIMIT_TOL - v) / TWO_PI))
        k1 = int(np.floor((upper[i] + LIMIT_TOL - v) / TWO_PI))
        choices.append(list(np.clip(v + TWO_PI * np.arange(k0, k1 + 1), lower[i], upper[i])))
    return [np.array(c) for c in itertools.product(*choices)]


def wrap(q: np.ndarray, centre) -> np.ndarray:
    """Angles brought into [centre - pi, centre + pi)."""
    return centre + np.mod(q - centre + np.pi, TWO_PI) - np.pi
