"""Benchmark: calibrate a 6-joint arm from 1000 poses, analytic Phi vs FD-rebuild Phi.

Usage: python scripts/bench_calibration.py [--arm puma560] [--poses 1000] [--fd-poses 1000]

The analytic path is timed end to end (calibrate(), best of 3). The
finite-difference rebuild path (perturb each parameter, rebuild table -> URDF
-> Pinocchio Robot, fk_batch) is far slower, so it is timed for ONE Phi
evaluation and scaled by the number of Phi evaluations the analytic run
needed (the rest of an iteration costs the same on both paths); the output
says so.
"""

from __future__ import annotations

import argparse
import os
import time

# tall, thin least-squares problems do not gain from BLAS threads, and on a shared
# machine the threads fight the load: time the single-threaded path (set it to override)
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from robokin.calibration import ParamModel, calibrate, phi_rebuild, simulate  # noqa: E402
from robokin.catalog import load_table  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--arm", default="puma560")
    parser.add_argument("--poses", type=int, default=1000)
    parser.add_argument("--fd-poses", type=int, default=1000)
    parser.add_argument("--pose", action="store_true", help="full-pose data")
    args = parser.parse_args()
    nominal = load_table(args.arm)
    meas, _ = simulate(nominal, args.poses, 1e-5, seed=0, orientation=args.pose)
    times = []
    for _ in range(3):
        t0 = time.perf_counter()
        result = calibrate(nominal, meas)
        times.append(time.perf_counter() - t0)
    t_an = min(times)
    evals = result.solution.iterations + 1  # Phi at the start and after each accepted step
    print(
        f"{args.arm}: {nominal.nq} joints, {args.poses} {'pose' if args.pose else 'position'} "
        f"measurements, {len(result.identifiable)} identifiable parameters, "
        f"Hayati rows {list(result.hayati)} (parameterization auto)"
    )
    print(
        f"analytic Phi: calibrate() {t_an * 1e3:.1f} ms (best of 3), "
        f"{result.solution.iterations} iterations, converged={result.converged}"
    )
    model = ParamModel(nominal)
    cols = np.flatnonzero(model.candidates(("dh",)))
    Q = meas.Q[: args.fd_poses]
    t0 = time.perf_counter()
    phi_rebuild(model, model.gamma0, Q, meas.has_orientation, cols)
    t_fd1 = time.perf_counter() - t0
    note = (
        ""
        if len(Q) >= args.poses
        else f" (measured on {len(Q)} poses, not scaled up to {args.poses}: the rebuilds dominate;"
        " this underestimates the FD cost)"
    )
    t_fd = t_fd1 * evals
    print(
        f"FD-rebuild Phi: one evaluation ({2 * len(cols)} rebuilds) {t_fd1:.2f} s{note}; "
        f"x {evals} evaluations = {t_fd:.1f} s estimated for the same calibration "
        "(scaled, not run end to end)"
    )
    print(f"ratio FD-rebuild / analytic: {t_fd / t_an:.0f}x")


if __name__ == "__main__":
    main()
