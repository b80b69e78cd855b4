"""``robokin reachability``: a voxel map of the reachability index (contract section 7)."""

from __future__ import annotations

from robokin.cli.common import (
    add_robot_arguments,
    bounded_int,
    check_outputs,
    load_robot,
    png_bytes,
    print_json,
    seed_value,
    write_outputs,
)
from robokin.cli.units import add_length_argument, scaled, units_from_args
from robokin.limits import MAX_ORIENTATIONS, MAX_VOXEL, MIN_VOXEL
from robokin.parallel.options import add_executor_arguments

NAME = "reachability"
HELP = "reachability map: per voxel, the fraction of K tool orientations IK reaches in limits"


EXAMPLES = [
    "robokin reachability anthropomorphic_6r --voxel 0.1 --orientations 20",
    "robokin reachability puma560 --voxel 0.1 -o map.npz --plot map.png --json",
    "robokin reachability puma560 --mm --voxel 100 --orientations 10",
]


def add_arguments(parser) -> None:  # noqa: D103
    add_robot_arguments(parser)
    parser.add_argument(
        "--voxel", type=float, default=None, help="voxel side [m; --mm: mm] (default 0.05 m)"
    )
    parser.add_argument(
        "--orientations",
        type=bounded_int(1, MAX_ORIENTATIONS, "an orientation count"),
        default=50,
        help=f"tool orientations per voxel (default 50, at most {MAX_ORIENTATIONS})",
    )
    parser.add_argument("--seed", type=seed_value, default=0, help="seed (default 0)")
    add_executor_arguments(parser)
    parser.add_argument(
        "--ik",
        choices=("auto", "analytic", "numerical"),
        default="auto",
        help="IK engine (default auto: closed form if the arm has one)",
    )
    parser.add_argument("-o", "--output", metavar="MAP.npz", help="write the map (.npz)")
    parser.add_argument("--plot", metavar="OUT.png", help="plot slices of the map")
    parser.add_argument(
        "--html", metavar="OUT.html", help="a standalone meshcat page with the coloured voxels"
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    add_length_argument(parser)  # the map file (-o) stays SI


def in_units(out: dict, units) -> dict:
    """The JSON object of a map with its lengths, areas and volumes in ``units``."""
    if units.is_si:
        return out
    powers = {"voxel": 1, "origin": 1, "area_reachable": 2, "area_dexterous": 2}
    powers |= {"volume_reachable": 3, "volume_dexterous": 3}
    return scaled(out, units, powers) | {"units": units.to_dict()}


def run(args) -> int:  # noqa: D103
    from robokin.analysis.reachability import ReachabilityError, reachability
    from robokin.parallel.options import check_executor_arguments, executor_from_arguments

    if args.plot:
        from robokin.analysis.plots import require_matplotlib

        require_matplotlib()
    if args.html:
        from robokin.viewer._deps import require_meshcat

        require_meshcat()
    units = units_from_args(args)
    voxel = 0.05 if args.voxel is None else args.voxel * units.length_scale
    if not MIN_VOXEL <= voxel <= MAX_VOXEL:  # (also false for NaN)
        s = units.length_scale
        raise ReachabilityError(
            f"voxel must be in [{MIN_VOXEL / s:g}, {MAX_VOXEL / s:g}] {units.length}, "
            f"got {args.voxel:g}",
            source=args.source,
            where="--voxel",
        )
    check_executor_arguments(args, ReachabilityError)
    paths = [args.output, args.plot, args.html]
    check_outputs([p for p in paths if p], inputs=[args.source])  # before the long work
    robot = load_robot(args)
    with executor_from_arguments(args) as ex:
        m = reachability(robot, voxel, args.orientations, args.seed, executor=ex, engine=args.ik)
    outputs = []  # all written together, after all succeeded
    if args.output:
        outputs.append((args.output, m.to_bytes()))
    if args.plot:
        from robokin.analysis.reach_plots import plot_reachability

        png = png_bytes(lambda path: plot_reachability(m, path, title=robot.name))
        outputs.append((args.plot, png))
    if args.html:
        from robokin.viewer.voxels import voxel_page

        outputs.append((args.html, voxel_page(robot, m)[0]))
    write_outputs(outputs, inputs=[args.source])
    out = in_units(m.to_dict(), units)
    if args.json:
        print_json(out)
        return 0
    unit = f"{units.length}^2" if m.planar else f"{units.length}^3"
    reach = out["area_reachable"] if m.planar else out["volume_reachable"]
    dex = out["area_dexterous"] if m.planar else out["volume_dexterous"]
    print(
        f"{robot.name}: {out['reachable_voxels']}/{out['voxels']} voxels reachable "
        f"(voxel {out['voxel']:g} {units.length}, {out['orientations']} orientations), mean index "
        f"{out['mean_index']:.3f}; reachable {reach:.4g} {unit}, dexterous {dex:.4g} {unit}"
    )
    if out.get("note"):
        print(f"note: {out['note']}")
    print(
        f"{out['ik_queries']} IK queries ({out['solver']}) in {out['seconds']:.2f} s on "
        f"{out['engine']} ({out['workers']} workers): {out['queries_per_second']:.3g} queries/s"
    )
    return 0
