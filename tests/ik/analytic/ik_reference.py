"""Independent references for the closed-form IK tests.

- ``fk_many``: a batched DH product written from the table's fields (not
  robokin.dh, not the solver's axis chain);
- ``brute_force``: Levenberg-Marquardt with finite-difference Jacobians from
  many seeded random starts inside the limits, on the task's residual,
  deduplicated (angles modulo 2 pi where the limits allow it);
- ``random_table``: random DH tables of one structure with other dimensions,
  theta/d offsets, base and tool poses and limits.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from conftest import rpy_reference

from robokin.dh.table import DHRow, DHTable, Pose
from robokin.ik import ik_all


def _dh_many(alpha, a, d, theta, convention):
    n = theta.shape[0]
    ca, sa = math.cos(alpha), math.sin(alpha)
    ct, st = np.cos(theta), np.sin(theta)
    A = np.zeros((n, 4, 4))
    A[:, 3, 3] = 1.0
    if convention == "dh":  # Rz(theta) Tz(d) Tx(a) Rx(alpha)
        A[:, 0] = np.stack([ct, -st * ca, st * sa, a * ct], -1)
        A[:, 1] = np.stack([st, ct * ca, -ct * sa, a * st], -1)
        A[:, 2, 1], A[:, 2, 2], A[:, 2, 3] = sa, ca, d
    else:  # Rx(alpha) Tx(a) Rz(theta) Tz(d)
        A[:, 0, 0], A[:, 0, 1], A[:, 0, 3] = ct, -st, a
        A[:, 1] = np.stack([st * ca, ct * ca, np.full(n, -sa), -sa * d], -1)
        A[:, 2] = np.stack([st * sa, ct * sa, np.full(n, ca), ca * d], -1)
    return A


def fk_many(table: DHTable, Q: np.ndarray) -> np.ndarray:
    """(n, 4, 4) tool0 poses in base_link at Q (n, nq), a serial table."""
    Q = np.atleast_2d(Q)
    T = np.broadcast_to(rpy_reference(table.base.xyz, table.base.rpy), (len(Q), 4, 4))
    k = 0
    for row in table.rows:
        theta = np.full(len(Q), row.theta)
        d = np.full(len(Q), row.d)
        if row.joint == "revolute":
            theta = theta + Q[:, k]
        elif row.joint == "prismatic":
            d = d + Q[:, k]
        k += row.joint != "fixed"
        T = T @ _dh_many(row.alpha, row.a, d, theta, table.convention)
    return T @ rpy_reference(table.tool.xyz, table.tool.rpy)


def residual(table: DHTable, task: str, T: np.ndarray, Tt: np.ndarray) -> np.ndarray:
    """Task residual (n, m) of poses T against one target Tt [m, rad]."""
    dp = T[:, :3, 3] - Tt[:3, 3]
    R, Rt = T[:, :3, :3], Tt[:3, :3]
    E = np.swapaxes(R, 1, 2) @ Rt
    rot = 0.5 * np.stack(
        [E[:, 2, 1] - E[:, 1, 2], E[:, 0, 2] - E[:, 2, 0], E[:, 1, 0] - E[:, 0, 1]], -1
    )
    rot = np.concatenate([rot, 0.25 * (3.0 - np.trace(E, axis1=1, axis2=2))[:, None]], -1)
    if task == "position":
        return dp
    if task == "wx,wy,wz":
        return rot
    if task == "pose":
        return np.concatenate([dp, rot], -1)
    Rb = rpy_reference(table.base.xyz, table.base.rpy)[:3, :3]  # planar: normal = base z
    dpb = dp @ Rb
    if task == "planar":
        return dpb[:, :2]
    M = Rb.T @ R @ Rt.T @ Rb
    dphi = np.stack([0.5 * (M[:, 1, 0] - M[:, 0, 1]), 0.5 * (2.0 - M[:, 0, 0] - M[:, 1, 1])], -1)
    return np.concatenate([dpb[:, :2], dphi], -1)


def brute_force(table, task, Tt, rng, starts=300, iterations=150, tol=1e-9):
    """Every solution found by LM from random starts inside the limits, deduplicated."""
    lo, hi = table.lower_limits(), table.upper_limits()
    per = periodic(table)
    mid = 0.5 * (lo + hi)
    q = rng.uniform(lo, hi, (starts, len(lo)))
    lam = np.full(starts, 1e-2)
    h = 1e-7

    def cost_of(q):
        r = residual(table, task, fk_many(table, q), Tt)
        return r, np.sum(r * r, -1)

    r, cost = cost_of(q)
    for _ in range(iterations):
        J = np.stack(
            [
                (residual(table, task, fk_many(table, q + h * e), Tt) - r) / h
                for e in np.eye(len(lo))
            ],
            -1,
        )
        JtJ = np.swapaxes(J, 1, 2) @ J
        g = np.einsum("nmi,nm->ni", J, r)
        A = JtJ + lam[:, None, None] * np.eye(len(lo))
        step = np.linalg.solve(A, g[..., None])[..., 0]
        qn = q - step
        qn = np.where(per, mid + np.mod(qn - mid + np.pi, 2 * np.pi) - np.pi, np.clip(qn, lo, hi))
        rn, cn = cost_of(qn)
        better = cn < cost
        q = np.where(better[:, None], qn, q)
        r = np.where(better[:, None], rn, r)
        cost = np.where(better, cn, cost)
        lam = np.where(better, np.maximum(lam / 3, 1e-10), np.minimum(lam * 4, 1e8))
    found = q[np.sqrt(cost) < tol]
    return dedupe(table, found)


def periodic(table) -> np.ndarray:
    """Joints whose angle is compared modulo 2 pi (revolute, limits spanning 2 pi or more)."""
    lo, hi = table.lower_limits(), table.upper_limits()
    kinds = [table.rows[i - 1].joint for i in table.active_rows]
    return np.array([k == "revolute" for k in kinds]) & (hi - lo >= 2 * np.pi - 1e-9)


def distance(table, q1, q2) -> float:
    d = np.abs(np.asarray(q1) - np.asarray(q2))
    per = periodic(table)
    d[per] = np.abs(np.mod(d[per] + np.pi, 2 * np.pi) - np.pi)
    return float(d.max())


def dedupe(table, qs, tol=1e-5):
    out = []
    for q in qs:
        if all(distance(table, q, p) > tol for p in out):
            out.append(q)
    return out


def same_sets(table, A, B, tol=1e-5) -> bool:
    """Whether two solution lists are equal as sets (modulo 2 pi where periodic)."""
    A, B = dedupe(table, A, tol), dedupe(table, B, tol)
    return len(A) == len(B) and all(min(distance(table, a, b) for b in B) < tol for a in A)


# ---------------------------------------------------------------- random tables


def _pose(rng, scale):
    return Pose(tuple(rng.uniform(-scale, scale, 3)), tuple(rng.uniform(-3, 3, 3)))


def _rev(rng, alpha, a, d, tight=None):
    theta = float(rng.uniform(-np.pi, np.pi)) * (rng.random() < 0.7)
    if tight is None:
        lo, hi = -np.pi, np.pi
    else:
        c = float(rng.uniform(-2, 2))
        lo, hi = c - tight, c + tight
    return DHRow(alpha=alpha, a=a, d=d, theta=theta, joint="revolute", lower=lo, upper=hi)


def _len(rng, lo=0.1, hi=0.6):
    return float(rng.choice([-1, 1]) * rng.uniform(lo, hi))


def _sign90(rng):
    return float(rng.choice([-1, 1])) * np.pi / 2


STRUCTURES = (
    "planar_2r",
    "planar_3r",
    "elbow_3r",
    "general_3r",
    "spherical_rrp",
    "general_rrp",
    "spherical_wrist",
    "stanford",
    "elbow_spherical_wrist",
    "general_spherical_wrist",
    "ur_parallel",
)


def random_table(rng, structure: str, tight: float | None = None) -> DHTable:
    """A random standard-DH table of a structure (other dimensions, offsets, frames)."""
    R = lambda alpha, a, d: _rev(rng, alpha, a, d, tight)  # noqa: E731
    flat = lambda: float(rng.choice([0.0, np.pi]))  # noqa: E731
    off = lambda: float(rng.uniform(-0.3, 0.3))  # noqa: E731
    if structure == "planar_2r":
        rows = [R(flat(), _len(rng), off()), R(flat(), _len(rng), off())]
    elif structure == "planar_3r":
        rows = [R(flat(), _len(rng), off()) for _ in range(3)]
    elif structure == "elbow_3r":
        rows = [
            R(_sign90(rng), 0.0, off()),
            R(flat(), _len(rng), off()),
            R(rng.uniform(-3, 3), _len(rng), off()),
        ]
    elif structure == "general_3r":
        rows = [
            R(float(rng.uniform(0.3, 1.3)) * rng.choice([-1, 1]), _len(rng), off())
            for _ in range(3)
        ]
    elif structure in ("spherical_rrp", "stanford"):
        lo = float(rng.uniform(0.1, 0.4))
        p = DHRow(
            alpha=float(rng.choice([0, _sign90(rng)])),
            a=0.0,
            d=off(),
            theta=0.0,
            joint="prismatic",
            lower=lo,
            upper=lo + float(rng.uniform(0.3, 0.8)),
        )
        if structure == "stanford":
            p = DHRow(
                alpha=_sign90(rng),
                a=0.0,
                d=p.d,
                theta=0.0,
                joint="prismatic",
                lower=p.lower,
                upper=p.upper,
            )
        rows = [R(_sign90(rng), 0.0, off()), R(_sign90(rng), _len(rng, 0, 0.3), off()), p]
    elif structure == "general_rrp":
        lo = float(rng.uniform(-0.2, 0.2))
        p = DHRow(
            alpha=float(rng.uniform(-3, 3)),
            a=_len(rng, 0, 0.2),
            d=off(),
            theta=0.0,
            joint="prismatic",
            lower=lo,
            upper=lo + float(rng.uniform(0.3, 0.8)),
        )
        rows = [
            R(float(rng.uniform(0.3, 1.3)) * rng.choice([-1, 1]), _len(rng), off()),
            R(float(rng.uniform(0.3, 1.3)) * rng.choice([-1, 1]), _len(rng), off()),
            p,
        ]
    elif structure == "spherical_wrist":
        rows = [
            R(_sign90(rng), 0.0, off()),
            R(_sign90(rng), 0.0, 0.0),
            R(rng.uniform(-3, 3), _len(rng), off()),
        ]
    else:
        rows = []
    if structure in ("stanford", "elbow_spherical_wrist", "general_spherical_wrist"):
        if structure == "elbow_spherical_wrist":
            rows = [
                R(_sign90(rng), 0.0, off()),
                R(flat(), _len(rng), off()),
                R(_sign90(rng), _len(rng, 0, 0.1), off()),
            ]
        elif structure == "general_spherical_wrist":
            rows = [
                R(float(rng.uniform(0.3, 1.3)) * rng.choice([-1, 1]), _len(rng), off())
                for _ in range(2)
            ]
            rows.append(R(_sign90(rng), _len(rng), off()))
        rows += [
            R(_sign90(rng), 0.0, _len(rng, 0.2, 0.5)),
            R(_sign90(rng), 0.0, 0.0),
            R(rng.uniform(-3, 3), _len(rng), off()),
        ]
    if structure == "ur_parallel":
        rows = [
            R(_sign90(rng), _len(rng, 0, 0.1), off()),
            R(flat(), _len(rng, 0.2, 0.6), off()),
            R(flat(), _len(rng, 0.2, 0.6), off()),
            R(_sign90(rng), 0.0, _len(rng, 0.05, 0.2)),
            R(_sign90(rng), 0.0, _len(rng, 0.05, 0.2)),
            R(rng.uniform(-3, 3), _len(rng, 0, 0.1), off()),
        ]
    return serial_table(rng, rows, f"random_{structure}")


def serial_table(rng, rows, name: str) -> DHTable:
    """A standard-DH serial table of these rows, with random base and tool poses."""
    rows = [replace(r, parent=i) for i, r in enumerate(rows)]
    return DHTable(
        name=name, convention="dh", rows=tuple(rows), base=_pose(rng, 0.3), tool=_pose(rng, 0.2)
    )


# ---- the numerical union: every solution a 256-start search finds, modulo 2 pi

STARTS = 256


def wrapped(Q):
    return np.mod(np.asarray(Q) + np.pi, 2 * np.pi) - np.pi


def dedupe_mod_2pi(Q, tol=1e-5):
    out = []
    for q in wrapped(Q):
        if not any(np.abs(wrapped(q - k)).max() < tol for k in out):
            out.append(q)
    return out


def numerical_union(robot, T, rng):
    seeds = robot.lower + rng.random((STARTS, robot.nq)) * (robot.upper - robot.lower)
    Ts = np.broadcast_to(T, (STARTS, 4, 4))
    result = robot.ik_batch(Ts, q0=seeds)
    # polished from where it stopped (1e-6), so that near a singularity q is sharp too
    polished = robot.ik_batch(Ts, q0=result.q, tol_position=1e-11, tol_orientation=1e-11)
    return dedupe_mod_2pi(polished.q[result.success & polished.success])


def check_against_the_references(robot, q, rng, union=True):
    T = robot.fk(q)
    sols = ik_all(robot, T)
    assert any(np.abs(wrapped(s - q)).max() < 1e-7 for s in sols)
    for s in sols:
        assert np.all((s >= robot.lower) & (s <= robot.upper))
        A = robot.fk(s)
        assert np.abs(A - T).max() < 1e-10
    if union:
        numerical = numerical_union(robot, T, rng)
        assert len(dedupe_mod_2pi(sols)) == len(sols)
        for a in numerical:  # every numerical solution is a closed-form one
            assert any(np.abs(wrapped(a - s)).max() < 1e-5 for s in sols)
        for s in sols:  # and the search, 256 starts, finds every closed-form one
            assert any(np.abs(wrapped(a - s)).max() < 1e-5 for a in numerical)
