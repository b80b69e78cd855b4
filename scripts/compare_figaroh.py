"""FIGAROH and robokin side by side on the TIAGo motion-capture split.

Trains on qualisys_2021-11-30 (37 postures) and reports the held-out RMS of
point 1 on qualisys_2021-11-26 (62 postures, another day), frames from the
training day, for FIGAROH's ``joint_offset`` and ``full_params`` levels, with
and without its joint elasticity (``include_non_geometric``), and robokin's
matching ``--identify`` choices; then robokin on all four markers, its
default (``dh,elasticity``) last, with the held-out RMS over all markers too.

FIGAROH runs in its own virtual environment (never a robokin dependency)
through a small worker script written to a temporary folder;
``--setup`` creates the environment (``pip install figaroh``) when it is
missing. Usage::

    python scripts/compare_figaroh.py [--setup] [--venv /work/peers/figaroh]
        [--urdf TIAGO.urdf] [--data /work/shared/data/tiago] [--json]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from importlib.metadata import distribution
from pathlib import Path

TRAIN = "qualisys_2021-11-30_static_postures.csv"
HELD = "qualisys_2021-11-26_static_postures.csv"
JOINTS = ["torso_lift_joint"] + [f"arm_{k}_joint" for k in range(1, 8)]

CONFIG = """\
robot:
  name: "tiago"
  properties:
    joints:
      active_joints: {joints}
tasks:
  calibration:
    enabled: true
    parameters:
      calibration_level: "full_params"
      include_non_geometric: {non_geom}
      outlier_threshold: 0.05
    kinematics:
      base_frame: "universe"
      tool_frame: "wrist_ft_tool_link"
    measurements:
      markers:
        - name: "m1"
          reference_joint: "arm_7_joint"
          measurable_dof: [true, true, true, false, false, false]
      poses:
        base_pose: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        tool_pose: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    data:
      source_file: "{train}"
      number_of_samples: {samples}
"""

# Runs inside FIGAROH's venv: base 6D, point 1 3D and the level's joint
# parameters, no regularisation (as FIGAROH's TIAGo example since its #73).
WORKER = """\
import contextlib, csv, io, json, sys
import numpy as np
import pinocchio as pin
from figaroh.calibration.base_calibration import BaseCalibration
from figaroh.calibration.calibration_tools import calc_updated_fkm

urdf, config, level, train, held = sys.argv[1:6]
JOINTS = json.loads(sys.argv[6])


class Robot:
    def __init__(self, path):
        self.model = pin.buildModelFromUrdf(path)
        self.data = self.model.createData()
        self.q0 = pin.neutral(self.model)


class Calibration(BaseCalibration):
    def cost_function(self, var):
        return self.PEE_measured - calc_updated_fkm(
            self.model, self.data, var, self.q_measured, self.calib_config
        )


calib = Calibration(Robot(urdf), config, del_list=[])
cfg = calib.calib_config
cfg.update(calib_model=level, data_file=train, validation_data_file=None)
cfg.update(known_baseframe=False, known_tipframe=False)
calib._data_path = train
with contextlib.redirect_stdout(io.StringIO()):
    calib.initialize()
    calib.solve(plotting=False, enable_logging=False, html_report=False)


def rms(path):
    rows = list(csv.DictReader(open(path)))
    q = np.tile(pin.neutral(calib.model), (len(rows), 1))
    for j in JOINTS:
        q[:, calib.model.joints[calib.model.getJointId(j)].idx_q] = [float(r[j]) for r in rows]
    at = dict(cfg, NbSample=len(rows))
    pred = calc_updated_fkm(calib.model, calib.data, calib.LM_result.x, q, at)
    meas = np.array([[float(r[c]) for c in ("x1", "y1", "z1")] for r in rows])
    return float(np.sqrt(np.mean(np.sum((pred.reshape(3, -1).T - meas) ** 2, axis=1))))


print(json.dumps({"parameters": len(calib.LM_result.x), "names": list(cfg["param_name"]),
                  "fit": rms(train), "held_out": rms(held)}))
"""


def _tiago_urdf() -> str:
    files = distribution("example-robot-data").files
    rel = next(f for f in files if str(f).endswith("tiago_description/robots/tiago.urdf"))
    return str(rel.locate())


def setup(venv: Path) -> None:
    """Create FIGAROH's venv (``pip install figaroh``) when it is missing."""
    if (venv / "bin" / "python").exists():
        return
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    subprocess.run([str(venv / "bin" / "pip"), "install", "figaroh"], check=True)


def figaroh(venv: Path, urdf: str, data: Path, level: str, non_geom: bool = False) -> dict:
    """FIGAROH's fit at ``level`` (``joint_offset``/``full_params``), point 1 [m].

    ``non_geom``: with FIGAROH's joint elasticity (``include_non_geometric``).
    """
    python = venv / "bin" / "python"
    if not python.exists():
        raise SystemExit(f"no FIGAROH venv at {venv}: run with --setup")
    samples = sum(1 for line in (data / TRAIN).read_text().splitlines()[1:] if line.strip())
    with tempfile.TemporaryDirectory() as tmp:
        config, worker = Path(tmp) / "tiago.yaml", Path(tmp) / "worker.py"
        config.write_text(
            CONFIG.format(
                joints=json.dumps(JOINTS),
                train=data / TRAIN,
                samples=samples,
                non_geom=str(non_geom).lower(),
            )
        )
        worker.write_text(WORKER)
        argv = [str(python), str(worker), urdf, str(config), level]
        argv += [str(data / TRAIN), str(data / HELD), json.dumps(JOINTS)]
        out = subprocess.run(argv, check=True, capture_output=True, text=True, cwd=tmp)
    return json.loads(out.stdout.strip().splitlines()[-1])


def robokin(urdf: str, data: Path, identify: str, markers: str | None) -> dict:
    """robokin's URDF-chain fit: point 1 RMS [m] on both days, and all markers held out."""
    from dataclasses import replace

    from robokin.calibration.chain import ChainModel, parse_chain_groups
    from robokin.calibration.chain_fit import fit_chain
    from robokin.calibration.chain_report import validation
    from robokin.calibration.marker_file import read_marker_file
    from robokin.extract.urdf_chain import tree_from_urdf_file

    tree = tree_from_urdf_file(urdf)
    names = ChainModel(tree, "base_link", "wrist_ft_tool_link", ()).joint_names
    train, held = (read_marker_file(data / f, names) for f in (TRAIN, HELD))
    train, held = (replace(d, warnings=[]) for d in (train, held))
    if markers:
        train, held = train.only(markers.split(",")), held.only(markers.split(","))
    text = Path(urdf).read_text()
    model = ChainModel(tree, "base_link", "wrist_ft_tool_link", train.markers, urdf_text=text)
    fit = fit_chain(model, train, parse_chain_groups(identify))
    out = validation(fit, held)["rms"]
    return {
        "parameters": int(fit.kept.size),
        "fit": fit.rms_after["m1"],
        "held_out": out["m1"],
        "held_out_all": out["overall"],
        "markers": len(train.markers),
    }


def main() -> None:  # noqa: D103
    from robokin.cli.commands.calibrate import CHAIN_DEFAULT

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--venv", type=Path, default=Path("/work/peers/figaroh"))
    ap.add_argument("--setup", action="store_true", help="create the FIGAROH venv if missing")
    ap.add_argument("--urdf", help="TIAGo URDF (default example-robot-data's tiago.urdf)")
    ap.add_argument("--data", type=Path, default=Path("/work/shared/data/tiago"))
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    if args.setup:
        setup(args.venv)
    urdf = args.urdf or _tiago_urdf()
    fig = lambda level, elastic=False: figaroh(args.venv, urdf, args.data, level, elastic)  # noqa: E731
    rk = lambda identify, markers="m1": robokin(urdf, args.data, identify, markers)  # noqa: E731
    rows = [
        ("offsets, point 1", fig("joint_offset"), rk("offsets")),
        ("full_params, point 1", fig("full_params"), rk("full_params")),
        ("offsets + elasticity, point 1", fig("joint_offset", True), rk("offsets,elasticity")),
        ("full_params + elasticity, point 1", fig("full_params", True),
         rk("full_params,elasticity")),
        ("offsets, 4 markers", None, rk("offsets", None)),
        ("dh (rigid), 4 markers", None, rk("dh", None)),
        (f"robokin default ({CHAIN_DEFAULT}), 4 markers", None, rk(CHAIN_DEFAULT, None)),
    ]  # fmt: skip
    if args.json:
        out = [{"setting": s, "figaroh": f, "robokin": r} for s, f, r in rows]
        print(json.dumps({"urdf": urdf, "rows": out}, indent=1))
        return
    print(f"TIAGo, train {TRAIN}, held out {HELD}; URDF {urdf}")
    print(
        f"{'RMS [mm]':44s} FIGAROH: params   fit  held-out |"
        " robokin: params   fit  held-out  (all markers)"
    )
    for setting, f, r in rows:
        fg = (
            ""
            if f is None
            else f"{f['parameters']:3d}  {f['fit'] * 1e3:5.2f}  {f['held_out'] * 1e3:5.2f}"
        )
        every = f"  ({r['held_out_all'] * 1e3:5.2f})" if r["markers"] > 1 else ""
        rkr = f"{r['parameters']:3d}  {r['fit'] * 1e3:5.2f}  {r['held_out'] * 1e3:5.2f}{every}"
        print(f"{setting:44s} {fg:>25s} | {rkr:>25s}")
    print("point 1 (m1) unless 'all markers'; frames from the training day")


if __name__ == "__main__":
    main()
