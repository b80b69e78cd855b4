"""``robokin workspace``: area (planar arm) or volume of the reachable workspace."""

from __future__ import annotations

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
from robokin.limits import MAX_SAMPLES
from robokin.parallel.options import add_executor_arguments

NAME = "workspace"
HELP = "reachable (and dexterous) workspace: area m^2 of a planar arm, else volume m^3"


EXAMPLES = [
    "robokin workspace planar_3r",
    "robokin workspace stanford --samples 20000 --plot stanford.png --json",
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
    if args.json:
        print_json(out)
        return 0
    how = f"chart {ws.chart.kind}"
    if ws.refinement is not None:
        how += f", boundary refined by {ws.refinement.membership} IK membership"
    print(
        f"{robot.name}: {ws.samples} samples, dimension {ws.dimension}, "
        f"measure {ws.measure:.6g} {ws.unit} (+- {ws.error_estimate:.2g}, {how})"
    )
    print(f"bounds min {ws.bounds[0].round(4).tolist()} max {ws.bounds[1].round(4).tolist()}")
    if dex is not None:
        m = "n/a" if dex.measure is None else f"{dex.measure:.6g} {ws.unit}"
        print(f"dexterous: {m} ({dex.reason})")
    return 0
