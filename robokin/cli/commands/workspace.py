"""``robokin workspace``: area (planar arm) or volume of the reachable workspace."""

from __future__ import annotations

import numpy as np

from robokin.cli.common import (
    add_robot_arguments,
    bounded_int,
    check_outputs,
    load_robot,
    png_bytes,
    print_json,
    seed_value,
    write_output,
)
from robokin.cli.units import add_length_argument, scaled, units_from_args
from robokin.limits import MAX_SAMPLES
from robokin.parallel.options import add_executor_arguments

NAME = "workspace"
HELP = "reachable (and dexterous) workspace: area m^2 of a planar arm, else volume m^3"


EXAMPLES = [
    "robokin workspace planar_3r",
    "robokin workspace stanford --samples 20000 --plot stanford.png --json",
    "robokin workspace puma560 --mm",
]


def add_arguments(parser) -> None:  # noqa: D103
    from robokin.analysis.sampling import METHODS
    from robokin.analysis.workspace import DEFAULT_SAMPLES

    add_robot_arguments(parser)
    parser.add_argument(
        "--samples",
        type=bounded_int(0, MAX_SAMPLES, "a number of samples"),
        default=DEFAULT_SAMPLES,
        help=f"joint-box samples (default {DEFAULT_SAMPLES})",
    )
    parser.add_argument("--seed", type=seed_value, default=0, help="sampling seed (default 0)")
    parser.add_argument(
        "--method",
        choices=METHODS,
        default="sobol",
        help="joint-box sampling design (default sobol)",
    )
    parser.add_argument("--plot", metavar="OUT.png", help="write a plot of the workspace")
    parser.add_argument("--no-dexterous", action="store_true", help="skip the dexterous workspace")
    add_executor_arguments(parser)  # the boundary refinement and the dexterous IK
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    add_length_argument(parser)


def in_units(out: dict, units) -> dict:
    """The JSON object of a workspace with lengths, areas or volumes in ``units``."""
    if units.is_si:
        return out
    m = out["dimension"]  # the measure is an area (m = 2) or a volume (m = 3)
    powers = {"measure": m, "bounds": 1, "bounds_world": 1}
    powers |= {f"estimator.{k}": m for k in ("raw_measure", "error_estimate")}
    powers["estimator.resolution"] = 1
    powers |= {f"estimator.refinement.{k}": m for k in ("measure", "error_estimate", "sigma")}
    powers |= {"estimator.refinement.sampling_bias": m, "estimator.refinement.h": 1}
    powers |= {"dexterous.measure": m, "dexterous.raw_measure": m, "dexterous.radius": 1}
    out = scaled(out, units, powers)
    out["unit"] = out["unit"].replace("m^", units.length + "^")
    return out | {"units": units.to_dict()}


def run(args) -> int:  # noqa: D103
    from robokin.analysis.dexterous import dexterous
    from robokin.analysis.sampling import SamplingError
    from robokin.analysis.workspace import workspace
    from robokin.parallel.options import check_executor_arguments, executor_from_arguments

    if args.samples < 16:
        raise SamplingError(
            f"--samples must be at least 16, got {args.samples}",
            source=args.source,
            where="--samples",
        )
    if args.plot:  # fail early, before the work, if plotting is impossible
        from robokin.analysis.plots import require_matplotlib

        check_outputs([args.plot], inputs=[args.source])
        require_matplotlib()
    check_executor_arguments(args, SamplingError)
    robot = load_robot(args)
    with executor_from_arguments(args) as ex:
        ws = workspace(robot, samples=args.samples, seed=args.seed, method=args.method, executor=ex)
        dex = None if args.no_dexterous else dexterous(robot, ws, executor=ex)
    if args.plot:
        from robokin.analysis.plots import plot_workspace

        png = png_bytes(lambda path: plot_workspace(ws, path, dex=dex, title=robot.name))
        write_output(args.plot, png, inputs=[args.source])
    out = ws.to_dict()
    if dex is not None:
        out["dexterous"] = dex.to_dict()
    units = units_from_args(args)
    out = in_units(out, units)
    if args.json:
        print_json(out)
        return 0
    how = f"chart {ws.chart.kind}"
    if ws.refinement is not None:
        how += f", boundary refined by {ws.refinement.membership} IK membership"
    unit, est = out["unit"], out["estimator"]
    print(
        f"{robot.name}: {ws.samples} samples, dimension {ws.dimension}, "
        f"measure {out['measure']:.6g} {unit} (+- {est['error_estimate']:.2g}, {how})"
    )
    digits = 1 if units.mm else 4  # 0.1 mm either way
    lo, hi = (np.round(b, digits).tolist() for b in out["bounds_world"])
    print(f"bounds min {lo} max {hi}" + (" (mm)" if units.mm else ""))
    if dex is not None:
        d = out["dexterous"]
        m = "n/a" if d["measure"] is None else f"{d['measure']:.6g} {unit}"
        print(f"dexterous: {m} ({dex.reason})")
    return 0
