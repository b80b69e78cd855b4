"""Benchmark robokin's kinematics against raw Pinocchio calls.

    python scripts/bench_kinematics.py [--arm anthropomorphic_6r] [--n 1000000]

In one run, on one 6-joint arm:
- per call: Robot.fk vs pin.forwardKinematics + updateFramePlacement + .homogeneous,
  Robot.jacobian vs pin.computeFrameJacobian (same q, same frame);
- batch: Robot.fk_batch on N configurations (full 4x4 poses) vs a Python loop over
  Pinocchio FK. The loop runs on a subset (--loop-n) and is extrapolated per
  configuration; the output says so.
Timings are the best of --repeat runs (a shared machine is noisy).
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
import pinocchio as pin
from _timing import best

import robokin
import robokin.kinematics.robot as robot_module
from robokin.kinematics import batch


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--arm", default="anthropomorphic_6r")
    parser.add_argument("--n", type=int, default=1_000_000, help="configurations for fk_batch")
    parser.add_argument("--loop-n", type=int, default=50_000, help="configurations, Python loop")
    parser.add_argument("--calls", type=int, default=50_000, help="per-call repetitions")
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()

    robot = robokin.load(args.arm)
    assert robot.nq == 6, f"{args.arm} has {robot.nq} joints, want 6"
    model, data = robot.model, robot.data
    fid = model.getFrameId("tool0")
    rng = np.random.default_rng(0)
    Q = rng.uniform(robot.lower, robot.upper, (args.n, robot.nq))
    qs = Q[: args.calls].copy()
    print(
        f"arm {args.arm}, nq {robot.nq}, cores {os.cpu_count()}, "
        f"numba {'yes' if batch.numba_available() else 'no'}, load {os.getloadavg()[0]:.2f}"
    )

    # ------------------------------------------------------------ per call
    def raw_fk():
        for q in qs:
            pin.forwardKinematics(model, data, q)
            _ = pin.updateFramePlacement(model, data, fid).homogeneous

    def robot_fk():
        fk = robot.fk
        for q in qs:
            fk(q)

    def raw_jac():
        for q in qs:
            pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)

    def robot_jac():
        jac = robot.jacobian
        for q in qs:
            jac(q)

    def empty_loop():
        for _q in qs:
            pass

    n = len(qs)
    loop = best(empty_loop, args.repeat) / n
    # interleaved rounds, so that raw and robokin calls see the same machine load
    fns = {"raw_fk": raw_fk, "robot_fk": robot_fk, "raw_jac": raw_jac, "robot_jac": robot_jac}
    t = dict.fromkeys(fns, np.inf)
    for _ in range(args.repeat):
        for name, f in fns.items():
            t[name] = min(t[name], best(f, 1) / n)
    print(
        f"\nper call ({n} calls, best of {args.repeat} interleaved rounds; the bare loop costs "
        f"{loop * 1e6:.2f} us):"
    )
    print(f"  raw Pinocchio FK           {t['raw_fk'] * 1e6:7.2f} us")
    print(
        f"  Robot.fk                   {t['robot_fk'] * 1e6:7.2f} us   "
        f"ratio {t['robot_fk'] / t['raw_fk']:.2f}x (target <= 2)"
    )
    check = "numba" if robot._in_limits else "Python"
    print(
        f"  (Robot's per-call limit test after warm-up: {check}; robots switch to numba's "
        f"after {robot_module.COMPILED_CHECK_AFTER} calls when it is installed)"
    )
    print(f"  raw computeFrameJacobian   {t['raw_jac'] * 1e6:7.2f} us")
    print(
        f"  Robot.jacobian             {t['robot_jac'] * 1e6:7.2f} us   "
        f"ratio {t['robot_jac'] / t['raw_jac']:.2f}x"
    )

    # ------------------------------------------------------------ batch
    Ql = Q[: args.loop_n]

    def python_loop():
        out = np.empty((len(Ql), 4, 4))
        for k, q in enumerate(Ql):
            pin.forwardKinematics(model, data, q)
            out[k] = pin.updateFramePlacement(model, data, fid).homogeneous
        return out

    t0 = time.perf_counter()
    if batch.numba_available():
        robot.fk_batch(Q[:10], engine="numba")  # loads numba and the cached kernels
    first = time.perf_counter() - t0
    loop_per = best(python_loop, max(1, args.repeat // 2)) / len(Ql)
    print(f"\nbatch FK, full 4x4 poses (first numba call, kernel load or compile: {first:.2f} s):")
    print(
        f"  Python loop over Pinocchio  {1 / loop_per:12.3e} configs/s  (timed on "
        f"{len(Ql)} configs, extrapolated to {args.n}: {loop_per * args.n:.2f} s)"
    )
    engines = ["numba", "numpy"] if batch.numba_available() else ["numpy"]
    results = {}
    for engine in engines:
        dt = best(lambda e=engine: robot.fk_batch(Q, engine=e), args.repeat)
        results[engine] = dt
        print(
            f"  fk_batch engine={engine:<6}    {args.n / dt:12.3e} configs/s  "
            f"({dt:.3f} s for {args.n})  ratio {loop_per * args.n / dt:6.1f}x vs loop"
        )
    ref = python_loop()
    got = robot.fk_batch(Ql)
    print(f"  max |fk_batch - loop| on {len(Ql)} configs: {np.abs(got - ref).max():.2e}")
    dt = results[engines[0]]
    print(
        f"\nsummary: fk_batch {loop_per * args.n / dt:.1f}x the Python loop (target >= 15); "
        f"Robot.fk {t['robot_fk'] / t['raw_fk']:.2f}x raw Pinocchio (target <= 2); "
        f"Robot.jacobian {t['robot_jac'] / t['raw_jac']:.2f}x raw"
    )


if __name__ == "__main__":
    main()
