"""``robokin plan-poses``: measurement configurations that maximise an observability index."""

from __future__ import annotations

from robokin.cli.common import check_outputs, print_json, seed_value, write_output
from robokin.errors import RobokinError
from robokin.sources import table_from_source

NAME = "plan-poses"
HELP = "pick calibration poses inside the limits that maximise an observability index"
MAX_CANDIDATES = 100_000
MAX_WORK = 50_000_000  # poses x candidates: the greedy search costs about this many rank-k updates


def add_arguments(parser) -> None:  # noqa: D103
    parser.add_argument("source", help="catalog name or table file")
    parser.add_argument(
        "--poses", type=int, required=True, metavar="L", help="number of poses to plan"
    )
    parser.add_argument(
        "--candidates",
        type=int,
        default=2000,
        metavar="M",
        help="random candidate configurations inside the limits (default 2000)",
    )
    parser.add_argument(
        "--criterion",
        choices=("O1", "O3", "D"),
        default="O1",
        help="O1 (default; Sun and Hollerbach / Borm and Menq), O3 (inverse condition "
        "number) or D (D-optimality)",
    )
    parser.add_argument("--seed", type=seed_value, default=0, help="random seed (default 0)")
    parser.add_argument(
        "-o", "--output", metavar="POSES.csv", required=True, help="configurations q1..qn to write"
    )
    parser.add_argument(
        "--identify",
        default="dh",
        metavar="dh,base,tool",
        help="parameter groups the calibration will estimate (default: dh)",
    )
    parser.add_argument(
        "--parameterization",
        choices=("auto", "dh", "hayati"),
        default="auto",
        help="as for calibrate (default auto)",
    )
    parser.add_argument(
        "--pose", action="store_true", help="plan for full-pose measurements (default position)"
    )
    parser.add_argument("--json", action="store_true", help="print a JSON object")


def run(args) -> int:  # noqa: D103
    from robokin.calibration.model import check_calibratable
    from robokin.calibration.planning import plan_poses, text_from_poses

    for name, value in (("--poses", args.poses), ("--candidates", args.candidates)):
        if value < 1:
            raise RobokinError(f"must be at least 1, got {value}", source=name)
    if args.candidates > MAX_CANDIDATES:  # the candidates' Jacobian is held in memory
        raise RobokinError(
            f"at most {MAX_CANDIDATES}, got {args.candidates}", source="--candidates"
        )
    if args.poses * args.candidates > MAX_WORK:
        raise RobokinError(
            f"--poses x --candidates must be at most {MAX_WORK:.0e} (the search would take "
            f"hours), got {args.poses} x {args.candidates}",
            source="--poses",
        )
    check_outputs([args.output], inputs=[args.source])  # before the search
    table = table_from_source(args.source)
    check_calibratable(table)
    plan = plan_poses(
        table,
        args.poses,
        candidates=args.candidates,
        criterion=args.criterion,
        seed=args.seed,
        identify=args.identify,
        parameterization=args.parameterization,
        orientation=args.pose,
    )
    write_output(args.output, text_from_poses(plan["Q"]), inputs=[args.source])
    out = {
        "poses": plan["poses"],
        "criterion": plan["criterion"],
        "index": plan["index"],
        "index_random": plan["index_random"],
    }
    if args.json:
        print_json(out)
    else:
        print(
            f"{plan['poses']} poses of {table.name} written to {args.output}: {plan['criterion']} "
            f"{plan['index']:.4g} (random poses of the same count: {plan['index_random']:.4g})"
        )
    return 0
