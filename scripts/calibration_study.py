"""Monte-Carlo calibration study: held-out error before / after calibration over many trials.

Usage: python scripts/calibration_study.py [--arm puma560] [--trials 20] [--poses 50]
       [--noise 2e-5] [--perturb 1e-3] [--identify dh] [--pose] [--planned]
       [--seed 0] [--workers N] [--dask ADDRESS] [--json]

Each trial is a new perturbed truth, configurations and noise draw
(:mod:`robokin.calibration.study`); the trials run on the executor the options
choose (default: local processes, all cores) and the figures are the same on
every engine for a seed.
"""

import argparse
import json

from robokin.calibration.planning import plan_poses
from robokin.calibration.study import calibration_study
from robokin.catalog import load_table
from robokin.parallel.options import add_executor_arguments, executor_from_arguments


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--arm", default="puma560")
    ap.add_argument("--trials", type=int, default=20)
    ap.add_argument("--poses", type=int, default=50)
    ap.add_argument("--noise", type=float, default=2e-5, help="measurement noise sigma [m]")
    ap.add_argument("--perturb", type=float, default=1e-3, help="truth's DH errors [m, rad]")
    ap.add_argument("--identify", default="dh")
    ap.add_argument("--pose", action="store_true", help="full-pose measurements")
    ap.add_argument("--planned", action="store_true", help="the same O1-planned poses each trial")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", action="store_true")
    add_executor_arguments(ap)
    a = ap.parse_args()
    table = load_table(a.arm)
    Q = plan_poses(table, a.poses, seed=a.seed)["Q"] if a.planned else None
    with executor_from_arguments(a) as ex:
        out = calibration_study(
            table,
            a.trials,
            a.poses,
            a.noise,
            a.perturb,
            a.seed,
            a.identify,
            a.pose,
            Q,
            executor=ex,
            progress=None,
        )
        out["engine"], out["workers"] = ex.name, ex.workers
    if a.json:
        print(json.dumps(out))
        return
    b, f = out["held_out_before"], out["held_out_after"]
    print(
        f"{a.arm}: {out['trials']} trials of {out['poses']} {'planned' if a.planned else 'random'} "
        f"poses, noise {a.noise:g} m, truth errors {a.perturb:g} m/rad; "
        f"{out['converged']} converged ({out['iterations']:.1f} iterations on average)"
    )
    print(
        f"held-out RMS error: before {1e3 * b['mean']:.4f} +- {1e3 * b['std']:.4f} mm, "
        f"after {1e3 * f['mean']:.5f} +- {1e3 * f['std']:.5f} mm (max {1e3 * f['max']:.5f}); "
        f"{out['improvement']:.0f}x better ({out['engine']}, {out['workers']} workers)"
    )


if __name__ == "__main__":  # worker processes re-import this file
    main()
