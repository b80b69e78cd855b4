"""Any 6R arm: every solution from Raghavan and Roth's elimination, coefficients fitted numerically.

With T M^-1 = e1 ... e6, the point p6 on axis 6 and axis 6's direction w6
are fixed by joint 6, so

    e3 e4 e5 p6 = e2^-1 e1^-1 T M^-1 p6,    R3 R4 R5 w6 = R2^T R1^T R_d w6,

two vector equations free of q6 (p measured from p3, a point on axis 3).
Raghavan and Roth's 14 quantities of (p, l), namely p, l, p . p, p . l,
p x l and (p . p) l - 2 (p . l) p, are on the left in the span of
{1, cos q3, sin q3} x {1, cos q4, sin q4} x {1, cos q5, sin q5} and on the
right in the span of {1, cos q1, sin q1} x {1, cos q2, sin q2}: P X_345 =
Q X_12. robokin does not write the symbolic coefficients: P is fitted once
per arm from 4 x 4 x 4 samples (least squares, exact for that span; the fit's
residual is checked), Q per target from 4 x 4 samples. Then, per target:

1. the 6 rows of the left null space of Q's non-constant columns remove q1,
   q2: 6 equations in (q3, q4, q5), linear in each one's (cos, sin);
2. with x_k = tan((q_k - phi_k) / 2) (phi a fixed shift, so that no root
   sits at x = infinity) and the equations also multiplied by x4, these are
   12 equations, Sigma(x3) m = 0, in the 12 monomials m = x4^i x5^j
   (i <= 3, j <= 2), Sigma quadratic in x3;
3. det Sigma(x3) = 0 is a generalised eigenvalue problem of size 24
   (scipy's QZ); its real eigenvalues give q3 (16 at most are genuine, the
   8 others sit at x3 = +-i);
4. the null vector of Sigma(x3) (the eigenvector's monomial part) gives x4
   and x5, the least-squares solution
   of Q X_12 = P X_345 gives (cos, sin) of q1 and q2, and q6 is subproblem 1
   on the orientation;
5. every candidate takes Newton steps on the arm's own lines
   (:mod:`robokin.ik.analytic.polish`) and is then checked by FK (1e-9); the
   tests hold the result to 1e-10.

What it guarantees: every real solution of a generic 6R arm is a real
eigenvalue of the pencil, so for a target at which the solutions are
distinct and away from singular configurations, all of them (up to 16) are
found. What can miss a root: an eigenvalue whose imaginary part rounding
pushes above REAL_TOL (1e-2, relative) (two solutions about to merge: a target near a
singular configuration), a pencil that is nearly singular for every x3
(special geometry: exactly or nearly a spherical wrist, three parallel axes,
where the 16 roots degenerate; arms near those are solved together with
their idealised closed form, :mod:`robokin.ik.analytic.nearby`), and a
root whose Newton polishing does not reach 1e-9 (FK drops it).

The compiled path: when numba's cache of it is warm (``python -m
robokin.precompile``; :mod:`robokin.jit`, no silent compilation) steps 1-5
run target by target in :func:`robokin.ik.analytic._general6r_kernels.general_candidates`,
the same arithmetic and the same LAPACK routine (``dggev``, called by symbol
from scipy's Cython LAPACK), so one target costs one QZ (~0.1-0.2 ms) and no
Python per operation; otherwise (and inside :func:`robokin.jit.numpy_only`,
``ik_all(engine="numpy")``) the numpy path above, batched over targets.

The construction checks itself: 8 targets of seeded random q inside the
limits must each give back their q, or it raises Unsolvable (a pencil
singular for every x3; :mod:`robokin.ik.analytic.detect` then tries the arm
read backwards, another grouping of the joints).
"""

from __future__ import annotations

import numpy as np

from robokin import jit
from robokin.ik.analytic import polish as _polish
from robokin.ik.analytic.base import AnalyticSolver, Unsolvable
from robokin.ik.analytic.chain import AxisLines, perpendicular_unit, rotate
from robokin.ik.analytic.polish import polish
from robokin.ik.analytic.subproblems import ZERO_TOL, angle_to

GRID = 4  # samples per angle for the fits (3 suffice for degree 1; 4 give a residual)
FIT_TOL = 1e-9  # relative residual of P's fit (the span property)
REAL_TOL = 1e-2  # |Im x3| / (1 + |x3|) below which an eigenvalue is tried as real
PHI = (0.6180339887, 1.2360679775, -0.7236067977)  # shifts of q3, q4, q5 [rad]
EIGENVALUES = 24  # of the pencil; 16 genuine at most
BRANCHES = 16  # candidates kept per target (the most accurate first)
POLISH_STEPS = 30  # Newton steps on every real root (rows stop at 1e-14)
PROBES, PROBE_SEED = 8, 20261220  # the construction's self-check
KERNELS, ENTRY = jit.GENERAL_6R_KERNELS, "general_candidates"
#: a cold kernel is compiled for a batch of at least this many targets (as the closed forms')
COLD_MIN = 200_000

# {1, cos, sin} in x = tan(t/2), times (1 + x^2): rows basis, columns x^0, x^1, x^2
_HALF = np.array([[1.0, 0.0, 1.0], [1.0, 0.0, -1.0], [0.0, 2.0, 0.0]])


def _trig_basis(t: np.ndarray) -> np.ndarray:
    """(..., 3): 1, cos t, sin t."""
    return np.stack([np.ones_like(t), np.cos(t), np.sin(t)], axis=-1)


def _fourteen(p: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Raghavan and Roth's 14 quantities (..., 14) of a point p and a direction u (..., 3)."""
    pp = np.sum(p * p, axis=-1, keepdims=True)
    pu = np.sum(p * u, axis=-1, keepdims=True)
    return np.concatenate([p, u, pp, pu, np.cross(p, u), pp * u - 2.0 * pu * p], axis=-1)


class GeneralSixR(AnalyticSolver):
    """Any 6R arm (no decomposition needed), task ``pose``: see the module."""

    structure = "general_6r"
    task = "pose"
    branches = BRANCHES
    polish_from = 0.5
    polish_steps = 8

    def __init__(self, name, chain: AxisLines):
        super().__init__(name, chain)
        if chain.n != 6 or any(chain.prismatic):
            raise Unsolvable("the general 6R solver needs six revolute joints")
        self.phi = np.array(PHI)
        g = np.linspace(-np.pi, np.pi, GRID, endpoint=False) + 0.1
        t3, t4, t5 = (a.ravel() for a in np.meshgrid(g, g, g, indexing="ij"))
        basis = np.einsum(
            "ni,nj,nk->nijk", _trig_basis(t3), _trig_basis(t4), _trig_basis(t5)
        ).reshape(-1, 27)
        values = self._left(t3 + self.phi[0], t4 + self.phi[1], t5 + self.phi[2])
        coef, *_ = np.linalg.lstsq(basis, values, rcond=None)
        scale = max(1.0, float(np.abs(values).max()))
        if np.abs(basis @ coef - values).max() > FIT_TOL * scale:
            raise Unsolvable("the 14 quantities are not in the expected span")
        self.P = coef.T  # (14, 27) over {1, c3, s3} x {1, c4, s4} x {1, c5, s5}
        t1, t2 = (a.ravel() for a in np.meshgrid(g, g, indexing="ij"))
        self._t12 = (t1, t2)
        self._basis12 = np.einsum("ni,nj->nij", _trig_basis(t1), _trig_basis(t2)).reshape(-1, 9)
        self._fit12 = np.linalg.pinv(self._basis12)  # (9, 16)
        self._poly = np.einsum("ai,bj,ck->abcijk", _HALF, _HALF, _HALF).reshape(27, 27)
        self.e6 = perpendicular_unit(chain.w[5])
        self.kernel_args = tuple(
            np.array(a, dtype=float, order="C")  # writable: one numba type
            for a in (
                [REAL_TOL, POLISH_STEPS, _polish.DAMPING, _polish.DONE_TOL, ZERO_TOL],
                chain.w, chain.p, chain.M, np.linalg.inv(chain.M), self.P, self._fit12,
                t1, t2, self._poly, self.phi, self.e6,
            )
        )  # fmt: skip
        self._self_check()

    def _self_check(self) -> None:
        """Solve PROBES targets of random q in the limits; each q must be found.

        Raises:
            Unsolvable: A probe's q was not among the solutions (special geometry).
        """
        rng = np.random.default_rng(PROBE_SEED)
        q = self.lower + rng.random((PROBES, 6)) * (self.upper - self.lower)
        Q, ok = self.solve_batch(self.chain.fk(q))
        d = np.abs(np.mod(Q - q[:, None] + np.pi, 2 * np.pi) - np.pi).max(axis=-1)
        if not np.all(np.any(ok & (d < 1e-6), axis=-1)):
            raise Unsolvable("the general 6R elimination degenerates for this geometry")

    # --- the two sides of the q6-free equations

    def _left(self, q3, q4, q5) -> np.ndarray:
        c = self.chain
        p = c.move(2, q3, c.move(3, q4, c.move(4, q5, np.broadcast_to(c.p[5], q3.shape + (3,)))))
        r = lambda i, q, v: rotate(c.w[i], v, np.cos(q), np.sin(q))  # noqa: E731
        u = r(2, q3, r(3, q4, r(4, q5, np.broadcast_to(c.w[5], q3.shape + (3,)))))
        return _fourteen(p - c.p[2], u)

    def _right(self, TM, q1, q2) -> np.ndarray:
        """(N, K, 14) at q1, q2 (K,) for N targets TM = T M^-1."""
        c = self.chain
        x = TM[:, None, :3, :3] @ c.p[5] + TM[:, None, :3, 3]  # (N, 1, 3)
        x = np.broadcast_to(x, (len(TM), len(q1), 3))
        p = c.move(1, -q2, c.move(0, -q1, x))
        u = np.broadcast_to((TM[:, :3, :3] @ c.w[5])[:, None], x.shape)
        u = rotate(c.w[1], rotate(c.w[0], u, np.cos(q1), -np.sin(q1)), np.cos(q2), -np.sin(q2))
        return _fourteen(p - c.p[2], u)

    # --- per target

    def _candidates(self, Ts):
        """(Q (N, 16, 6), ok (N, 16)): the compiled path when its cache is warm, else QZ."""
        return self.roots(Ts)[:2]

    def roots(self, Ts):
        """(Q (N, 16, 6), ok (N, 16), FK error (N, 16)), the most accurate first (compact)."""
        if jit.use_numba(len(Ts), 1, COLD_MIN, KERNELS, ENTRY):
            return compact(*self.compiled_roots(Ts)[:3], BRANCHES, with_error=True)
        return compact(*self.qz_roots(Ts), BRANCHES, with_error=True)

    def compiled_roots(self, Ts):
        """:meth:`qz_roots` on the compiled kernel (compiles it if cold), the same arithmetic.

        A target on which the kernel's LAPACK call fails is solved by
        :meth:`qz_roots`. Returns (Q, real, err, the indices of those targets).
        """
        jit.announce(KERNELS, ENTRY, "general 6R kernel")
        from robokin.ik.analytic._general6r_kernels import general_candidates

        N = len(Ts)
        Ts = np.array(Ts, dtype=float, order="C")
        Q, err = np.empty((N, EIGENVALUES, 6)), np.empty((N, EIGENVALUES))
        real, status = np.empty((N, EIGENVALUES), dtype=bool), np.empty(N, dtype=np.int64)
        general_candidates(Ts, *self.kernel_args, Q, real, err, status)
        declined = np.flatnonzero(status)
        if len(declined):
            Q[declined], real[declined], err[declined] = self.qz_roots(Ts[declined])
        return Q, real, err, declined

    def qz_roots(self, Ts):
        """(Q (N, 24, 6), real (N, 24), err (N, 24)): every polished root, numpy and QZ."""
        N = len(Ts)
        TM = Ts @ np.linalg.inv(self.chain.M)
        Q = np.einsum("nkf,bk->nfb", self._right(TM, *self._t12), self._fit12)  # (N, 14, 9)
        q0 = Q[:, :, 0]  # the constant of the right side, moved left: P - q0 e_0^T
        U, S, Vt = np.linalg.svd(Q[:, :, 1:])  # Q's other columns (N, 14, 8)
        L = np.swapaxes(U[:, :, 8:], 1, 2)  # (N, 6, 14): its left null space
        LP = L @ self.P
        LP[:, :, 0] -= np.einsum("nef,nf->ne", L, q0)
        Sigma = self._pencil(LP @ self._poly)  # (N, 3, 12, 12)
        x3, V = _pencil_eigenvalues(Sigma)  # (N, 24), eigenvectors' monomial part (N, 24, 12)
        real = np.isfinite(x3) & (np.abs(x3.imag) < REAL_TOL * (1.0 + np.abs(x3)))
        n, b = np.nonzero(real)  # from here on, the real roots only
        x = x3[n, b].real
        m = V[n, b].reshape(-1, 4, 3)  # the null vector of Sigma(x3): monomials x4^i x5^j
        x4 = _ratio(m[:, :3], m[:, 1:])
        x5 = _ratio(m[:, :, :2], m[:, :, 1:])
        t = 2.0 * np.arctan(np.stack([x, x4, x5], axis=-1))  # shifted q3, q4, q5
        basis = _trig_basis(t)
        b345 = np.einsum("ki,kj,kl->kijl", basis[:, 0], basis[:, 1], basis[:, 2]).reshape(-1, 27)
        rhs = b345 @ self.P.T - q0[n] * b345[:, :1]  # (K, 14)
        # least squares Q X_12 = rhs through Q's SVD; X_12 = (c2, s2, c1, c1 c2, c1 s2, s1, ...)
        Sinv = np.where(S > 1e-12 * S[:, :1], 1.0 / np.where(S > 0, S, 1.0), 0.0)
        y = np.einsum("kfj,kf->kj", U[n, :, :8], rhs) * Sinv[n]
        X = np.einsum("kji,kj->ki", Vt[n], y)
        q = np.zeros((N, EIGENVALUES, 6))
        q[n, b, 0] = np.arctan2(X[:, 5], X[:, 2])
        q[n, b, 1] = np.arctan2(X[:, 1], X[:, 0])
        q[n, b, 2:5] = t + self.phi
        q[n, b, 5] = self._q6(TM[n], *(q[n, b, k] for k in range(5)))
        q[n, b] = polish(self.chain, "pose", q[n, b], Ts[n], POLISH_STEPS)
        err = np.full(real.shape, np.inf)
        err[n, b] = self.task_error(self.chain.fk(q[n, b]), Ts[n])
        return q, real, err

    def _pencil(self, K: np.ndarray) -> np.ndarray:
        """Sigma (N, 3, 12, 12) from the 6 equations' coefficients K (N, 6, 27) of x3^a x4^b x5^c.

        Rows 0-5: the equations; rows 6-11: the equations times x4. Columns:
        the monomials x4^i x5^j, i <= 3, j <= 2. Sigma[:, a] multiplies x3^a.
        """
        N = len(K)
        K = np.moveaxis(K.reshape(N, 6, 3, 3, 3), 2, 1)  # (N, a, eq, b, c)
        Sig = np.zeros((N, 3, 12, 4, 3))
        Sig[:, :, :6, :3, :] = K
        Sig[:, :, 6:, 1:, :] = K
        return Sig.reshape(N, 3, 12, 12)

    def _q6(self, TM, q1, q2, q3, q4, q5):
        """Subproblem 1: R6 e = R5^T ... R1^T R_d e for e normal to w6."""
        w = self.chain.w
        v = TM[:, :3, :3] @ self.e6
        for i, q in enumerate((q1, q2, q3, q4, q5)):
            v = rotate(w[i], v, np.cos(q), -np.sin(q))
        q6, _ = angle_to(w[5], np.broadcast_to(self.e6, v.shape), v)
        return q6


def _pencil_eigenvalues(Sigma: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Roots x (N, 24) of det(Sigma_0 + x Sigma_1 + x^2 Sigma_2), and null vectors (N, 24, 12).

    LAPACK's QZ (``dggev``) on the companion pencil A z = x B z, z = (v, x v);
    x is inf where beta = 0. The null vector v of Sigma(x) is read from z (the
    half of larger norm); a complex pair's vectors are (re +- i im) of two columns.
    """
    from scipy.linalg import lapack

    ggev = lapack.get_lapack_funcs(("ggev",), dtype=float)[0]
    N = len(Sigma)
    A = np.zeros((24, 24), order="F")
    B = np.eye(24, order="F")
    A[:12, 12:] = np.eye(12)
    out = np.empty((N, 24), dtype=complex)
    ai = np.empty((N, 24))
    Z = np.empty((N, 24, 24))
    scale = np.abs(Sigma).max(axis=(1, 2, 3))
    for n in range(N):
        s = Sigma[n] / scale[n]
        A[12:, :12], A[12:, 12:], B[12:, 12:] = -s[0], -s[1], s[2]
        ar, ai[n], beta, _, Z[n], *_ = ggev(A, B, compute_vl=0, compute_vr=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            out[n] = (ar + 1j * ai[n]) / beta
    Z = np.swapaxes(Z, 1, 2).astype(complex)  # (N, eigenvalue, 24)
    # a complex pair (ai > 0 first, then ai < 0): columns j, j + 1 are re, im
    first = ai > 0
    j = np.nonzero(first)
    Z[j[0], j[1]] = Z[j[0], j[1]].real + 1j * Z[j[0], j[1] + 1].real
    Z[j[0], j[1] + 1] = np.conj(Z[j[0], j[1]])
    top, bottom = Z[..., :12], Z[..., 12:]
    use_top = np.linalg.norm(top, axis=-1) >= np.linalg.norm(bottom, axis=-1)
    return out, np.where(use_top[..., None], top, bottom)


def _ratio(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The real x that best fits b = x a (K, ...): least squares over the trailing axes."""
    num = np.sum(np.conj(a) * b, axis=(1, 2))
    den = np.sum(np.abs(a) ** 2, axis=(1, 2))
    return (num / np.maximum(den, 1e-300)).real


def compact(Q: np.ndarray, ok: np.ndarray, err: np.ndarray, width: int, with_error=False):
    """(Q, ok) (N, width, ...): per row the valid candidates first, the most accurate first.

    With ``with_error``: (Q, ok, err), err reordered as well.

    The base class keeps the first of two duplicates, so the sharper copy of a root that
    two eigenvalues reached survives. The width is fixed (every chunk of a batch gives the
    same shape); a genuine root (FK error ~1e-14) is never behind an unconverged one.
    """
    order = np.argsort(np.where(ok, err, np.inf), axis=1, kind="stable")[:, :width]
    Q, ok = np.take_along_axis(Q, order[..., None], axis=1), np.take_along_axis(ok, order, axis=1)
    if with_error:
        return Q, ok, np.take_along_axis(err, order, axis=1)
    return Q, ok


def compile_kernels() -> None:
    """Compile (or load) the general 6R and polishing kernels on dummy inputs (precompile)."""
    from robokin.ik.analytic import _general6r_kernels as G

    W, P, M = np.eye(3)[[2, 1, 1, 2, 1, 2]], np.zeros((6, 3)), np.eye(4)
    Ts = np.tile(np.eye(4), (1, 1, 1))
    F = np.zeros(G.G_SIZE)
    G.general_candidates(
        Ts, F, W, P, M, M.copy(), np.zeros((14, 27)), np.zeros((9, 16)), np.zeros(16),
        np.zeros(16), np.zeros((27, 27)), np.zeros(3), np.zeros(3), np.empty((1, 24, 6)),
        np.empty((1, 24), dtype=bool), np.empty((1, 24)), np.empty(1, dtype=np.int64),
    )  # fmt: skip
    kinds = np.zeros(6, dtype=bool)
    G.polish_rows(W, P, M, kinds, True, np.zeros((1, 6)), Ts, 1, _polish.DAMPING, _polish.DONE_TOL)
    S = np.zeros(G.S_SIZE)
    G.decoupled_skew(Ts, S, W, P, M, -np.ones(6), np.ones(6), np.empty((1, 8, 6)),
                     np.empty((1, 8), dtype=bool))  # fmt: skip
    G.pose_errors(W, P, M, kinds, np.zeros((1, 6)), Ts, np.empty(1))
    G.axes_rows(W, P, M, kinds, np.zeros((1, 6)), np.empty((1, 6, 3)), np.empty((1, 6, 3)))
    G.spatial_labels(W, P, M, kinds, np.zeros((1, 6)), np.zeros(3), False,
                     np.empty((1, 3), dtype=bool))  # fmt: skip
    lim = np.ones(6)
    G.finish_pose(
        np.zeros((1, 2, 6)), np.ones((1, 2), dtype=bool), Ts, W, P, M, kinds, ~kinds,
        0 * lim, -lim, lim, np.zeros(G.B_SIZE),
    )  # fmt: skip
