"""``robokin plan-poses``: measurement configurations that maximise an observability index."""

from __future__ import annotations

from robokin.cli.common import check_outputs, print_json, seed_value, write_output
from robokin.errors import RobokinError
from robokin.limits import MAX_PLAN_WORK
from robokin.sources import table_from_source

NAME = "plan-poses"
HELP = "pick calibration poses inside the limits that maximise an observability index"
MAX_CANDIDATES = 100_000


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


def _check_work(table, args) -> None:
    """Refuse a search whose cost, poses x candidates x (rows x parameters)^2, passes the limit.

    Each greedy and exchange step scores every candidate with a (rows x
    parameters)^2 product, so this is the search's real cost (about 2e8 per
    CPU second on the development machine); the parameters counted are the
    identifiable candidates of ``--identify`` before the rank test (an upper bound).
    """
    from robokin.calibration.model import ParamModel, hayati_rows, parse_identify

    mask = ParamModel(table).candidates(
        parse_identify(args.identify), hayati_rows(table, args.parameterization)
    )
    rows = 6 if args.pose else 3
    work = args.poses * args.candidates * (rows * int(sum(mask))) ** 2
    if work > MAX_PLAN_WORK:
        raise RobokinError(
            f"--poses x --candidates x (rows x parameters)^2 = {args.poses} x "
            f"{args.candidates} x ({rows} x {int(sum(mask))})^2 = {work:.2g}, more than the "
            f"limit of {MAX_PLAN_WORK:.0e} (about a minute); use fewer candidates or poses",
            source="--candidates",
        )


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
    check_outputs([args.output], inputs=[args.source])  # before the search
    table = table_from_source(args.source)
    check_calibratable(table)
    _check_work(table, args)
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
