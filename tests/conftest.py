"""Shared fixtures: an independent DH product and random tables."""

from __future__ import annotations

import math

import numpy as np
import pytest


def dh_reference(alpha, a, d, theta, convention, beta=0.0):
    """Independent DH product, built from elementary rotations and translations.

    beta: Hayati's twist about y (dh: after Rx(alpha); mdh: after Rx(alpha)).
    """

    def Rz(t):
        return np.array(
            [
                [math.cos(t), -math.sin(t), 0, 0],
                [math.sin(t), math.cos(t), 0, 0],
                [0, 0, 1, 0],
                [0, 0, 0, 1],
            ]
        )

    def Rx(t):
        return np.array(
            [
                [1, 0, 0, 0],
                [0, math.cos(t), -math.sin(t), 0],
                [0, math.sin(t), math.cos(t), 0],
                [0, 0, 0, 1],
            ]
        )

    def Ry(t):
        return np.array(
            [
                [math.cos(t), 0, math.sin(t), 0],
                [0, 1, 0, 0],
                [-math.sin(t), 0, math.cos(t), 0],
                [0, 0, 0, 1],
            ]
        )

    def Tr(x, y, z):
        T = np.eye(4)
        T[:3, 3] = [x, y, z]
        return T

    if convention == "dh":
        return Rz(theta) @ Tr(0, 0, d) @ Tr(a, 0, 0) @ Rx(alpha) @ Ry(beta)
    return Rx(alpha) @ Ry(beta) @ Tr(a, 0, 0) @ Rz(theta) @ Tr(0, 0, d)


def rpy_reference(xyz, rpy):
    r, p, y = rpy
    Rx = np.array([[1, 0, 0], [0, math.cos(r), -math.sin(r)], [0, math.sin(r), math.cos(r)]])
    Ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
    Rz = np.array([[math.cos(y), -math.sin(y), 0], [math.sin(y), math.cos(y), 0], [0, 0, 1]])
    T = np.eye(4)
    T[:3, :3] = Rz @ Ry @ Rx
    T[:3, 3] = xyz
    return T


def reference_frames(table, q_moving):
    """Poses of link_0..link_N and tool0 from the table, independently of robokin.dh."""
    values = iter(q_moving)
    poses = [rpy_reference(table.base.xyz, table.base.rpy)]
    for row in table.rows:
        theta, d = row.theta, row.d
        if row.joint == "revolute":
            theta += next(values)
        elif row.joint == "prismatic":
            d += next(values)
        poses.append(
            poses[row.parent] @ dh_reference(row.alpha, row.a, d, theta, table.convention, row.beta)
        )
    frames = {f"link_{i}": T for i, T in enumerate(poses)}
    frames["tool0"] = poses[-1] @ rpy_reference(table.tool.xyz, table.tool.rpy)
    return frames


def pin_frames(urdf: str, table, q_moving) -> dict:
    """Every frame's pose (4, 4) of a URDF by Pinocchio, at the table's moving-row values."""
    import pinocchio as pin

    model = pin.buildModelFromXML(urdf)
    data = model.createData()
    q = np.zeros(model.nq)
    for i, value in zip(table.moving_rows, q_moving, strict=True):
        q[model.joints[model.getJointId(f"joint_{i}")].idx_q] = value
    pin.framesForwardKinematics(model, data, q)
    return {f.name: data.oMf[k].homogeneous for k, f in enumerate(model.frames)}


def random_q(rng, table) -> np.ndarray:
    """Random values of a table's moving rows, inside their limits."""
    rows = [table.rows[i - 1] for i in table.moving_rows]
    return np.array([rng.uniform(r.lower, r.upper) for r in rows])


def random_table_dict(rng, name="random_arm", n=None):
    """A random table file's data: both conventions, mixed joints, units, frames."""
    n = int(rng.integers(1, 8)) if n is None else n
    mm = rng.random() < 0.3
    deg = rng.random() < 0.3
    L = 1000.0 if mm else 1.0
    A = 180.0 / math.pi if deg else 1.0
    links = []
    for _ in range(n):
        kind = rng.choice(["revolute", "prismatic", "fixed"], p=[0.6, 0.25, 0.15])
        row = {
            "alpha": float(rng.choice([0, math.pi / 2, -math.pi / 2, rng.uniform(-3, 3)])) * A,
            "a": float(rng.uniform(-0.5, 0.5)) * L * (rng.random() < 0.7),
            "d": float(rng.uniform(-0.5, 0.5)) * L * (rng.random() < 0.6),
            "theta": float(rng.uniform(-math.pi, math.pi)) * A * (rng.random() < 0.5),
        }
        if rng.random() < 0.5 and kind != "fixed":
            row["sigma"] = int(kind == "prismatic")
        else:
            row["joint"] = str(kind)
        if kind == "prismatic":
            lo = float(rng.uniform(-0.3, 0.2))
            row["limits"] = [lo * L, (lo + float(rng.uniform(0.05, 0.5))) * L]
        elif kind == "revolute" and rng.random() < 0.5:
            lo = float(rng.uniform(-3, 0))
            row["limits"] = [lo * A, float(rng.uniform(0.1, 3)) * A]
        links.append(row)
    data = {
        "name": name,
        "convention": str(rng.choice(["dh", "mdh"])),
        "units": {"length": "mm" if mm else "m", "angle": "deg" if deg else "rad"},
        "links": links,
    }
    if rng.random() < 0.6:
        data["base"] = {
            "xyz": (rng.uniform(-0.3, 0.3, 3) * L).tolist(),
            "rpy": (rng.uniform(-3, 3, 3) * A).tolist(),
        }
    if rng.random() < 0.6:
        data["tool"] = {
            "xyz": (rng.uniform(-0.2, 0.2, 3) * L).tolist(),
            "rpy": (rng.uniform(-3, 3, 3) * A).tolist(),
        }
    return data


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)
