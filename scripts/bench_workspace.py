"""Benchmark: 1e6 joint-box samples of a 6-joint arm's workspace.

Usage: python scripts/bench_workspace.py [--arm stanford] [--samples 1000000] [--subset 20000]
Prints the time and rate of robot.fk_batch + the workspace estimator, and the
rate of a plain Python loop over Pinocchio on a subset, measured side by side.
"""

import argparse
import time

import numpy as np
import pinocchio as pin

import robokin
from robokin.analysis.sampling import joint_samples
from robokin.analysis.workspace import workspace

ap = argparse.ArgumentParser()
ap.add_argument("--arm", default="stanford")
ap.add_argument("--samples", type=int, default=1_000_000)
ap.add_argument("--subset", type=int, default=20_000)
a = ap.parse_args()
robot = robokin.load(a.arm)
robot.fk_batch(joint_samples(robot, 64))  # warm up (numba compile / cache)
t = time.perf_counter()
ws = workspace(robot, samples=a.samples)
t_ws = time.perf_counter() - t
Q = joint_samples(robot, a.samples)
t = time.perf_counter()
P = robot.fk_batch(Q)[:, :3, 3]
t_fk = time.perf_counter() - t
fid = robot.model.getFrameId("tool0")
t = time.perf_counter()
loop = np.empty((a.subset, 3))
for k, q in enumerate(Q[: a.subset]):
    pin.forwardKinematics(robot.model, robot.data, q)
    loop[k] = pin.updateFramePlacement(robot.model, robot.data, fid).translation
t_loop = time.perf_counter() - t
assert np.allclose(loop, P[: a.subset], atol=1e-12)
rate_fk, rate_loop = a.samples / t_fk, a.subset / t_loop
print(f"arm {a.arm} ({robot.nq} joints), {a.samples} samples")
print(
    f"workspace(): {t_ws:.2f} s total ({a.samples / t_ws:.3g} samples/s), "
    f"volume {ws.measure:.4f} m^3"
)
print(f"fk_batch: {t_fk:.2f} s, {rate_fk:.3g} configs/s")
print(f"python loop over pinocchio ({a.subset}): {t_loop:.2f} s, {rate_loop:.3g} configs/s")
print(f"speed-up fk_batch / loop: {rate_fk / rate_loop:.1f}x")
