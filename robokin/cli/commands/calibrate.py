"""``robokin calibrate``: identify DH (and base/tool) errors from measured poses."""

from __future__ import annotations

from robokin.cli.common import check_outputs, json_text, write_outputs
from robokin.errors import RobokinError
from robokin.sources import table_from_source

NAME = "calibrate"
HELP = "calibrate a DH table from measured tool poses (CSV), writing the calibrated table"


def _positive(text: str) -> float:
    import argparse

    try:
        value = float(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from err
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text!r}")
    return value


def add_arguments(parser) -> None:  # noqa: D103
    parser.add_argument("source", metavar="NOMINAL", help="catalog name or table file")
    parser.add_argument(
        "measurements", metavar="MEAS.csv", help="measurements: q1..qn,x,y,z[,qx,qy,qz,qw]"
    )
    parser.add_argument(
        "-o", "--output", metavar="OUT.yaml", required=True, help="calibrated table file to write"
    )
    parser.add_argument(
        "--identify",
        default="dh",
        metavar="dh,base,tool",
        help="parameter groups to estimate (default: dh)",
    )
    parser.add_argument("--urdf", metavar="OUT.urdf", help="also write the calibrated URDF")
    parser.add_argument(
        "--validate",
        metavar="HELD.csv",
        help="held-out measurements: report errors before/after on them",
    )
    parser.add_argument("--report", metavar="R.json", help="write the JSON report")
    parser.add_argument(
        "--sigma-position",
        type=_positive,
        default=1e-4,
        metavar="M",
        help="position noise sigma used as weight [m] (default 1e-4)",
    )
    parser.add_argument(
        "--sigma-orientation",
        type=_positive,
        default=1e-4,
        metavar="RAD",
        help="orientation noise sigma used as weight [rad] (default 1e-4)",
    )
    parser.add_argument(
        "--max-iter",
        type=int,
        default=50,
        metavar="N",
        help="Gauss-Newton iterations at most (default 50)",
    )
    parser.add_argument(
        "--allow-unconverged",
        action="store_true",
        help="write the result even if the solver did not converge",
    )


def run(args) -> int:  # noqa: D103
    from robokin.calibration import Weights, calibrate, read_measurements
    from robokin.calibration.report import summary_from_result
    from robokin.dh.parse import yaml_from_table

    if args.max_iter < 1:
        raise RobokinError(f"must be at least 1, got {args.max_iter}", source="--max-iter")
    from robokin.calibration.model import check_calibratable

    inputs = [args.source, args.measurements, args.validate]
    check_outputs([args.output, args.urdf, args.report], inputs=inputs)
    table = table_from_source(args.source)
    check_calibratable(table)
    meas = read_measurements(args.measurements, nq=table.nq)
    held = read_measurements(args.validate, nq=table.nq) if args.validate else None
    result = calibrate(
        table,
        meas,
        identify=args.identify,
        weights=Weights(args.sigma_position, args.sigma_orientation),
        validate=held,
        max_iter=args.max_iter,
        strict=not args.allow_unconverged,
    )
    # everything is computed before the first file is written
    header = (
        f"calibrated by robokin from {args.measurements} ({meas.n} poses, "
        f"identify {','.join(result.identify)}, "
        f"{'converged' if result.converged else 'NOT converged'})"
    )
    outputs = [(args.output, yaml_from_table(result.table, header=header))]
    if args.urdf:
        from robokin.description.urdf import urdf_from_table

        outputs.append((args.urdf, urdf_from_table(result.table)))
    if args.report:
        outputs.append((args.report, json_text(result.report(), indent=1) + "\n"))
    write_outputs(outputs, inputs=inputs)
    print(summary_from_result(result))
    return 0
