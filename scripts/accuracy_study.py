"""Accuracy vs repeatability study (docs/workspace.md).

Usage: python scripts/accuracy_study.py [--arm planar_3r] [--plot docs/img/workspace_accuracy.png]
       [--samples 20000] [--tables 300] [--workers N] [--dask ADDRESS]

The Monte-Carlo samples run on the executor the options choose (default: local
processes, all cores); the figures are the same on every engine.
"""

import argparse

import numpy as np

import robokin
from robokin.analysis.accuracy import accuracy, repeatability
from robokin.analysis.plots import require_matplotlib, save_atomic
from robokin.parallel.options import add_executor_arguments, executor_from_arguments


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--arm", default="planar_3r")
    ap.add_argument("--q", default="0.3,0.8,-0.5")
    ap.add_argument("--plot", default=None)
    ap.add_argument("--samples", type=int, default=20000, help="joint-noise samples")
    ap.add_argument("--tables", type=int, default=300, help="perturbed tables")
    add_executor_arguments(ap)
    a = ap.parse_args()
    ex = executor_from_arguments(a)
    robot = robokin.load(a.arm)
    q = np.array([float(v) for v in a.q.split(",")])
    print(f"{a.arm} at q = {q.tolist()}")
    print("repeatability (joint noise sigma_q):  rms pred [mm]  rms MC [mm]  mean offset MC [mm]")
    reps = []
    for s in (1e-4, 1e-3, 1e-2):
        r = repeatability(robot, q, s, a.samples, executor=ex)
        reps.append(r)
        print(
            f"  sigma_q = {s:.0e} rad   {1e3 * r['rms_pred']:10.4f}  {1e3 * r['rms_mc']:10.4f}"
            f"  {1e3 * r['mean_offset_mc']:10.4f}"
        )
    print(
        "accuracy (DH errors sigma_len, sigma_ang): rms pred [mm]  rms MC [mm]  max lin. err [mm]"
    )
    accs = []
    for sl, sa in ((1e-4, 1e-4), (1e-3, 1e-3), (1e-2, 1e-2)):
        r = accuracy(robot.table, q, sl, sa, a.tables, executor=ex)
        accs.append(r)
        print(
            f"  {sl:.0e} m, {sa:.0e} rad   {1e3 * r['rms_pred']:10.4f}  {1e3 * r['rms_mc']:10.4f}"
            f"  {1e3 * r['max_linearisation_error']:10.5f}"
        )
    ex.close()
    if a.plot:
        plt = require_matplotlib()
        fig, ax = plt.subplots(1, 2, figsize=(11, 5))
        r, c = reps[1], accs[1]
        P = r["points"] - robot.fk(q)[:3, 3]
        ax[0].plot(1e3 * P[:, 0], 1e3 * P[:, 1], ".", ms=2, alpha=0.4, label="MC tool points")
        w, V = np.linalg.eigh(r["cov_pred"][:2, :2])
        t = np.linspace(0, 2 * np.pi, 200)
        E = (V @ np.diag(np.sqrt(np.maximum(w, 0))) @ np.vstack([np.cos(t), np.sin(t)])) * 2e3
        ax[0].plot(E[0], E[1], "r-", label="2-sigma ellipse, J Sigma_q J^T")
        ax[0].set_title(f"repeatability: sigma_q = {r['sigma_q']:.0e} rad (zero-mean scatter)")
        offs = c["offsets"]
        ax[1].plot(
            1e3 * offs[:, 0], 1e3 * offs[:, 1], ".", ms=3, alpha=0.6, label="tables with DH errors"
        )
        ax[1].add_patch(
            plt.Circle(
                (0, 0), 1e3 * c["rms_pred"], fill=False, color="r", label="predicted rms offset"
            )
        )
        ax[1].set_title("accuracy: systematic offset of the mean pose, 1 mm / 1 mrad DH errors")
        for x in ax:
            x.plot(0, 0, "k+", ms=12)
            x.set_aspect("equal")
            x.grid(alpha=0.3)
            x.set_xlabel("dx [mm]")
            x.set_ylabel("dy [mm]")
            x.legend(fontsize=8)
        fig.tight_layout()
        save_atomic(fig, a.plot)
        print(f"plot: {a.plot}")


if __name__ == "__main__":  # worker processes re-import this file
    main()
