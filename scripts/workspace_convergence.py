"""Convergence of the workspace estimators with the number of samples.

Usage: python scripts/workspace_convergence.py [--plot docs/img/workspace_convergence.png]
Prints a Markdown table (relative error vs exact, error indicator) for the
test arms; the table in docs/workspace.md is this script's output.
"""

import argparse
import time

import numpy as np

import robokin
from robokin.analysis.dexterous import dexterous, planar_3r_dexterous_radii
from robokin.analysis.workspace import workspace

ap = argparse.ArgumentParser()
ap.add_argument("--plot", default=None)
ap.add_argument("--max-exp", type=int, default=20)
a = ap.parse_args()
shell = 4 / 3 * np.pi * (0.75**3 - 0.05**3)
PRISMATIC = {"a": 0, "d": 0, "joint": "prismatic"}
GANTRY = {  # a Cartesian arm: strokes 0.5, 0.4, 0.3 m along z, x, y
    "name": "gantry",
    "convention": "dh",
    "links": [
        {**PRISMATIC, "alpha": "-pi/2", "theta": 0, "limits": [0.1, 0.6]},
        {**PRISMATIC, "alpha": "-pi/2", "theta": "-pi/2", "limits": [0.0, 0.4]},
        {**PRISMATIC, "alpha": 0, "theta": 0, "limits": [-0.1, 0.2]},
    ],
}
dex3 = sum(np.pi * (b * b - c * c) for c, b in planar_3r_dexterous_radii(0.5, 0.4, 0.2))
cases = [
    ("planar_2r area (plane)", "planar_2r", {}, 4 * np.pi * 0.5 * 0.3, False),
    ("planar_3r area (plane)", "planar_3r", {}, np.pi * 1.1**2, False),
    ("planar_3r dexterous area", "planar_3r", {}, dex3, True),
    ("anthropomorphic_3r volume (axis)", "anthropomorphic_3r", {}, shell, False),
    (
        "anthropomorphic_3r volume (3-D grid)",
        "anthropomorphic_3r",
        {"symmetry": False},
        shell,
        False,
    ),
    ("gantry PPP box (3-D grid)", GANTRY, {}, 0.5 * 0.4 * 0.3, False),
    ("anthropomorphic_6r dexterous volume", "anthropomorphic_6r", {}, 4 / 3 * np.pi * 0.7**3, True),
]
Ns = [2**e for e in range(12, a.max_exp + 1, 2)]
robots = {}
rows = {}
print("| case | " + " | ".join(f"2^{int(np.log2(n))}" for n in Ns) + " |")
print("|---|" + "---|" * len(Ns))
for label, arm, kw, exact, dex in cases:
    if isinstance(arm, dict):
        from robokin.dh.parse import table_from_dict
        from robokin.robot import Robot

        robot = Robot.from_table(table_from_dict(arm))
    else:
        robot = robots.setdefault(arm, robokin.load(arm))
    cells = []
    errs = []
    for n in Ns:
        t = time.perf_counter()
        ws = workspace(robot, samples=n, refine="none", **kw)  # the occupancy estimator
        m = dexterous(robot, ws).measure if dex else ws.measure
        dt = time.perf_counter() - t
        err = m / exact - 1
        errs.append(abs(err))
        ind = "" if dex else f" (ind {ws.error_estimate / exact:.1%})"
        cells.append(f"{err:+.2%}{ind} {dt:.1f}s")
    rows[label] = errs
    print(f"| {label} | " + " | ".join(cells) + " |")
if a.plot:
    from robokin.analysis.plots import require_matplotlib, save_atomic

    plt = require_matplotlib()
    fig, ax = plt.subplots(figsize=(8, 5))
    for label, errs in rows.items():
        ax.loglog(Ns, np.maximum(errs, 1e-5), "o-", label=label)
    ax.axhline(0.02, color="k", ls="--", lw=0.8, label="2 %")
    ax.axvline(2**18, color="grey", ls=":", lw=0.8, label="default samples")
    ax.set_xlabel("joint-box samples (Sobol')")
    ax.set_ylabel("|relative error| vs exact")
    ax.set_title("workspace estimators: occupancy grid + Richardson")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    fig.tight_layout()
    save_atomic(fig, a.plot)
