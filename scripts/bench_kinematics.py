"""Benchmark robokin's kinematics against raw Pinocchio calls.

    python scripts/bench_kinematics.py [--arm anthropomorphic_6r] [--n 1000000]

In one run, on one 6-joint arm:
- per call: Robot.fk vs pin.forwardKinematics + updateFramePlacement + .homogeneous,
  Robot.jacobian vs pin.computeFrameJacobian (same q, same frame), on a freshly
  loaded robot (no warm-up: the first --first calls are timed on their own too);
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
from robokin.kinematics import buffers, engines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--arm", default="anthropomorphic_6r")
    parser.add_argument("--n", type=int, default=1_000_000, help="configurations for fk_batch")
    parser.add_argument("--loop-n", type=int, default=50_000, help="configurations, Python loop")
    parser.add_argument("--calls", type=int, default=50_000, help="per-call repetitions")
    parser.add_argument("--first", type=int, default=1000, help="first calls, timed alone")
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
        f"numba {'yes' if engines.numba_available() else 'no'}, load {os.getloadavg()[0]:.2f}"
    )

    # ------------------------------------------------------------ the first calls
    # Each side on its own freshly loaded robot (fresh Pinocchio data), in both
    # orders, so that neither side inherits the other's warm caches.
    q_first = qs[: args.first]

    def first_calls(robokin_side: bool) -> float:
        fresh = robokin.load(args.arm)
        t0 = time.perf_counter()
        if robokin_side:
            for q in q_first:
                fresh.fk(q)
        else:
            m, d = fresh.model, fresh.data
            for q in q_first:
                pin.forwardKinematics(m, d, q)
                _ = pin.updateFramePlacement(m, d, fid).homogeneous
        return (time.perf_counter() - t0) / len(q_first)

    first_fk, first_raw = [], []
    for robokin_first in (True, False, True, False):
        pair = (True, False) if robokin_first else (False, True)
        for side in pair:
            (first_fk if side else first_raw).append(first_calls(side))
    first_fk, first_raw = float(np.mean(first_fk)), float(np.mean(first_raw))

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
        f"ratio {t['robot_fk'] / t['raw_fk']:.2f}x (target <= 1.5)"
    )
    print(
        f"  first {len(q_first)} calls of a fresh robot: Robot.fk {first_fk * 1e6:.2f} us, raw "
        f"{first_raw * 1e6:.2f} us, ratio {first_fk / first_raw:.2f}x (mean of 4 fresh robots a "
        "side, both orders; no best-of)"
    )
    print(f"  raw computeFrameJacobian   {t['raw_jac'] * 1e6:7.2f} us")
    print(
        f"  Robot.jacobian             {t['robot_jac'] * 1e6:7.2f} us   "
        f"ratio {t['robot_jac'] / t['raw_jac']:.2f}x (target <= 1.5)"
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
    if engines.numba_available():
        robot.fk_batch(Q[:10], engine="numba")  # loads numba and the cached kernels
    first = time.perf_counter() - t0
    # interleaved rounds (loop, then each engine), best of each: one machine load for all
    names = ["numba", "numpy"] if engines.numba_available() else ["numpy"]
    buffer = np.empty((args.n, 4, 4))
    runs = {"loop": python_loop}
    for engine in names:
        runs[engine] = lambda e=engine: robot.fk_batch(Q, engine=e)
    if "numba" in names:  # the same into a reused output: no allocation, no first touch
        robot.fk_batch(Q, engine="numba", out=buffer)
        runs["numba, out="] = lambda: robot.fk_batch(Q, engine="numba", out=buffer)
    results = dict.fromkeys([*runs, "cold"], np.inf)
    for _ in range(args.repeat):
        for name, f in runs.items():
            results[name] = min(results[name], best(f, 1))
        buffers.clear()  # fresh memory: what the first call of a process gets
        t0 = time.perf_counter()
        robot.fk_batch(Q, engine=names[0])
        results["cold"] = min(results["cold"], time.perf_counter() - t0)
    loop_per = results.pop("loop") / len(Ql)
    print(f"\nbatch FK, full 4x4 poses (first numba call, kernel load or compile: {first:.2f} s;")
    print(f"best of {args.repeat} interleaved rounds):")
    print(
        f"  Python loop over Pinocchio  {1 / loop_per:12.3e} configs/s  (timed on "
        f"{len(Ql)} configs, extrapolated to {args.n}: {loop_per * args.n:.2f} s)"
    )
    for name, dt in results.items():
        label = {"numba, out=": "numba, out=buffer", "cold": f"{names[0]}, fresh memory"}.get(
            name, f"engine={name}"
        )
        print(
            f"  fk_batch {label:<18} {args.n / dt:12.3e} configs/s  "
            f"({dt:.3f} s for {args.n})  ratio {loop_per * args.n / dt:6.1f}x vs loop"
        )
    ref = python_loop()
    got = robot.fk_batch(Ql)
    print(f"  max |fk_batch - loop| on {len(Ql)} configs: {np.abs(got - ref).max():.2e}")
    dt = results[names[0]]
    reused = results.get("numba, out=", dt)
    cold = results["cold"]
    print(
        f"\nsummary: fk_batch ({names[0]}) {loop_per * args.n / dt:.1f}x the Python loop "
        f"(target >= 30), {args.n / dt:.3e} poses/s (target >= 2e7); into a reused out= "
        f"{loop_per * args.n / reused:.1f}x, {args.n / reused:.3e} poses/s; into fresh memory "
        f"(the first call of a process) {loop_per * args.n / cold:.1f}x, {args.n / cold:.3e} "
        f"poses/s; Robot.fk {t['robot_fk'] / t['raw_fk']:.2f}x raw Pinocchio (target <= 1.5); "
        f"Robot.jacobian {t['robot_jac'] / t['raw_jac']:.2f}x raw (target <= 1.5)"
    )


if __name__ == "__main__":
    main()
