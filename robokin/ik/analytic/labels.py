"""Branch labels of closed-form solutions: shoulder, elbow and wrist, from the geometry.

A structure whose branches have names gets a label per solution, computed
from the arm's axis lines at that q (never from the order the solver found
the branches in, nor from the sign of a joint value, which a table's offsets
would change):

- ``shoulder`` (``left`` | ``right``), for a 6R arm whose axes 1, 2 are
  revolute and not parallel: with o1 on axis 1, w1 its direction, w2(q) axis
  2's direction at q and c the wrist point (the wrist centre; for a UR type
  the point where axes 5, 6 meet), ``right`` when (w1 x w2(q)) . (c - o1) >= 0;
- ``elbow`` (``up`` | ``down``): the elbow point e (on axis 3) against the
  line from the shoulder point s (on axis 2) to c (for a UR type: the point
  on axis 4 that the pair 2, 3 places), all three in the plane
  normal to the parallel axes 2, 3: ``up`` when e lies on the side of that
  line that axis 1's direction points to (a spatial arm), or, for a planar
  arm (s on axis 1, e on axis 2, c the tool point or axis 3),
  when n . ((e - s) x (c - s)) <= 0 (n the plane normal: the elbow above the
  line for an arm drawn with n towards the viewer, joint values growing
  counter-clockwise);
- ``wrist`` (``noflip`` | ``flip``), for axes 4, 5, 6: ``noflip`` when
  (w4(q) x w5(q)) . w6(q) >= 0, which separates the two wrist solutions
  (q5 and its mirror) of a spherical wrist and of a UR type.

A calibrated arm (``near_<structure>``) is labelled as its idealised twin
(:mod:`robokin.ik.analytic.nearby`; axes 2, 3 within 1e-2 of parallel count
as an elbow). A 6R label reads ``shoulder-elbow-wrist`` (``right-up-noflip``),
a planar one ``up`` | ``down``. A point on a singular configuration (wrist centre on
axis 1, stretched elbow, aligned wrist) has a label all the same: the sign
test is deterministic, but there the two branches meet.
"""

from __future__ import annotations

import numpy as np

#: structures whose branches are labelled, and how
SPATIAL = ("elbow_spherical_wrist", "ur_parallel")
PLANAR = ("planar_2r", "planar_3r")
NEAR_ELBOW = 1e-2  # [rad]: a calibrated arm's axes 2, 3 this close to parallel form an elbow


def _in_plane(x: np.ndarray, origin: np.ndarray, normal: np.ndarray) -> np.ndarray:
    return x - normal * ((x - origin) @ normal)


def label(solver, q: np.ndarray) -> str | None:
    """The branch label of solution q of ``solver`` (None: its structure names no branches)."""
    return labels(solver, np.asarray(q, dtype=float)[None])[0]


def labels(solver, Q: np.ndarray) -> list[str | None]:
    """The branch label of each solution Q (S, nq) of ``solver`` (the axes moved in one pass)."""
    from robokin.ik.analytic.polish import moved_axes

    near = solver.structure.startswith("near_")
    if near:  # a calibrated arm: its idealised twin's names
        solver = solver.inner
    chain, structure = solver.chain, solver.structure
    if near and structure == "general_spherical_wrist":  # a calibrated elbow arm
        if np.linalg.norm(np.cross(chain.w[1], chain.w[2])) < NEAR_ELBOW:
            structure = "elbow_spherical_wrist"
    Q = np.asarray(Q, dtype=float).reshape(-1, chain.n)
    if structure not in SPATIAL + PLANAR or len(Q) == 0:
        return [None] * len(Q)
    ur = structure == "ur_parallel"  # the pair 2, 3 places axis 4; axes 5, 6 meet at P0
    if structure in SPATIAL:
        fast = _compiled_spatial(chain, Q, solver.P0 if ur else solver.centre, ur)
        if fast is not None:
            return fast
    Ps, Ws = moved_axes(chain, Q)
    if structure in PLANAR:
        n = chain.w[0]
        C = chain.fk(Q)[:, :3, 3] if chain.n == 2 else Ps[:, 2]
        out = []
        for P, c in zip(Ps, C, strict=True):
            s, e = _in_plane(P[0], c, n), _in_plane(P[1], c, n)
            out.append("up" if n @ np.cross(e - s, c - s) <= 0 else "down")
        return out
    points = np.broadcast_to(solver.P0 if ur else solver.centre, (len(Q), 3))
    for k in range(3 if ur else 2, -1, -1):  # moved by the joints before it
        points = chain.move(k, Q[:, k], points)
    return _spatial(chain, Ps, Ws, points, Ps[:, 3] if ur else points)


def _compiled_spatial(chain, Q: np.ndarray, point: np.ndarray, ur: bool) -> list | None:
    """:func:`_spatial`'s labels from the kernel, or None (numba's cache of it is not warm)."""
    from robokin import jit
    from robokin.ik.analytic.polish import COLD_MIN

    if not jit.use_numba(len(Q), 1, COLD_MIN, jit.GENERAL_6R_KERNELS, "spatial_labels"):
        return None
    from robokin.ik.analytic._general6r_kernels import spatial_labels
    from robokin.ik.analytic.polish import _packed

    out = np.empty((len(Q), 3), dtype=bool)
    point = np.ascontiguousarray(point, dtype=float)
    spatial_labels(*_packed(chain), np.array(Q, dtype=float, order="C"), point, ur, out)
    return [
        f"{'right' if r else 'left'}-{'up' if u else 'down'}-{'noflip' if f else 'flip'}"
        for r, u, f in out.tolist()
    ]


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.einsum("...i,...i->...", a, b)


def _spatial(chain, P, W, wrist_point, c) -> list[str]:
    """shoulder-elbow-wrist from the axes P, W (S, 6, 3) at S solutions (see the module)."""
    w1, w2 = chain.w[0], W[:, 1]
    right = _dot(np.cross(w1, w2), wrist_point - P[:, 0]) >= 0
    s = P[:, 1] - w2 * _dot(P[:, 1] - c, w2)[:, None]  # in the plane through c normal to w2
    e = P[:, 2] - w2 * _dot(P[:, 2] - c, w2)[:, None]
    d, es = c - s, e - s
    off = es - d * (_dot(es, d) / np.maximum(_dot(d, d), 1e-300))[:, None]  # e off the line s-c
    side = off @ w1
    along = np.abs(side) <= 1e-12 * np.maximum(1.0, np.linalg.norm(off, axis=-1))
    # line s-c along axis 1: the turning sense
    side = np.where(along, -_dot(w2, np.cross(es, d)), side)
    noflip = _dot(np.cross(W[:, 3], W[:, 4]), W[:, 5]) >= 0
    return [
        f"{'right' if r else 'left'}-{'up' if u else 'down'}-{'noflip' if f else 'flip'}"
        for r, u, f in zip(right.tolist(), (side >= 0).tolist(), noflip.tolist(), strict=True)
    ]
