"""A URDF sub-chain as a calibration model: joint placements, offsets, frame, markers.

The chain is the URDF's joints from ``base`` down to ``tip`` (fixed ones
included). Its parameters, in this order:

- ``placements``: per moving joint ``J``, a correction of its origin in the
  parent link, ``J.x, J.y, J.z`` [m] and ``J.roll, J.pitch, J.yaw`` [rad]:
  origin' = origin @ T(xyz) @ R(rpy) (URDF rpy, small corrections);
- ``offsets``: per moving joint ``J.offset`` [rad or m], the joint's zero
  offset: the joint moves by q + offset when it reads q;
- ``frame``: ``frame.x..frame.yaw``, a correction of the measurement frame
  T_meas_base applied on the left: T_meas_base' = T(xyz) R(rpy) @ T_meas_base
  (re-centred at every step by :func:`robokin.calibration.chain_fit.fit_chain`);
- ``markers``: ``m<k>.x, m<k>.y, m<k>.z`` [m], each marker in the tip link;
- ``elasticity``: per moving joint ``J.compliance`` [rad/(N m) or m/N], a
  deflection proportional to the torque (force) gravity exerts on the joint:
  the joint stands at q + offset + compliance * tau(q), tau from the URDF's
  inertias (minus Pinocchio's generalized gravity, every joint outside the
  chain at its neutral value, gravity along -z of the URDF's root link), so
  a joint that gives way under its load has a positive compliance. A chain
  built without the URDF text has tau = 0 (the parameters have no effect).

The FK is a vectorised numpy product of the joint origins and motions (the
tests check it against Pinocchio on the same URDF).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robokin.dh.transforms import T_from_xyz_rpy
from robokin.errors import RobokinError
from robokin.extract.urdf_chain import UrdfJoint, UrdfTree

CHAIN_GROUPS = ("placements", "offsets", "frame", "markers", "full_params", "elasticity")
GROUP_ALIASES = {"dh": ("placements", "offsets"), "base": ("frame",), "tool": ("markers",)}
SIX = ("x", "y", "z", "roll", "pitch", "yaw")


@dataclass(frozen=True)
class ChainParameter:
    """One scalar of a chain's parameter vector (name, group, unit, joint or marker)."""

    name: str
    group: str
    unit: str
    owner: str


def parse_chain_groups(text: str) -> tuple[str, ...]:
    """``--identify`` for a URDF chain (groups of :data:`CHAIN_GROUPS`, or their aliases).

    ``dh`` means placements and offsets; ``base`` and ``tool`` mean ``frame``
    (the base link's pose in the measurement frame) and ``markers`` (the
    points on the tip link), as for a table. ``full_params`` is FIGAROH's
    level: the placements the tip origin determines, chosen as
    :mod:`robokin.calibration.chain_select` says.

    Raises:
        RobokinError: An unknown group.
    """
    out: list[str] = []
    for item in (t.strip() for t in text.split(",")):
        for g in GROUP_ALIASES.get(item, (item,)):
            if g not in CHAIN_GROUPS:
                raise RobokinError(
                    f"unknown group {item!r}; valid for a URDF chain: "
                    + ", ".join(CHAIN_GROUPS + tuple(GROUP_ALIASES)),
                    source="--identify",
                )
            if g not in out:
                out.append(g)
    if not out:
        raise RobokinError("give at least one group", source="--identify")
    return tuple(g for g in CHAIN_GROUPS if g in out)


def apply_fix_free(candidates: np.ndarray, names: list[str], fix=(), free=()) -> np.ndarray:
    """``candidates`` with the parameters named in ``free`` added and those in ``fix`` removed.

    Raises:
        RobokinError: A name that is not a parameter (``--fix`` / ``--free``).
    """
    out = candidates.copy()
    index = {n: k for k, n in enumerate(names)}
    for option, items, value in (("--free", free, True), ("--fix", fix, False)):
        for item in items:
            if item not in index:
                import difflib

                close = difflib.get_close_matches(item, names, 3)
                hint = f"; did you mean {', '.join(close)}?" if close else ""
                raise RobokinError(f"no parameter {item!r}{hint}", source=option)
            out[index[item]] = value
    return out


def _axis_motion(axis: np.ndarray, value: np.ndarray, prismatic: bool) -> np.ndarray:
    """(l, 4, 4) motions of a joint about/along a unit ``axis`` by ``value`` (l,)."""
    n = len(value)
    T = np.zeros((n, 4, 4))
    T[:, 3, 3] = 1.0
    if prismatic:
        T[:, 0, 0] = T[:, 1, 1] = T[:, 2, 2] = 1.0
        T[:, :3, 3] = value[:, None] * axis
        return T
    c, s = np.cos(value), np.sin(value)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    T[:, :3, :3] = np.eye(3) + s[:, None, None] * K + (1 - c)[:, None, None] * (K @ K)
    return T


class ChainModel:
    """The serial sub-chain ``base`` -> ``tip`` of a URDF, with K markers on the tip.

    Args:
        tree: The URDF's links and joints.
        base: Base link name.
        tip: Tip link name (below ``base``).
        markers: Marker names (``m1`` ...).
        urdf_text: The URDF text, for the gravity torques of ``elasticity``
            (None: no torques, those parameters have no effect).
    """

    def __init__(
        self,
        tree: UrdfTree,
        base: str,
        tip: str,
        markers: tuple[str, ...],
        urdf_text: str | None = None,
    ):
        tree.check_link(base, "--base")
        tree.check_link(tip, "--tip")
        self.tree, self.base, self.tip = tree, base, tip
        self.joints: list[UrdfJoint] = tree.path(base, tip)
        for j in self.joints:
            if j.kind not in ("revolute", "continuous", "prismatic", "fixed") or j.mimic:
                raise RobokinError(
                    f"joint {j.name!r} ({j.kind}{', mimic' if j.mimic else ''}) cannot be "
                    "calibrated: the chain must be revolute, prismatic and fixed joints",
                    source=tree.source,
                )
        self.moving = [j for j in self.joints if j.is_moving]
        if not self.moving:
            raise RobokinError(f"no moving joint from {base!r} to {tip!r}", source=tree.source)
        self.joint_names = [j.name for j in self.moving]
        self.markers = tuple(markers)
        params = []
        for j in self.moving:
            for key in SIX:
                unit = "m" if key in "xyz" else "rad"
                params.append(ChainParameter(f"{j.name}.{key}", "placements", unit, j.name))
        for j in self.moving:
            unit = "m" if j.kind == "prismatic" else "rad"
            params.append(ChainParameter(f"{j.name}.offset", "offsets", unit, j.name))
        for key in SIX:
            params.append(
                ChainParameter(f"frame.{key}", "frame", "m" if key in "xyz" else "rad", "")
            )
        for m in self.markers:
            for key in "xyz":
                params.append(ChainParameter(f"{m}.{key}", "markers", "m", m))
        for j in self.moving:
            unit = "m/N" if j.kind == "prismatic" else "rad/(N m)"
            params.append(ChainParameter(f"{j.name}.compliance", "elasticity", unit, j.name))
        self.parameters = tuple(params)
        self.names = [p.name for p in params]
        self.size = len(params)
        nm = len(self.moving)
        self.sl_place = slice(0, 6 * nm)
        self.sl_offset = slice(6 * nm, 7 * nm)
        self.sl_frame = slice(7 * nm, 7 * nm + 6)
        self.sl_markers = slice(7 * nm + 6, 7 * nm + 6 + 3 * len(self.markers))
        self.sl_elastic = slice(self.sl_markers.stop, self.size)
        self.urdf_text = urdf_text
        self._torques: tuple[bytes, np.ndarray] | None = None

    def mask(self, groups) -> np.ndarray:
        """Boolean mask of the parameters in ``groups``."""
        return np.array([p.group in groups for p in self.parameters])

    def origins(self, theta: np.ndarray) -> list[np.ndarray]:
        """Corrected (4, 4) origins of every chain joint (fixed ones unchanged)."""
        out, k = [], 0
        place = theta[self.sl_place].reshape(-1, 6)
        for j in self.joints:
            if j.is_moving:
                d = place[k]
                out.append(j.origin @ T_from_xyz_rpy(d[:3], d[3:]))
                k += 1
            else:
                out.append(j.origin)
        return out

    def torques(self, Q: np.ndarray) -> np.ndarray:
        """Torques [N m] (forces [N]) gravity exerts on the joints (l, n) at joint values Q.

        Zero without the URDF text; the last result is cached (a fit calls this
        with the same Q many times).
        """
        Q = np.atleast_2d(np.asarray(Q, dtype=float))
        if self.urdf_text is None:
            return np.zeros(Q.shape)
        key = Q.tobytes()
        if self._torques is None or self._torques[0] != key:
            self._torques = (key, gravity_torques(self.urdf_text, self.joint_names, Q))
        return self._torques[1]

    def joint_values(self, theta: np.ndarray, Q: np.ndarray) -> np.ndarray:
        """Where the joints are (l, n): q + offset, + compliance * tau when it is nonzero."""
        Q = np.atleast_2d(np.asarray(Q, dtype=float))
        c = theta[self.sl_elastic]
        out = Q + theta[self.sl_offset]
        return out + c * self.torques(Q) if np.any(c) else out

    def tip_poses(self, theta: np.ndarray, Q: np.ndarray) -> np.ndarray:
        """Poses (l, 4, 4) of the tip link in the base link for joint values Q (l, n)."""
        Q = self.joint_values(theta, Q)
        T = np.broadcast_to(np.eye(4), (len(Q), 4, 4)).copy()
        k = 0
        for j, origin in zip(self.joints, self.origins(theta), strict=True):
            T = T @ origin
            if j.is_moving:
                T = T @ _axis_motion(j.axis, Q[:, k], j.kind == "prismatic")
                k += 1
        return T

    def marker_points(self, theta: np.ndarray) -> np.ndarray:
        """Marker positions (K, 3) in the tip link."""
        return theta[self.sl_markers].reshape(-1, 3)

    def predict(self, theta: np.ndarray, T_meas_base: np.ndarray, Q: np.ndarray) -> np.ndarray:
        """Predicted marker positions (l, K, 3) in the measurement frame [m]."""
        d = theta[self.sl_frame]
        F = T_from_xyz_rpy(d[:3], d[3:]) @ T_meas_base
        T = F @ self.tip_poses(theta, Q)
        m = self.marker_points(theta)
        return np.einsum("lij,kj->lki", T[:, :3, :3], m) + T[:, None, :3, 3]


def gravity_torques(urdf_text: str, joint_names: list[str], Q: np.ndarray) -> np.ndarray:
    """The torques (forces) gravity exerts on the named joints (l, n) [N m or N].

    Minus Pinocchio's generalized gravity (the torque that holds the arm):
    the direction the joint is pulled. Every other joint of the URDF is at
    its neutral value; gravity is (0, 0, -9.81) m/s^2 in the root link.

    Raises:
        RobokinError: Pinocchio cannot build the URDF (or it fails robokin's checks).
    """
    import pinocchio as pin

    from robokin.description.model_io import model_from_urdf

    try:
        model = model_from_urdf(urdf_text, "the URDF")
    except RobokinError as err:
        raise RobokinError(
            f"no gravity torques for the compliances: {err}", source="--identify elasticity"
        ) from err
    data = model.createData()
    q = pin.neutral(model)
    joints = [model.joints[model.getJointId(n)] for n in joint_names]
    out = np.empty((len(Q), len(joints)))
    for row, values in enumerate(np.atleast_2d(Q)):
        for j, v in zip(joints, values, strict=True):
            if j.nq == 2:  # a continuous joint: (cos, sin)
                q[j.idx_q : j.idx_q + 2] = np.cos(v), np.sin(v)
            else:
                q[j.idx_q] = v
        g = pin.computeGeneralizedGravity(model, data, q)
        out[row] = [-g[j.idx_v] for j in joints]
    return out
