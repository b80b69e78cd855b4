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
        default=100,
        metavar="N",
        help="Gauss-Newton iterations per solve at most (default 100)",
    )
    parser.add_argument(
        "--parameterization",
        choices=("auto", "dh", "hayati"),
        default="auto",
        help="per joint pair: auto (default) uses Hayati's beta instead of d where "
        "consecutive axes are nearly parallel; dh never; hayati within 45 degrees of parallel",
    )
    parser.add_argument(
        "--loss",
        choices=("l2", "huber", "cauchy"),
        default="l2",
        help="l2 (default) or a robust loss for data with gross outliers (named in the report)",
    )
    parser.add_argument(
        "--plausible",
        metavar="M,RAD",
        help="plausible DH parameter errors (length m, angle rad; default 1e-3,2e-3; base "
        "and tool 10x): a parameter the data cannot determine better is held at nominal",
    )
    parser.add_argument(
        "--criterion",
        choices=("O1", "O3", "D"),
        default="O1",
        help="observability index reported for the poses against random ones (default O1)",
    )
    parser.add_argument(
        "--allow-unconverged",
        action="store_true",
        help="write the result even if the solver did not converge",
    )


def _plausible(text: str | None):
    import math

    from robokin.calibration.identify import Plausible

    if text is None:
        return None
    parts = text.split(",")
    try:
        length, angle = (float(v) for v in parts)
    except ValueError as err:
        raise RobokinError(
            f"expected LENGTH,ANGLE (two positive numbers), got {text[:40]!r}", source="--plausible"
        ) from err
    if not all(math.isfinite(v) and v > 0 for v in (length, angle)):
        raise RobokinError(f"values must be positive, got {text[:40]!r}", source="--plausible")
    return Plausible(length, angle, 10 * length, 10 * angle)


def run(args) -> int:  # noqa: D103
    from robokin.calibration import Weights, calibrate, read_measurements
    from robokin.calibration.report import summary_from_result
    from robokin.dh.parse import yaml_from_table

    if args.max_iter < 1:
        raise RobokinError(f"must be at least 1, got {args.max_iter}", source="--max-iter")
    from robokin.calibration.model import check_calibratable

    plausible = _plausible(args.plausible)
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
        parameterization=args.parameterization,
        loss=args.loss,
        plausible=plausible,
        criterion=args.criterion,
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
