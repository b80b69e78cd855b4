"""``robokin redundancy``: degree of redundancy, rank, null space for a task."""

from __future__ import annotations

from robokin.cli.common import (
    add_robot_arguments,
    check_outputs,
    check_q_option,
    load_robot,
    png_bytes,
    print_json,
    q_from_text,
    write_output,
)
from robokin.cli.units import add_unit_arguments, revolute_mask, units_from_args

NAME = "redundancy"
HELP = "kinematic redundancy for a task: degree N - m, rank, singularity, null space"


EXAMPLES = [
    "robokin redundancy planar_3r --task planar",
    "robokin redundancy panda --task pose --q 0,0,0,-1.5,0,1.5,0.7 --json",
    "robokin redundancy planar_3r --task planar --self-motion self.png",
]


def add_arguments(parser) -> None:  # noqa: D103
    add_robot_arguments(parser)
    parser.add_argument(
        "--task",
        required=True,
        help="position | pose | planar | planar_pose | comma list of x,y,z,wx,wy,wz",
    )
    parser.add_argument(
        "--q", help="joint values, comma-separated SI (default: seeded random, non-singular)"
    )
    parser.add_argument(
        "--self-motion", metavar="OUT.png", help="also integrate a self-motion from q and plot it"
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    add_unit_arguments(parser)  # q in and out; the null space stays SI


def run(args) -> int:  # noqa: D103
    from robokin.analysis.redundancy import redundancy, task_rows

    task_rows(args.task, where="--task")  # validate before loading
    q = q_from_text(args.q, source=args.source)
    check_outputs([args.self_motion], inputs=[args.source])
    robot = load_robot(args)
    check_q_option(robot, q)
    units = units_from_args(args)
    if q is not None:
        from robokin.cli.commands.fk import user_q_to_si

        q = user_q_to_si(robot, q, units)
    res = redundancy(robot, args.task, q)
    out = res.to_dict()
    if not units.is_si:
        out["q"] = units.q_from_si(res.q, revolute_mask(robot)).tolist()
        out["units"] = units.to_dict()
    if args.self_motion:
        from robokin.analysis.plots import plot_self_motion, require_matplotlib
        from robokin.analysis.redundancy import self_motion

        require_matplotlib()
        sm = self_motion(robot, res.q, args.task)
        png = png_bytes(lambda path: plot_self_motion(robot, sm, path), where="--self-motion")
        write_output(args.self_motion, png, inputs=[args.source])
        out["self_motion"] = {
            "steps": len(sm.Q) - 1,
            "max_drift": float(sm.drift.max()),
            "plot": args.self_motion,
        }
    if args.json:
        print_json(out)
        return 0
    print(
        f"{robot.name}, task {args.task}: N = {res.joints}, m = {res.task_dimension}, "
        f"degree of redundancy {res.degree_of_redundancy}"
    )
    print(f"q = {[round(v, 6) for v in out['q']]}")
    print(
        f"rank {res.rank}{' (singular)' if res.singular else ''}, manipulability "
        f"{res.manipulability:.6g}"
    )
    print(f"null space ({res.null_space.shape[0]} x {res.null_space.shape[1]}):")
    for row in res.null_space:
        print("  " + " ".join(f"{v:+.6f}" for v in row))
    if args.self_motion:
        print(
            f"self-motion: {out['self_motion']['steps']} steps, max drift "
            f"{out['self_motion']['max_drift']:.2e}, plot {args.self_motion}"
        )
    return 0
