"""``robokin simulate``: synthetic calibration measurements of a perturbed arm."""

from __future__ import annotations

from robokin.cli.common import bounded_int, check_outputs, seed_value, write_outputs
from robokin.errors import RobokinError
from robokin.limits import MAX_POSES, MAX_SIMULATE_SIGMA
from robokin.sources import table_from_source

NAME = "simulate"
HELP = "simulate noisy tool measurements of a randomly perturbed copy of an arm"


EXAMPLES = [
    "robokin simulate stanford --poses 40 --noise 1e-4 -o meas.csv --truth truth.yaml",
    "robokin simulate puma560 --poses 60 --noise 1e-4 --pose -o meas.csv",
    "robokin simulate truth.yaml --poses 40 --noise 1e-4 --perturb 0 -o held.csv",
]


def add_arguments(parser) -> None:  # noqa: D103
    parser.add_argument("source", help="catalog name or table file")
    parser.add_argument(
        "--poses",
        type=bounded_int(1, MAX_POSES, "a number of poses"),
        required=True,
        metavar="L",
        help="number of measured configurations",
    )
    parser.add_argument(
        "--noise",
        type=float,
        required=True,
        metavar="SIGMA",
        help="position noise sigma [m] per coordinate",
    )
    parser.add_argument(
        "--perturb",
        type=float,
        default=1e-3,
        metavar="S",
        help="sigma of the parameter errors of the truth: S m for lengths, "
        "S rad for angles (default 1e-3)",
    )
    parser.add_argument("--seed", type=seed_value, default=0, help="random seed (default 0)")
    parser.add_argument(
        "-o", "--output", metavar="MEAS.csv", required=True, help="measurement file to write"
    )
    parser.add_argument("--truth", metavar="TRUE.yaml", help="also write the true table")
    parser.add_argument(
        "--pose",
        action="store_true",
        help="full-pose measurements (x,y,z,qx,qy,qz,qw); default position",
    )
    parser.add_argument(
        "--noise-angle",
        type=float,
        metavar="RAD",
        help="orientation noise sigma [rad] (default: the --noise number)",
    )
    parser.add_argument(
        "--perturb-beta",
        action="store_true",
        help="also tilt (nearly) parallel consecutive axes (Hayati's beta; a truth that "
        "standard DH cannot represent)",
    )
    parser.add_argument(
        "--poses-file",
        metavar="POSES.csv",
        help="measure at these configurations (q1..qn, e.g. from plan-poses) instead of random",
    )
    parser.add_argument(
        "--perturb-frames",
        action="store_true",
        help="also perturb the base and tool frames of the truth",
    )


def _check(name: str, value: float | None, minimum: float = 0.0) -> None:
    import math

    if value is not None and not (math.isfinite(value) and minimum <= value <= MAX_SIMULATE_SIGMA):
        raise RobokinError(
            f"must be a number in [{minimum:g}, {MAX_SIMULATE_SIGMA:g}], got {value!r}",
            source=name,
        )


def _check_written(measurements: str, truth: str | None, source: str) -> None:
    """Read back what would be written: robokin must accept its own measurements and truth."""
    from robokin.calibration import measurements_from_text
    from robokin.dh.parse import table_from_yaml

    try:
        measurements_from_text(measurements, source="the measurements")
        if truth is not None:
            table_from_yaml(truth, source="the true table")
    except RobokinError as err:
        raise RobokinError(
            f"the simulated data would not be readable ({err}); nothing written", source=source
        ) from err


def run(args) -> int:  # noqa: D103
    from robokin.calibration import simulate, text_from_measurements
    from robokin.dh.parse import yaml_from_table

    if args.poses < 1:
        raise RobokinError(f"must be at least 1, got {args.poses}", source="--poses")
    _check("--noise", args.noise)
    _check("--perturb", args.perturb)
    _check("--noise-angle", args.noise_angle)
    check_outputs([args.output, args.truth], inputs=[args.source])
    table = table_from_source(args.source)
    from robokin.calibration.model import check_calibratable

    check_calibratable(table)
    Q = None
    if args.poses_file:
        from robokin.calibration.planning import read_poses

        Q = read_poses(args.poses_file, table.nq)
        if args.poses != len(Q):
            import sys

            print(
                f"robokin: warning: {args.poses_file}: measuring its {len(Q)} configurations, "
                f"not --poses {args.poses}",
                file=sys.stderr,
            )
        args.poses = len(Q)
    meas, truth = simulate(
        table,
        args.poses,
        args.noise,
        perturb=args.perturb,
        seed=args.seed,
        orientation=args.pose,
        noise_angle=args.noise_angle,
        perturb_frames=args.perturb_frames,
        perturb_beta=args.perturb_beta,
        Q=Q,
    )
    outputs = [(args.output, text_from_measurements(meas))]
    if args.truth:
        header = (
            f"simulated truth: {table.name} perturbed by sigma {args.perturb:g} m/rad, "
            f"seed {args.seed}"
        )
        outputs.append((args.truth, yaml_from_table(truth, header=header)))
    _check_written(outputs[0][1], outputs[1][1] if args.truth else None, args.source)
    write_outputs(outputs, inputs=[args.source])
    what = f"a perturbed {table.name}" if args.perturb > 0 else f"{table.name} (not perturbed)"
    print(f"{args.poses} {'pose' if args.pose else 'position'} measurements of {what}")
    return 0
