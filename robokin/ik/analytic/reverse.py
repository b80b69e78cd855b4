"""Chain reversal: an arm solved as the same arm read from the tool back to the base.

T = e1 ... en M reads backwards as T^-1 = M^-1 en^-1 ... e1^-1 =
e'1 ... e'n M' with joint k' = n + 1 - k on the line (M^-1 p_k, -R_M^T w_k),
the same joint value (the minus sign is in the direction) and M' = M^-1. So
a structure whose special axes are at the base (a spherical wrist as axes
1-3; axes 1, 2 meeting with 3-5 parallel) is, reversed, one whose special
axes are at the tool (the decoupled arm; the UR type), solved for T^-1 and
its q read backwards. The base class then verifies every candidate on the
arm itself.
"""

from __future__ import annotations

import numpy as np

from robokin.ik.analytic.base import Derived
from robokin.ik.analytic.chain import AxisLines


def reversed_lines(chain: AxisLines) -> AxisLines:
    """The axis lines of the chain read from tool0 back to base_link (see the module)."""
    Minv = np.linalg.inv(chain.M)
    R, t = Minv[:3, :3], Minv[:3, 3]
    return AxisLines(
        prismatic=chain.prismatic[::-1],
        w=-(chain.w[::-1] @ R.T),
        p=chain.p[::-1] @ R.T + t,
        M=Minv,
        lower=chain.lower[::-1].copy(),
        upper=chain.upper[::-1].copy(),
    )


class Reversed(Derived):
    """An arm solved by another structure's solver on its reversed chain.

    Args:
        name: The arm's name.
        chain: The arm's axis lines.
        inner: The solver built on ``reversed_lines(chain)``.

    """

    prefix = "reversed"

    def _candidates(self, Ts):
        Q, ok = self.inner._candidates(np.linalg.inv(Ts))
        return Q[..., ::-1], ok
