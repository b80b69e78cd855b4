"""Forward kinematics of a DH table whose numbers vary (calibration, DH error studies).

:class:`DHChain` keeps the structure of a serial or tree table (convention,
parents, which rows move and how); :class:`DHParams` holds its numbers as
arrays. :meth:`DHChain.frames` evaluates every DH frame for many
configurations: each row is split by :func:`robokin.dh.transforms.split_params`
into its constant parts before and after the joint motion (the split the URDF
writer uses), and the motion is applied by
:func:`robokin.kinematics.tree.apply_joint`, the numpy joint application of
the batch FK. So a DH table's FK is the same arithmetic whether its numbers
come from the table file, a calibration's parameter vector or a perturbation.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from robokin.dh.table import DHTable
from robokin.dh.transforms import split_params
from robokin.errors import TableError
from robokin.kinematics.tree import PRISMATIC, REV_Z, apply_joint

#: The row numbers of :class:`DHParams`, in this order.
ROW_KINDS = ("a", "alpha", "d", "theta", "beta")
_E_Z = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True)
class DHParams:
    """The numbers of a DH table.

    Attributes:
        a, d: (N,) lengths and offsets of the rows [m].
        alpha, theta, beta: (N,) twists, angles and Hayati's twists [rad].
        base: (4, 4) pose of ``link_0`` in ``base_link``.
        tool: (4, 4) pose of ``tool0`` in ``link_N``.

    """

    a: np.ndarray
    alpha: np.ndarray
    d: np.ndarray
    theta: np.ndarray
    beta: np.ndarray
    base: np.ndarray
    tool: np.ndarray

    @classmethod
    def from_table(cls, table: DHTable) -> DHParams:
        """The numbers of ``table``."""
        rows = {k: np.array([getattr(r, k) for r in table.rows], float) for k in ROW_KINDS}
        return cls(**rows, base=table.base.matrix(), tool=table.tool.matrix())

    def shifted(self, **deltas: np.ndarray) -> DHParams:
        """These numbers with (N,) ``deltas`` added to the named rows' kinds (a=, theta=, ...)."""
        new = {k: getattr(self, k) + np.asarray(v, float) for k, v in deltas.items()}
        return replace(self, **new)

    def table(self, nominal: DHTable) -> DHTable:
        """``nominal`` (name, structure, limits) with these row numbers (base and tool kept)."""
        rows = tuple(
            replace(r, **{k: float(getattr(self, k)[i]) for k in ROW_KINDS})
            for i, r in enumerate(nominal.rows)
        )
        return replace(nominal, rows=rows)


class DHChain:
    """The structure of a serial (or tree) DH table, for FK with any numbers.

    Args:
        table: The table (only its structure is kept: convention, parents,
            joint types, active rows).

    Raises:
        TableError: A closed chain (its passive joints follow the loop
            closure, not a product of rows).

    Attributes:
        n_rows: N, the number of rows.
        parents: (N,) parent row of each row (0: ``link_0``).
        q_index: (N,) column of Q that drives each row (-1: a fixed row).
        revolute, prismatic: (N,) bool joint types.
        path: Rows on the path link_0 -> link_N, in order.

    """

    def __init__(self, table: DHTable):
        if table.is_closed_chain or table.passive_rows:
            raise TableError(
                "a closed chain (loops, passive joints) has no DH-product FK: "
                "its passive joints follow the loop closure",
                source=table.source or table.name,
            )
        self.convention = table.convention
        self.n_rows = table.n_rows
        self.parents = np.array([r.parent for r in table.rows], dtype=int)
        column = {row: k for k, row in enumerate(table.active_rows)}
        self.q_index = np.array([column.get(i, -1) for i in range(1, self.n_rows + 1)])
        self.revolute = np.array([r.joint == "revolute" for r in table.rows])
        self.prismatic = np.array([r.joint == "prismatic" for r in table.rows])
        path, k = [], self.n_rows
        while k > 0:
            path.append(k)
            k = int(self.parents[k - 1])
        self.path = tuple(sorted(path))

    def frames(self, params: DHParams, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World poses of every DH frame and of ``tool0``.

        Args:
            params: The table's numbers.
            Q: Active joint values (l, nq) [rad or m].

        Returns:
            ``T`` (N + 1, l, 4, 4): poses of link_0 .. link_N in base_link;
            ``T_tool`` (l, 4, 4): pose of tool0 in base_link.

        """
        Q = np.atleast_2d(np.asarray(Q, dtype=float))
        n_poses = Q.shape[0]
        T = np.empty((self.n_rows + 1, n_poses, 4, 4))
        T[0] = params.base
        T[1:, :, 3, :] = (0.0, 0.0, 0.0, 1.0)
        still = np.zeros(n_poses)
        for i in range(self.n_rows):
            pre, post = split_params(
                params.a[i],
                params.alpha[i],
                params.d[i],
                params.theta[i],
                self.convention,
                params.beta[i],
            )
            k = self.q_index[i]
            q = Q[:, k] if k >= 0 else still
            kind = PRISMATIC if self.prismatic[i] else REV_Z
            parent = T[self.parents[i]]
            R, p = apply_joint(
                parent[:, :3, :3], parent[:, :3, 3].copy(), pre[:3, :3], pre[:3, 3], kind, _E_Z, q
            )
            flat = R.reshape(3 * n_poses, 3)
            T[i + 1, :, :3, 3] = p + (flat @ post[:3, 3]).reshape(n_poses, 3)
            T[i + 1, :, :3, :3] = (flat @ post[:3, :3]).reshape(n_poses, 3, 3)
        return T, T[self.n_rows] @ params.tool

    def tool_poses(self, params: DHParams, Q: np.ndarray) -> np.ndarray:
        """Poses (l, 4, 4) of tool0 in base_link for configurations Q (l, nq)."""
        return self.frames(params, Q)[1]


__all__ = ["ROW_KINDS", "DHChain", "DHParams"]
