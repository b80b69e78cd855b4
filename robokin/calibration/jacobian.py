"""The identification Jacobian Phi = dk/dgamma (notes eq 88), two ways.

The model output for one pose is x = [p; r]: the position p of tool0 in
base_link [m] and, for full-pose data, its orientation, whose small changes
are rotation vectors in base_link [rad] (the log map of SO(3)): a change
dgamma moves the tool by dp = Phi_p dgamma and turns it by
exp([Phi_r dgamma]) R.

* :func:`phi_analytic` (the default) takes one FK pass and writes every column
  from the screw of the elementary motion the parameter drives: a DH row is
  Rz(theta) Tz(d) Tx(a) Rx(alpha) Ry(beta) (``dh``) or Rx(alpha) Ry(beta) Tx(a)
  Rz(theta) Tz(d) (``mdh``), so each parameter is a rotation about, or a translation along, a
  known line of the chain. A rotation about unit axis u through point c gives
  dp = u x (p - c), dr = u; a translation along u gives dp = u, dr = 0. The base
  and tool xyz are translations along the base_link and link_N axes; their
  roll, pitch, yaw are rotations about the axes of :func:`rpy_axes` through
  the frame's origin.
* :func:`phi_rebuild` is the design's way: perturb one parameter, rebuild the
  table, its URDF and the Pinocchio Robot, run FK, and take central
  differences. It is slow and exists to check the analytic one.
"""

from __future__ import annotations

import threading

import numpy as np

from robokin.calibration.model import ParamModel, rpy_axes
from robokin.kinematics.tree import linear_column
from robokin.spatial import log3

_CACHE: list = []  # the last few nominal (model, gamma, Q, orientation, Phi, T), read-only
_CACHE_SIZE = 3
_CACHE_MAX_ELEMENTS = 4_000_000  # larger Phi are not kept (memory)
_CACHE_LOCK = threading.Lock()


def phi_analytic(
    model: ParamModel, gamma: np.ndarray, Q: np.ndarray, orientation: bool
) -> tuple[np.ndarray, np.ndarray]:
    """Identification Jacobian from one FK pass (the last few results are reused).

    One calibration asks for Phi at the nominal parameters and the measured
    configurations several times (rank at the poses, the first solver step,
    the pose-quality index); at the nominal parameters the same arguments
    (equal arrays, the same model object) return the same read-only arrays
    instead of a new FK pass. See :func:`phi_analytic_uncached` for the
    arguments.
    """
    gamma = np.asarray(gamma, dtype=float)
    Q = np.asarray(Q, dtype=float)
    if not np.array_equal(gamma, model.gamma0):  # solver iterates do not repeat
        return phi_analytic_uncached(model, gamma, Q, orientation)
    with _CACHE_LOCK:
        for k, (m, g, q, o, Phi, T) in enumerate(_CACHE):
            if m is model and o == orientation and q.shape == Q.shape and np.array_equal(q, Q):
                if np.array_equal(g, gamma):
                    _CACHE.insert(0, _CACHE.pop(k))
                    return Phi, T
    Phi, T = phi_analytic_uncached(model, gamma, Q, orientation)
    if Phi.size <= _CACHE_MAX_ELEMENTS:
        Phi.setflags(write=False)
        T.setflags(write=False)
        with _CACHE_LOCK:
            _CACHE.insert(0, (model, gamma.copy(), Q.copy(), orientation, Phi, T))
            del _CACHE[_CACHE_SIZE:]
    return Phi, T


def phi_analytic_uncached(
    model: ParamModel, gamma: np.ndarray, Q: np.ndarray, orientation: bool
) -> tuple[np.ndarray, np.ndarray]:
    """Identification Jacobian from one FK pass.

    Args:
        model: The parameterised model.
        gamma: Parameter vector (5 N + 12,) where Phi is evaluated.
        Q: Active joint values (l, nq), SI.
        orientation: Also the orientation rows (full-pose data).

    Returns:
        ``Phi`` (l, k, P) with k = 3 (position) or 6 (position then rotation
        vector), P = model.size, rows in base_link; and the tool poses (l, 4, 4).
    """
    T, T_tool = model.frames(gamma, Q)
    n_poses, n = T_tool.shape[0], model.n_rows
    p = T_tool[:, :3, 3]
    J = np.zeros((n_poses, 6, model.size))

    def rotation(col: int, u: np.ndarray, c: np.ndarray) -> None:
        u = np.broadcast_to(u, p.shape)  # the joint Jacobian's column: [u x (p - c); u]
        J[:, :3, col] = linear_column(u, p - c, prismatic=False)
        J[:, 3:, col] = u

    def translation(col: int, u: np.ndarray) -> None:
        J[:, :3, col] = u

    for i in model.chain:  # rows off the path to link_N do not move tool0
        parent = T[model.parents[i - 1]]
        frame = T[i]
        ia, ial, idd, ith, ibe = (model.index(k, i) for k in ("a", "alpha", "d", "theta", "beta"))
        alpha, beta = gamma[ial], gamma[ibe]
        if model.convention == "dh":  # Rz(theta) Tz(d) | Tx(a) Rx(alpha) Ry(beta)
            rotation(ith, parent[:, :3, 2], parent[:, :3, 3])
            translation(idd, parent[:, :3, 2])
            # x and y of frame i before Ry(beta): Ry(beta) turns about y_i itself
            cb, sb = np.cos(beta), np.sin(beta)
            x_before = frame[:, :3, 0] * cb + frame[:, :3, 2] * sb
            translation(ia, x_before)
            rotation(ial, x_before, frame[:, :3, 3])
            rotation(ibe, frame[:, :3, 1], frame[:, :3, 3])
        else:  # Rx(alpha) Ry(beta) Tx(a) | Rz(theta) Tz(d)
            ca, sa = np.cos(alpha), np.sin(alpha)
            y_mid = parent[:, :3, 1] * ca + parent[:, :3, 2] * sa  # y after Rx(alpha)
            rotation(ial, parent[:, :3, 0], parent[:, :3, 3])
            rotation(ibe, y_mid, parent[:, :3, 3])
            # Tx(a) along x after Rx(alpha) Ry(beta) = x_{i-1} cos(beta) - z_mid sin(beta)
            z_mid = -parent[:, :3, 1] * sa + parent[:, :3, 2] * ca
            translation(ia, parent[:, :3, 0] * np.cos(beta) - z_mid * np.sin(beta))
            rotation(ith, frame[:, :3, 2], frame[:, :3, 3])
            translation(idd, frame[:, :3, 2])

    b = 5 * n
    base_axes = rpy_axes(gamma[b + 3 : b + 6])
    for k in range(3):
        J[:, k, b + k] = 1.0
        rotation(b + 3 + k, np.broadcast_to(base_axes[k], (n_poses, 3)), gamma[b : b + 3])
    t = 5 * n + 6
    R_N = T[n][:, :3, :3]
    tool_axes = rpy_axes(gamma[t + 3 : t + 6])
    for k in range(3):
        translation(t + k, R_N[:, :, k])
        J[:, 3:, t + 3 + k] = R_N @ tool_axes[k]  # about an axis through tool0: dp = 0
    if not orientation:
        J = J[:, :3]
    return J, T_tool


def phi_rebuild(
    model: ParamModel,
    gamma: np.ndarray,
    Q: np.ndarray,
    orientation: bool,
    columns=None,
    step: float = 1e-6,
) -> np.ndarray:
    """Identification Jacobian by central differences through a rebuilt model.

    Each perturbed parameter vector becomes a table
    (:meth:`ParamModel.table_from_gamma`), then a URDF (``urdf_from_table``),
    then a Pinocchio :class:`~robokin.kinematics.robot.RobotModel` whose ``fk_batch`` gives
    the tool poses.

    Args:
        model: The parameterised model.
        gamma: Parameter vector where Phi is evaluated.
        Q: Active joint values (l, nq).
        orientation: Also the orientation rows.
        columns: Parameter indices to differentiate (default: all); the
            other columns are left zero.
        step: Central-difference step [m or rad].

    Returns:
        ``Phi`` (l, k, P) as :func:`phi_analytic`.
    """
    from robokin.kinematics.robot import RobotModel as Robot

    def poses(g: np.ndarray) -> np.ndarray:
        table = model.table_from_gamma(g)
        return Robot.from_table(table).fk_batch(Q, frame="tool0")

    Q = np.atleast_2d(np.asarray(Q, dtype=float))
    k = 6 if orientation else 3
    J = np.zeros((len(Q), k, model.size))
    for col in range(model.size) if columns is None else columns:
        plus, minus = gamma.copy(), gamma.copy()
        plus[col] += step
        minus[col] -= step
        Tp, Tm = poses(plus), poses(minus)
        J[:, :3, col] = (Tp[:, :3, 3] - Tm[:, :3, 3]) / (2 * step)
        if orientation:
            dR = Tp[:, :3, :3] @ np.transpose(Tm[:, :3, :3], (0, 2, 1))
            J[:, 3:, col] = log3(dR) / (2 * step)
    return J
