"""General 6R inverse kinematics: ms per target for all solutions; counts vs a numerical union.

Arms: catalog arms with every DH parameter (alpha, a, d, theta) moved by a seeded
uniform draw of up to ``--size`` (1e-3: a calibrated arm), and the PUMA 560 moved
by 0.1 (an arm far from any closed-form structure). Per arm, on the same seeded
targets (FK of random q inside the limits):

- ``all``: ``solver.solve_batch(Ts)``, what ``ik_all`` runs: every solution,
  checked by FK (for a calibrated arm the elimination and the idealised twin's
  polished candidates; for the far arm the elimination alone);
- ``elim``: the general 6R elimination alone (``GeneralSixR``);
- ``twin``: the idealised twin's polished closed form alone (the former solver);
- ``np join``: ``all`` with the candidates joined in numpy (``Nearby.numpy_candidates``,
  the path before the join was compiled; the other kernels as in ``all``);
- ``single``: ``solve_batch`` on one target per call (N = 1), median over calls;
  ``np 1``: the same with the numpy join; ``ik_all``: ``robot.ik_all(T)``, median;
- ``cpu``: the process time of ``all`` per target (numpy's threads included;
  on a loaded machine it is closer to the idle wall time than the wall time is).

Each is run ``--repeat`` times, interleaved, and the best time per target is
printed, with the share of targets whose generating q is found and the mean
number of solutions. Then, on the first ``--union`` targets, the solution set is
compared with the union of a 256-start numerical search (``robot.ik_batch`` from
random q0 inside the limits, polished to 1e-11, deduplicated modulo 2 pi):
targets where the numerical union found a solution the closed form did not
(``num>cf``), and the reverse (``cf>num``, with the smallest singular value of J
at the solutions the search missed).

    python scripts/bench_ik_general.py [--targets 1000] [--union 30] [--repeat 3] [--size 1e-3]
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace

import numpy as np

import robokin
from robokin.catalog import load_table
from robokin.ik.all_solutions import solver_of
from robokin.ik.analytic.nearby import Nearby

STARTS = 256


class NumpyJoin(Nearby):
    """A calibrated arm's solver with its candidates joined in numpy (the former path)."""

    def _candidates(self, Ts):
        return self.numpy_candidates(Ts)


def perturbed(name: str, rng, size: float):
    table = load_table(name)
    rows = tuple(
        replace(
            r,
            **{
                k: float(getattr(r, k) + rng.uniform(-size, size))
                for k in "alpha a d theta".split()
            },
        )
        for r in table.rows
    )
    return robokin.load(replace(table, name=f"{name}_moved", rows=rows))


def wrapped(Q):
    return np.mod(np.asarray(Q) + np.pi, 2 * np.pi) - np.pi


def found_rate(S, ok, Q) -> float:
    d = np.abs(wrapped(S - Q[:, None])).max(axis=-1)
    return float(np.mean(np.any(ok & (d < 1e-7), axis=-1)))


def numerical_union(robot, T, rng) -> list[np.ndarray]:
    seeds = robot.lower + rng.random((STARTS, robot.nq)) * (robot.upper - robot.lower)
    Ts = np.broadcast_to(T, (STARTS, 4, 4))
    r = robot.ik_batch(Ts, q0=seeds)
    p = robot.ik_batch(Ts, q0=r.q, tol_position=1e-11, tol_orientation=1e-11)
    out: list[np.ndarray] = []
    for q in wrapped(p.q[r.success & p.success]):
        if not any(np.abs(wrapped(q - k)).max() < 1e-5 for k in out):
            out.append(q)
    return out


def timed(fn, repeat: int) -> tuple[float, float]:
    """Best wall and best process (CPU) time of ``repeat`` runs [s]."""
    wall = cpu = np.inf
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        fn()
        wall, cpu = min(wall, time.perf_counter() - t), min(cpu, time.process_time() - c)
    return wall, cpu


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--targets", type=int, default=1000)
    ap.add_argument("--union", type=int, default=30)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--size", type=float, default=1e-3)
    ap.add_argument("--single", type=int, default=200, help="targets for the N = 1 calls")
    args = ap.parse_args()
    rng = np.random.default_rng(20261220)
    arms = [(n, args.size) for n in ("puma560", "ur5", "anthropomorphic_6r")] + [("puma560", 0.1)]
    print(f"{args.targets} targets per arm, best of {args.repeat}; ms per target (all solutions)")
    print(
        f"{'arm':<26} {'structure':<30} {'all':>7} {'cpu':>7} {'np join':>7} {'elim':>7}"
        f" {'twin':>7} {'single':>7} {'np 1':>7} {'ik_all':>7} {'found':>7} {'sols':>5}"
    )
    rows = []
    for name, size in arms:
        robot = perturbed(name, rng, size)
        solver = solver_of(robot)
        Q = robot.lower + rng.random((args.targets, 6)) * (robot.upper - robot.lower)
        Ts = robot.fk_batch(Q)
        solver.solve_batch(Ts[:4])  # first-call set-up (LAPACK, FK kernel) outside the timing
        parts = {"all": solver}
        if isinstance(solver, Nearby) and solver.general is not None:
            parts["np join"] = NumpyJoin(solver.name, solver.chain, solver.inner, solver.general)
            parts["elim"] = solver.general
            parts["twin"] = Nearby(solver.name, solver.chain, solver.inner)
        times = {k: np.inf for k in parts}
        cpu = np.inf
        for _ in range(args.repeat):  # interleaved
            for k, s in parts.items():
                wall, c = timed(lambda s=s, Ts=Ts: s.solve_batch(Ts), 1)
                times[k] = min(times[k], wall)
                cpu = min(cpu, c) if k == "all" else cpu
        S, ok = solver.solve_batch(Ts)
        single = {"single": solver.solve_batch, "ik_all": lambda T, r=robot: r.ik_all(T[0])}
        if "np join" in parts:
            single["np 1"] = parts["np join"].solve_batch
        calls = {k: [] for k in single}
        for T in Ts[: args.single]:  # interleaved
            for k, fn in single.items():
                t = time.perf_counter()
                fn(T[None])
                calls[k].append(time.perf_counter() - t)
        ms = {k: 1e3 * v / args.targets for k, v in times.items()}
        ms.update({k: 1e3 * np.median(v) for k, v in calls.items()})
        cell = lambda k, ms=ms: f"{ms[k]:7.3f}" if k in ms else f"{'-':>7}"  # noqa: E731
        print(
            f"{name + f' +-{size:g}':<26} {solver.structure:<30} {cell('all')}"
            f" {1e3 * cpu / args.targets:7.3f} {cell('np join')} {cell('elim')} {cell('twin')}"
            f" {cell('single')} {cell('np 1')} {cell('ik_all')} {found_rate(S, ok, Q):7.2%}"
            f" {ok.sum(axis=1).mean():5.2f}"
        )
        rows.append((name, size, robot, S, ok, Ts))
    if args.union <= 0:
        return
    print(f"\nagainst a {STARTS}-start numerical union, first {args.union} targets per arm")
    head = f"{'arm':<26} {'cf sols':>8} {'num sols':>9} {'num>cf':>7} {'cf>num':>7}"
    print(head + "  sigma_min(J) there")
    for name, size, robot, S, ok, Ts in rows:
        n_cf = n_num = more_num = more_cf = 0
        sigmas = []
        for i in range(min(args.union, len(Ts))):
            sols = list(S[i][ok[i]])
            num = numerical_union(robot, Ts[i], rng)
            n_cf, n_num = n_cf + len(sols), n_num + len(num)
            close = lambda a, B: any(np.abs(wrapped(a - b)).max() < 1e-5 for b in B)  # noqa: E731
            more_num += any(not close(a, sols) for a in num)
            missed = [s for s in sols if not close(s, num)]
            more_cf += bool(missed)
            sigmas += [np.linalg.svd(robot.jacobian(s), compute_uv=False)[-1] for s in missed]
        k = min(args.union, len(Ts))
        sig = ", ".join(f"{v:.1e}" for v in sigmas) or "-"
        print(
            f"{name + f' +-{size:g}':<26} {n_cf / k:8.2f} {n_num / k:9.2f} {more_num:7d}"
            f" {more_cf:7d}  {sig}"
        )


if __name__ == "__main__":
    main()
