"""Spatial arms by Pieper's reduction: 3-joint positioning, 6-joint with a spherical wrist.

A 6-joint arm whose last three axes meet in the wrist centre c: joints 4-6
do not move c, so joints 1-3 place it (:class:`ThreeJointPosition`, up to 4
branches), target c_t = T M^-1 c; then the wrist gives the rotation
(R1 R2 R3)^T R_T R_M^T (:class:`Wrist`, 2 branches each): 8 in all.
With axes 1, 2 skew (a calibrated PUMA's idealised twin) the same arithmetic
runs compiled when numba's cache of it is warm
(:func:`robokin.ik.analytic._general6r_kernels.decoupled_skew`).
"""

from __future__ import annotations

import numpy as np

from robokin import jit
from robokin.ik.analytic.base import COLD_MIN, KERNELS, AnalyticSolver
from robokin.ik.analytic.chain import AxisLines, parallel, rotate
from robokin.ik.analytic.position import ThreeJointPosition
from robokin.ik.analytic.subproblems import TRIG_ROOT_TOL, ZERO_TOL
from robokin.ik.analytic.wrist import Wrist


def position_structure(chain: AxisLines, position: ThreeJointPosition) -> str:
    """Name of a 3-joint positioning structure."""
    w = chain.w
    if chain.prismatic[2]:
        return "spherical_rrp" if position.kind == "intersect" else "general_rrp"
    perpendicular = abs(w[0] @ w[1]) < 1e-9
    if position.kind == "intersect" and perpendicular and parallel(w[1], w[2]):
        return "elbow_3r"
    return "general_3r"


class PositionArm(AnalyticSolver):
    """A 3-joint arm (RRR or RRP), task ``position`` of the tool0 origin (4 branches)."""

    task = "position"
    branches = 4

    def __init__(self, name, chain):
        super().__init__(name, chain)
        self.position = ThreeJointPosition(chain, chain.M[:3, 3], self.ref)
        self.structure = position_structure(chain, self.position)

    def _candidates(self, Ts):
        return self.position.solve(Ts[:, :3, 3])


class Decoupled(AnalyticSolver):
    """A 6-joint arm with a spherical wrist, task ``pose`` (8 branches)."""

    task = "pose"
    branches = 8

    def __init__(self, name, chain, centre: np.ndarray):
        super().__init__(name, chain)
        self.centre = centre
        self.position = ThreeJointPosition(chain, centre, self.ref)
        self.wrist = Wrist(chain, 3, self.ref)
        arm = position_structure(chain, self.position)
        self.structure = {
            "spherical_rrp": "stanford",
            "elbow_3r": "elbow_spherical_wrist",
        }.get(arm, "general_spherical_wrist")
        if (
            arm == "general_3r"
            and self.position.kind == "intersect"
            and parallel(chain.w[1], chain.w[2])
        ):
            self.structure = "elbow_spherical_wrist"  # shoulder not at a right angle
        self.c_tool = chain.M[:3, :3].T @ (centre - chain.M[:3, 3])  # centre in tool0

    def _candidates(self, Ts):
        # the kernel's question first: packing imports the kernel module (numba, LAPACK)
        if (
            jit.use_numba(len(Ts), 1, COLD_MIN, KERNELS, "decoupled_skew")
            and (packed := self.skew_packed()) is not None
        ):
            from robokin.ik.analytic._general6r_kernels import decoupled_skew

            N = len(Ts)
            Q, ok = np.empty((N, 8, 6)), np.empty((N, 8), dtype=bool)
            decoupled_skew(np.array(Ts, dtype=float, order="C"), *packed, Q, ok)
            return Q, ok
        chain = self.chain
        N = Ts.shape[0]
        C = Ts[:, :3, :3] @ self.c_tool + Ts[:, :3, 3]
        Q3, ok3 = self.position.solve(C)  # (N, 4, 3)
        # the wrist needs Rd w6 and Rd x6 only, Rd = (R1 R2 R3)^T R_T R_M^T
        RT = Ts[:, :3, :3] @ chain.M[:3, :3].T
        vecs = np.stack([RT @ chain.w[5], RT @ self.wrist.x6], axis=1)[:, None]  # (N, 1, 2, 3)
        for k in range(3):
            vecs = unmove(chain, k, Q3[..., k, None], vecs)
        Qw, okw = self.wrist.solve_vectors(vecs[..., 0, :], vecs[..., 1, :])  # (N, 4, 2, 3)
        Q = np.concatenate([np.broadcast_to(Q3[:, :, None, :], Qw.shape), Qw], axis=-1)
        return Q.reshape(N, -1, 6), (ok3[..., None] & okw).reshape(N, -1)

    def skew_packed(self):
        """The kernel's arrays for skew axes 1, 2 (a quartic in q3, all revolute), or None."""
        try:
            return self._packed
        except AttributeError:
            pass
        pos, chain, packed = self.position, self.chain, None
        if pos.kind == "skew" and pos.degree == 4 and not any(chain.prismatic):
            from robokin.ik.analytic import _general6r_kernels as L

            S = np.zeros(L.S_SIZE)
            values = {
                L.S_CT: self.c_tool, L.S_O1: pos.o1, L.S_O2: pos.o2, L.S_U: pos.u,
                L.S_EA: pos.ea, L.S_EB: pos.eb, L.S_P0: pos.P0, L.S_X6: self.wrist.x6,
                L.S_G: pos.G, L.S_UINV: pos.Uinv, L.S_CC: pos.Cc, L.S_K: pos.K,
                L.S_C45: self.wrist.c45, L.S_W45: self.wrist.w45, L.S_REF: self.ref,
                L.S_ZERO: ZERO_TOL, L.S_TRIG_TOL: TRIG_ROOT_TOL,
            }  # fmt: skip
            for off, v in values.items():
                v = np.ravel(np.asarray(v, dtype=float))
                S[off : off + len(v)] = v
            arrays = (S, chain.w, chain.p, chain.M, chain.lower, chain.upper)
            packed = tuple(np.array(a, dtype=float, order="C") for a in arrays)
        self._packed = packed
        return packed


def unmove(chain: AxisLines, k: int, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Directions v rotated back by joint k at q (unchanged by a prismatic joint)."""
    if chain.prismatic[k]:
        return v
    return rotate(chain.w[k], v, np.cos(q), -np.sin(q))
