"""The calibration part of ``robokin demo``: stanford from simulated data."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np


def demo_section(
    out_dir: str | Path | None = None,
    poses: int = 200,
    noise: float = 2e-5,
    perturb: float = 1e-3,
    seed: int = 7,
    quiet: bool = False,
) -> dict:
    """Calibrate the stanford arm from simulated measurements.

    A "true" stanford is the catalog one with 1 mm / 1 mrad parameter errors
    (``perturb``); it is measured at ``poses`` random configurations with
    ``noise`` [m] position noise; the nominal table is calibrated on them and
    checked on 500 fresh configurations against the truth.

    Args:
        out_dir: If given, writes measurements.csv, truth.yaml, calibrated.yaml,
            calibrated.urdf and report.json there.
        poses: Number of simulated measurements.
        noise: Position noise sigma [m].
        perturb: Parameter error sigma [m, rad].
        seed: Random seed.
        quiet: Do not print.

    Returns:
        {"before_rms", "after_rms" (m, held-out error against the truth),
        "identifiable", "converged", "iterations", "files"}.
    """
    from robokin.calibration.api import calibrate
    from robokin.calibration.measurements import write_measurements
    from robokin.calibration.model import ParamModel
    from robokin.calibration.simulate import random_configurations, simulate
    from robokin.catalog import load_table
    from robokin.description.urdf import urdf_from_table, write_atomic
    from robokin.dh.parse import yaml_from_table

    nominal = load_table("stanford")
    meas, truth = simulate(nominal, poses, noise, perturb=perturb, seed=seed)
    result = calibrate(nominal, meas, identify="dh", strict=True)
    Q = random_configurations(nominal, 500, np.random.default_rng(seed + 1))

    def rms(table) -> float:
        m = ParamModel(table)
        diff = (
            m.tool_poses(m.gamma0, Q)[:, :3, 3]
            - ParamModel(truth).tool_poses(ParamModel(truth).gamma0, Q)[:, :3, 3]
        )
        return float(np.sqrt(np.mean(np.sum(diff**2, axis=1))))

    out = {
        "before_rms": rms(nominal),
        "after_rms": rms(result.table),
        "identifiable": len(result.identifiable),
        "converged": result.converged,
        "iterations": result.solution.iterations,
        "files": [],
    }
    if out_dir is not None:
        out_dir = Path(out_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        files = {
            "measurements.csv": None,
            "truth.yaml": yaml_from_table(truth, header="simulated truth (robokin demo)"),
            "calibrated.yaml": yaml_from_table(result.table, header="calibrated (robokin demo)"),
            "calibrated.urdf": urdf_from_table(result.table),
            "report.json": json.dumps(result.report(), indent=1) + "\n",
        }
        for name, text in files.items():
            path = out_dir / name
            if text is None:
                write_measurements(path, meas)
            else:
                write_atomic(path, text)
            out["files"].append(str(path))
    if not quiet:
        print(
            f"calibration (stanford, {poses} simulated poses, noise {noise:g} m): "
            f"held-out error vs truth {out['before_rms'] * 1e3:.3f} mm (nominal) -> "
            f"{out['after_rms'] * 1e3:.4f} mm (calibrated), "
            f"{out['identifiable']} parameters identified in {out['iterations']} iterations"
        )
    return out
