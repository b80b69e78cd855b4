"""``robokin calibrate``: identify DH (and base/tool) errors from measured poses."""

from __future__ import annotations

from robokin.cli.common import check_outputs, json_text, write_outputs
from robokin.errors import RobokinError
from robokin.sources import table_from_source

NAME = "calibrate"
HELP = "calibrate a DH table from measured tool poses (CSV), writing the calibrated table"


MIN_SIGMA, MAX_SIGMA = 1e-12, 1e3  # noise sigmas and plausible errors [m or rad]
TABLE_DEFAULT = "dh"
CHAIN_DEFAULT = "dh,elasticity"  # joint origins, zeros and gravity deflection


def _positive(text: str) -> float:
    import argparse

    try:
        value = float(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from err
    if not MIN_SIGMA <= value <= MAX_SIGMA:
        raise argparse.ArgumentTypeError(
            f"must be a number from {MIN_SIGMA:g} to {MAX_SIGMA:g}, got {text!r}"
        )
    return value


def add_arguments(parser) -> None:  # noqa: D103
    parser.add_argument(
        "source", metavar="NOMINAL", help="catalog name, table file or URDF (a .urdf file)"
    )
    parser.add_argument(
        "measurements",
        metavar="MEAS.csv",
        help="measurements: q1..qn (or joint names),x,y,z[,qx,qy,qz,qw], or markers "
        "m1.x,m1.y,m1.z,... (or x1,y1,z1,...) [m] in a measurement frame (a table: one "
        "marker, a point rigid with tool0), optional sigma [m]",
    )
    parser.add_argument(
        "-o",
        "--output",
        metavar="OUT",
        required=True,
        help="calibrated table file (OUT.yaml), or with a URDF the calibrated URDF",
    )
    parser.add_argument(
        "--identify",
        default=None,
        metavar="GROUPS",
        help="parameter groups to estimate (default: dh for a table, dh,elasticity for a "
        "URDF chain). Tables: dh, base, tool, offsets "
        "(joint zeros), frame and markers (= base and tool; with a marker file the "
        "measurement frame and the marker, always estimated). URDF "
        "chains: dh (= placements,offsets), placements (joint origins), offsets (joint "
        "zeros), full_params (FIGAROH's level: the placements the tip origin determines), "
        "elasticity (joint deflection proportional to the URDF's gravity torque), "
        "frame (measurement frame), markers (points on the tip link); the frame "
        "and the markers are always estimated when the file does not fix them",
    )
    parser.add_argument(
        "--base", metavar="LINK", help="URDF: base link of the chain (default root)"
    )
    parser.add_argument("--tip", metavar="LINK", help="URDF: tip link (default the deepest leaf)")
    parser.add_argument(
        "--fix", metavar="NAMES", default="", help="parameters held at nominal (e.g. d_1,base.z)"
    )
    parser.add_argument(
        "--free", metavar="NAMES", default="", help="parameters estimated besides the groups"
    )
    parser.add_argument(
        "--markers",
        metavar="NAMES",
        help="fit (and validate) only these markers (e.g. m1; a table source: one)",
    )
    parser.add_argument("--urdf", metavar="OUT.urdf", help="also write the calibrated URDF")
    parser.add_argument(
        "--validate",
        metavar="HELD.csv",
        help="held-out measurements: report errors before/after on them",
    )
    parser.add_argument("--report", metavar="R.json", help="write the JSON report")
    parser.add_argument(
        "--plot",
        metavar="OUT.png",
        help="write a figure: error per pose before/after (fitting and held-out data), "
        "the estimates with their std, the correlation matrix",
    )
    parser.add_argument(
        "--report-html", metavar="OUT.html", help="write the summary, the figure and a table"
    )
    parser.add_argument(
        "--sigma-position",
        type=_positive,
        default=None,
        metavar="M",
        help="position noise sigma used as weight [m] (default 1e-4; 1e-3 for a URDF chain); "
        "a fit whose residual stays above 20 x this fails (exit 1); given, it overrides a "
        "sigma column",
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
    if not all(math.isfinite(v) and MIN_SIGMA <= v <= MAX_SIGMA for v in (length, angle)):
        raise RobokinError(
            f"values must be from {MIN_SIGMA:g} to {MAX_SIGMA:g}, got {text[:40]!r}",
            source="--plausible",
        )
    return Plausible(length, angle, 10 * length, 10 * angle)


def _fix_free(args) -> dict:
    def names(text):
        return [t.strip() for t in text.split(",") if t.strip()]

    return {"fix": names(args.fix), "free": names(args.free)}


# options of the table fit that a URDF chain fit does not have: (attribute, default)
TABLE_ONLY = {
    "--loss": ("loss", "l2"),
    "--parameterization": ("parameterization", "auto"),
    "--plausible": ("plausible", None),
    "--criterion": ("criterion", "O1"),
}


def _refuse_table_only_options(args) -> None:
    """A URDF chain fit refuses the table fit's options rather than ignore them."""
    for option, (attr, default) in TABLE_ONLY.items():
        if getattr(args, attr) != default:
            raise RobokinError(
                f"applies to a DH table source only; a URDF chain fit is plain least "
                f"squares (leave {option} out)",
                source=args.source,
                where=option,
            )


def _urdf_path(source: str) -> str | None:
    """SOURCE as a URDF file: a .urdf/.xml path, or an example-robot-data robot by name."""
    from robokin import robots_by_name
    from robokin.sources import is_urdf

    if is_urdf(source):
        return source
    path = robots_by_name.resolve(source)
    return None if path is source else str(path)


def run_chain(args) -> int:
    """Calibrate a URDF sub-chain from marker (or section 5) measurements."""
    import sys

    from robokin.calibration.chain import ChainModel, parse_chain_groups
    from robokin.calibration.chain_fit import fit_chain, geometry_fit
    from robokin.calibration.chain_report import (
        add_urdf_section,
        chain_report,
        chain_summary,
        failure_line,
        validation,
    )
    from robokin.calibration.marker_file import read_marker_file
    from robokin.calibration.urdf_write import calibrated_origins, urdf_with_origins
    from robokin.errors import DescriptionError
    from robokin.extract.urdf_chain import tree_from_urdf_text
    from robokin.limits import MAX_URDF_BYTES
    from robokin.textfile import read_text

    if args.urdf:
        raise RobokinError("with a URDF source, -o writes the calibrated URDF", source="--urdf")
    if not str(args.output).lower().endswith((".urdf", ".xml")):
        raise RobokinError(
            f"with a URDF source, -o writes the calibrated URDF: name it .urdf, not "
            f"{args.output!r}",
            source="-o",
        )
    _refuse_table_only_options(args)
    groups = parse_chain_groups(args.identify or CHAIN_DEFAULT)
    inputs = [args.source, args.measurements, args.validate]
    check_outputs([args.output, args.report, args.plot, args.report_html], inputs=inputs)
    text = read_text(args.source, DescriptionError, MAX_URDF_BYTES)
    tree = tree_from_urdf_text(text, source=args.source)
    base = args.base or tree.root
    tree.check_link(base, "--base")
    tip = args.tip or tree.default_tip(base)
    names = ChainModel(tree, base, tip, ()).joint_names
    data = read_marker_file(args.measurements, names)
    held = read_marker_file(args.validate, names) if args.validate else None
    if args.markers:
        data = data.only(args.markers.split(","))
        held = None if held is None else held.only(args.markers.split(","))
    _print_warnings((data, held))
    if held is not None and held.markers != data.markers:
        raise RobokinError(
            f"markers {','.join(held.markers)}, but the fitting data have {','.join(data.markers)}",
            source=args.validate,
        )
    model = ChainModel(tree, base, tip, data.markers, urdf_text=text)
    if args.identify is None and "elasticity" in groups:
        try:
            model.torques(data.Q)
        except RobokinError as err:  # the default asked for them: go on without
            print(f"robokin: warning: {err}; the compliances are not estimated", file=sys.stderr)
            groups = tuple(g for g in groups if g != "elasticity")
    sigma = args.sigma_position or 1e-3
    if args.sigma_position is not None and data.sigma is not None:
        from dataclasses import replace

        data = replace(data, sigma=None)  # the option overrides the file's sigma column
    options = {"sigma": sigma, "max_iter": args.max_iter, **_fix_free(args)}
    fit = fit_chain(model, data, groups, **options)
    geometry = geometry_fit(fit, data, options)
    rep = chain_report(fit, args.source, data.n, None if held is None else validation(fit, held))
    if geometry is not fit:
        add_urdf_section(rep, geometry, None if held is None else validation(geometry, held))
    if fit.failed or (not fit.converged and not args.allow_unconverged):
        what = failure_line(rep) if fit.failed else f"not converged: {fit.message}"
        print(f"robokin: error: {args.measurements}: {what}", file=sys.stderr)
        return 1
    out = urdf_with_origins(text, calibrated_origins(model, geometry.theta), args.source)
    outputs = [(args.output, out)]
    if args.report:
        outputs.append((args.report, json_text(rep, indent=1) + "\n"))
    if args.plot or args.report_html:
        from robokin.calibration.chain_fit import pose_errors

        per_pose = {
            "fit": (
                pose_errors(model, fit.theta_registered, fit.T_registered, data),
                pose_errors(model, fit.theta, fit.T_meas_base, data),
            )
        }
        if held is not None:
            per_pose["held-out"] = (
                pose_errors(model, fit.theta_registered, fit.T_registered, held),
                pose_errors(model, fit.theta, fit.T_meas_base, held),
            )
        outputs += _pictures(args, rep, per_pose, chain_summary(rep))
    write_outputs(outputs, inputs=inputs)
    print(chain_summary(rep))
    return 0


def _pictures(args, rep: dict, per_pose: dict, summary: str) -> list:
    """The ``--plot`` and ``--report-html`` outputs."""
    from robokin.calibration.plots import html_report, parts_from_report, png_from_parts

    params, names, corr = parts_from_report(rep)
    png = png_from_parts(per_pose, params, names, corr)
    out = [(args.plot, png)] if args.plot else []
    if args.report_html:
        title = f"calibration of {rep['robot']} from {args.measurements}"
        out.append((args.report_html, html_report(title, summary, png, params)))
    return out


def _print_warnings(data_sets) -> None:
    import sys

    for d in data_sets:
        for w in [] if d is None else d.warnings:
            print(f"robokin: warning: {w}", file=sys.stderr)


def _table_sigma(args, meas) -> float:
    """The position sigma [m] of a table fit: the option, else a sigma column, else 1e-4.

    A table fit weighs every pose alike, so a sigma column must hold one value.
    """
    if args.sigma_position is not None or meas.sigma is None:
        return args.sigma_position or 1e-4
    sigma = float(meas.sigma[0])
    if not (meas.sigma == sigma).all():
        raise RobokinError(
            "a sigma column that varies from row to row is read for URDF chains only; "
            "for a table give one value with --sigma-position",
            source=args.measurements,
            where="column sigma",
        )
    if not MIN_SIGMA <= sigma <= MAX_SIGMA:
        raise RobokinError(
            f"sigma must be from {MIN_SIGMA:g} to {MAX_SIGMA:g} m, got {sigma!r}",
            source=args.measurements,
            where="column sigma",
        )
    return sigma


def _table_data(args, table, joints):
    """(fitting data, held-out data) of a table source: section 5 or marker data.

    With marker data (contract 5.1) the held-out file must be marker data
    of the same marker.
    """
    from robokin.calibration.marker_file import MarkerData
    from robokin.calibration.table_markers import read_for_table

    meas = read_for_table(args.measurements, joints, table.nq, args.markers)
    held = read_for_table(args.validate, joints, table.nq, args.markers) if args.validate else None
    marker = isinstance(meas, MarkerData)
    if held is not None and marker and getattr(held, "markers", None) != meas.markers:
        raise RobokinError(
            f"the fitting data are marker {meas.markers[0]} in a measurement frame; give the "
            "held-out data the same way",
            source=args.validate,
        )
    if not marker and isinstance(held, MarkerData):
        raise RobokinError(
            "marker data, but the fitting data are tool0 positions in base_link (x,y,z)",
            source=args.validate,
        )
    return meas, held


def run(args) -> int:  # noqa: D103
    from robokin.calibration import Weights, calibrate

    urdf = _urdf_path(args.source)
    if urdf is not None:
        args.source = urdf
        return run_chain(args)
    if args.base or args.tip:
        raise RobokinError("--base and --tip choose a chain of a URDF source", source="--base")
    from robokin.calibration.report import summary_from_result
    from robokin.dh.parse import yaml_from_table
    from robokin.names import joint as joint_name

    if args.max_iter < 1:
        raise RobokinError(f"must be at least 1, got {args.max_iter}", source="--max-iter")
    from robokin.calibration.model import check_calibratable

    plausible = _plausible(args.plausible)
    inputs = [args.source, args.measurements, args.validate]
    check_outputs([args.output, args.urdf, args.report, args.plot, args.report_html], inputs=inputs)
    table = table_from_source(args.source)
    check_calibratable(table)
    joints = [joint_name(i) for i in table.active_rows]
    meas, held = _table_data(args, table, joints)
    _print_warnings([meas, held])
    options = {
        "identify": args.identify or TABLE_DEFAULT,
        "weights": Weights(_table_sigma(args, meas), args.sigma_orientation),
        "validate": held,
        "max_iter": args.max_iter,
        "strict": not args.allow_unconverged,
        "parameterization": args.parameterization,
        "loss": args.loss,
        "plausible": plausible,
        "criterion": args.criterion,
        **_fix_free(args),
    }
    from robokin.calibration.marker_file import MarkerData

    if isinstance(meas, MarkerData):  # one marker on tool0 in a measurement frame
        from robokin.calibration.table_markers import calibrate_markers

        marked = calibrate_markers(table, meas, **options)
        result, calibrated, rep = marked.result, marked.table, marked.report()
        summary, meas, held = marked.summary(), marked.measurements, marked.held
    else:
        result = calibrate(table, meas, **options)
        calibrated, rep, summary = result.table, result.report(), summary_from_result(result)
    from robokin.calibration.chain_fit import FAR_ABOVE

    scale = result.solution.residual_sigma_scale
    if not scale <= FAR_ABOVE:
        import sys

        rms = result.fit_after["position_rms"]
        print(
            f"robokin: error: {args.measurements}: calibration failed: the residual stays at "
            f"{rms * 1e3:.3g} mm RMS, {scale:.3g} x the noise sigma "
            f"{result.weights.position * 1e3:.3g} mm (more than {FAR_ABOVE:g} x; if the noise "
            "is really larger, say so with --sigma-position / --sigma-orientation)",
            file=sys.stderr,
        )
        return 1
    # everything is computed before the first file is written
    header = (
        f"calibrated by robokin from {args.measurements} ({result.measurements} poses, "
        f"identify {','.join(result.identify)}, "
        f"{'converged' if result.converged else 'NOT converged'})"
    )
    if "frame" in rep:  # marker data
        name = next(iter(rep["markers"]))
        header += (
            f"; measured: marker {name} in a measurement frame (base and tool nominal; "
            "the frame and the marker are in the report)"
        )
    outputs = [(args.output, yaml_from_table(calibrated, header=header))]
    if args.urdf:
        from robokin.description.urdf import urdf_from_table

        outputs.append((args.urdf, urdf_from_table(calibrated)))
    if args.report:
        outputs.append((args.report, json_text(rep, indent=1) + "\n"))
    if args.plot or args.report_html:
        import numpy as np

        from robokin.calibration.identify import residuals

        def errs(gamma, m):
            return np.linalg.norm(residuals(result.model, gamma, m)[:, :3], axis=1)

        sets = [("fit", meas)] + ([("held-out", held)] if held is not None else [])
        per_pose = {
            name: (errs(result.model.gamma0, m), errs(result.solution.gamma, m)) for name, m in sets
        }
        outputs += _pictures(args, rep, per_pose, summary)
    write_outputs(outputs, inputs=inputs)
    print(summary)
    return 0
