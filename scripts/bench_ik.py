"""Inverse-kinematics benchmark: the protocol TRAC-IK publishes, per arm, in one run.

Per arm: N random q inside the limits (seeded), target = FK(q) of tool0, seed at
mid-limits; success = position error <= 1e-6 m and orientation error <= 1e-6 rad
(checked here with Pinocchio's FK, not the solver's own numbers) and q inside
the limits. Solvers:

- numerical single: ``robot.ik(T)`` in a Python loop (N = 1 each call);
- numerical batch: ``robot.ik_batch(Ts)`` (the numba kernel, prange over targets);
- closed form: ``solver.solve_batch(Ts)`` when ``robokin.ik.analytic.solver_for``
  gives one; success = some returned solution reaches the target; "generating q
  found" = the q that made the target is among the solutions (up to 1e-6, revolute
  joints modulo 2 pi: ``solve_batch`` returns one solution per branch, while
  ``ik_all`` also lists the 2 pi shifts that fit in wide limits);
- Pinocchio CLIK: the Python loop of Pinocchio's inverse-kinematics example
  (damped pseudo-inverse through Jlog6, DT = 0.1, damp = 1e-12, IT_MAX = 1000),
  with eps = 1e-7 instead of 1e-4 so that it aims at the same 1e-6 criterion;
  on the first ``--clik`` targets only (it is slow); it ignores joint limits,
  so success inside the limits is reported separately.

    python scripts/bench_ik.py [--targets 2000] [--clik 200] [--arms panda,ur5] [--repeat 3]

With ``--repeat R`` the batch runs R times and the best wall and CPU times are shown
(on a shared machine the spread between runs is large; the solutions are identical).
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np
import pinocchio as pin

import robokin
from robokin.robot import Robot

ARMS = ["panda", "ur5", "puma560", "stanford", "anthropomorphic_6r", "j2s6s200"]
TOL = 1e-6


def load(name: str) -> Robot:
    if name == "j2s6s200":  # the Kinova Jaco 2 chain of example-robot-data, through dh-from-urdf
        from robokin.extract import table_from_urdf
        from robokin.extract.example_robots import robots_dir

        path = robots_dir() / "kinova_description/robots/kinova.urdf"
        return Robot.from_table(table_from_urdf(path, base="base", tip="j2s6s200_end_effector"))
    return robokin.load(name)


def errors(robot: Robot, Q: np.ndarray, Ts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Position and orientation errors of fk(Q) from Ts, Pinocchio FK and log3."""
    pe, oe = np.empty(len(Q)), np.empty(len(Q))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for k, (q, T) in enumerate(zip(Q, Ts, strict=True)):
            A = robot.fk(q, "tool0", strict=False)
            pe[k] = np.linalg.norm(A[:3, 3] - T[:3, 3])
            oe[k] = np.linalg.norm(pin.log3(A[:3, :3] @ T[:3, :3].T))
    return pe, oe


def inside(robot: Robot, Q: np.ndarray) -> np.ndarray:
    return np.all((Q >= robot.lower - 1e-12) & (Q <= robot.upper + 1e-12), axis=1)


def clik(robot: Robot, T: np.ndarray, q0: np.ndarray, eps=1e-7, it_max=1000, dt=1e-1, damp=1e-12):
    """Pinocchio's inverse-kinematics example, on the tool0 frame (Python loop)."""
    model, data = robot.model, robot.model.createData()
    fid = robot.frame_id("tool0")
    oMdes = pin.SE3(T[:3, :3].copy(), T[:3, 3].copy())
    q = robot.full_q(q0.copy())
    for _ in range(it_max):
        pin.forwardKinematics(model, data, q)
        iMd = pin.updateFramePlacement(model, data, fid).actInv(oMdes)
        err = pin.log(iMd).vector
        if np.linalg.norm(err) < eps:
            break
        J = pin.computeFrameJacobian(model, data, q, fid, pin.ReferenceFrame.LOCAL)
        J = -np.dot(pin.Jlog6(iMd.inverse()), J)
        v = -J.T.dot(np.linalg.solve(J.dot(J.T) + damp * np.eye(6), err))
        q = pin.integrate(model, q, v * dt)
    return q


def threads() -> int:
    import numba

    return numba.get_num_threads()


def bench(name: str, n: int, n_clik: int, rng, repeat: int = 1) -> None:
    robot = load(name)
    Q = robot.lower + rng.random((n, robot.nq)) * (robot.upper - robot.lower)
    Ts = robot.fk_batch(Q, engine="numpy")
    robot.ik_batch(Ts[:4])  # compile / load the numba kernel
    rows = []

    t = time.perf_counter()
    single = np.array([robot.ik(T).q for T in Ts])
    rows.append(("numerical single", single, (time.perf_counter() - t) / n))

    wall, cpu = np.inf, np.inf  # best of ``repeat`` runs (the results are deterministic)
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        batch = robot.ik_batch(Ts)
        wall = min(wall, (time.perf_counter() - t) / n)
        cpu = min(cpu, (time.process_time() - c) / n)  # CPU seconds per solve, all threads
    rows.append(("numerical batch", batch.q, wall))

    from robokin.ik.all_solutions import solver_of

    solver = solver_of(robot)
    closed = None
    if solver is not None:
        solver.solve_batch(Ts[:4])
        t = time.perf_counter()
        S, valid = solver.solve_batch(Ts)
        closed = (S, valid, (time.perf_counter() - t) / n)

    m = min(n_clik, n)
    mid = 0.5 * (robot.lower + robot.upper)
    t = time.perf_counter()
    Qc = np.array([clik(robot, T, mid) for T in Ts[:m]]) if m else np.empty((0, robot.nq))
    t_clik = (time.perf_counter() - t) / max(m, 1)

    print(f"\n{name} (nq = {robot.nq}, {n} targets)")
    print(f"  {'solver':<26}{'success':>10}{'mean time / solve':>20}")
    for label, Qs, dt in rows:
        pe, oe = errors(robot, Qs, Ts)
        ok = (pe <= TOL) & (oe <= TOL) & inside(robot, Qs)
        print(f"  {label:<26}{100 * ok.mean():>9.2f}%{dt * 1e3:>16.4f} ms")
    print(
        f"  {'':<26}{'':>10}{cpu * 1e3 / threads():>16.4f} ms   (batch CPU time / solve / "
        f"{threads()} threads: the wall time on idle cores, if the machine is loaded)"
    )
    it = batch.iterations
    print(
        f"  {'':<26}{'':>10}   batch iterations per target: mean {it.mean():.1f}, median "
        f"{np.median(it):.0f}, {100 * np.mean(it > 30):.1f}% above 30 (restarted or slow)"
    )
    if closed is not None:
        S, valid, dt = closed
        active = [robot.table.rows[i - 1] for i in robot.table.active_rows]
        revolute = np.array([row.joint == "revolute" for row in active])
        hit = np.zeros(n, bool)
        found = np.zeros(n, bool)
        for k in range(n):
            sols = S[k][valid[k]]
            if len(sols):
                pe, oe = errors(robot, sols, np.broadcast_to(Ts[k], (len(sols), 4, 4)))
                hit[k] = np.any((pe <= TOL) & (oe <= TOL))
                d = sols - Q[k]
                d[:, revolute] = np.angle(np.exp(1j * d[:, revolute]))  # modulo 2 pi
                found[k] = np.min(np.abs(d).max(axis=1)) < 1e-6
        print(
            f"  {'closed form (' + solver.structure + ')':<26}{100 * hit.mean():>9.2f}%"
            f"{dt * 1e3:>16.4f} ms   generating q found: {100 * found.mean():.2f}%, "
            f"{1 / dt:.3g} poses/s"
        )
    else:
        print(f"  {'closed form':<26}{'-':>10}   (no closed form for this geometry)")
    if m:
        Qa = np.array([q[: robot.nq] for q in Qc]) if robot.model.nq == robot.nq else None
        if Qa is not None:
            pe, oe = errors(robot, Qa, Ts[:m])
            ok = (pe <= TOL) & (oe <= TOL)
            print(
                f"  {'Pinocchio CLIK (Python)':<26}{100 * ok.mean():>9.2f}%{t_clik * 1e3:>16.4f} ms"
                f"   inside limits too: {100 * (ok & inside(robot, Qa)).mean():.2f}% "
                f"(first {m} targets)"
            )
            t_batch = rows[1][2]
            print(
                f"  ratios: CLIK / batch {t_clik / t_batch:.0f}x, CLIK / single "
                f"{t_clik / rows[0][2]:.1f}x, single / batch {rows[0][2] / t_batch:.1f}x"
            )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--targets", type=int, default=2000)
    parser.add_argument("--clik", type=int, default=200, help="targets for the CLIK loop")
    parser.add_argument("--arms", default=",".join(ARMS))
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeat", type=int, default=1, help="batch runs; the best is shown")
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    import numba

    print(f"numba {numba.__version__}, threads {numba.get_num_threads()}")
    for name in args.arms.split(","):
        bench(name, args.targets, args.clik, rng, max(1, args.repeat))


if __name__ == "__main__":
    main()
