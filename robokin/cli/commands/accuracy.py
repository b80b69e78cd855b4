"""``robokin accuracy``: ISO 9283 pose accuracy (AP) and repeatability (RP)."""

from __future__ import annotations

import sys

from robokin.cli.common import check_outputs, print_json, write_outputs
from robokin.errors import MeasurementError, RobokinError

NAME = "accuracy"
HELP = "ISO 9283 pose accuracy and repeatability from repeated measurements, or the test poses"
POSITION = ("x", "y", "z")
ORIENTATION = ("a", "b", "c")
MIN_REPEATS = 2


def add_arguments(parser) -> None:  # noqa: D103
    parser.add_argument(
        "measurements",
        nargs="?",
        metavar="MEAS.csv",
        help="columns pose,x,y,z,cx,cy,cz [m] (attained, commanded), optionally "
        "a,b,c,ca,cb,cc [rad]; one line per repeated measurement",
    )
    parser.add_argument(
        "--plan",
        action="store_true",
        help="write the five ISO 9283 test positions of a cube (--center, --side) to -o",
    )
    parser.add_argument("--center", metavar="X,Y,Z", help="--plan: cube centre [m]")
    parser.add_argument("--side", type=float, metavar="L", help="--plan: cube side [m]")
    parser.add_argument("-o", "--output", metavar="OUT", help="--plan: positions file to write")
    parser.add_argument(
        "--predict",
        metavar="ARM",
        help="predict RP from joint noise and AP from parameter std at --q (Monte Carlo)",
    )
    parser.add_argument("--q", metavar="Q1,...", help="--predict: the configuration [rad or m]")
    parser.add_argument(
        "--sigma-q", type=float, default=1e-4, metavar="RAD", help="--predict: joint noise std"
    )
    parser.add_argument(
        "--sigma-params",
        default="1e-4,1e-4",
        metavar="M,RAD",
        help="--predict: std of the DH lengths and angles (e.g. a calibration's std)",
    )
    parser.add_argument(
        "--samples", type=int, default=2000, metavar="N", help="--predict: Monte-Carlo samples"
    )
    parser.add_argument("--json", action="store_true", help="print a JSON object")


def _plan(args) -> int:
    import math

    from robokin.analysis.iso9283 import iso_cube_poses

    if not args.output or args.center is None or args.side is None:
        raise RobokinError("--plan needs --center X,Y,Z, --side L and -o OUT", source="--plan")
    try:
        center = [float(v) for v in args.center.split(",")]
    except ValueError as err:
        raise RobokinError(f"expected X,Y,Z, got {args.center[:40]!r}", source="--center") from err
    if len(center) != 3 or not all(math.isfinite(v) and abs(v) <= 1e3 for v in center):
        raise RobokinError(
            f"expected three finite X,Y,Z [m], got {args.center[:40]!r}", source="--center"
        )
    if not (math.isfinite(args.side) and 0 < args.side <= 1e3):
        raise RobokinError(f"must be a positive length [m], got {args.side!r}", source="--side")
    check_outputs([args.output])
    P = iso_cube_poses(center, args.side)
    text = "pose,x,y,z\n" + "".join(
        f"{k + 1},{p[0]!r},{p[1]!r},{p[2]!r}\n" for k, p in enumerate(P.tolist())
    )
    write_outputs([(args.output, text)], announce=False)
    print(f"wrote {args.output} (the five ISO 9283 test positions, metres)", file=sys.stderr)
    return 0


def _read(path: str):
    import numpy as np

    from robokin.calibration.measurements import MAX_FILE_BYTES, data_lines, parse_rows
    from robokin.textfile import read_text

    text = read_text(path, MeasurementError, MAX_FILE_BYTES)
    lines, names = data_lines(text, path)
    need = ["pose", *POSITION, *("c" + k for k in POSITION)]
    missing = [c for c in need if c not in names]
    if missing:
        raise MeasurementError(
            f"missing column(s) {','.join(missing)}; expected pose,x,y,z,cx,cy,cz[,a,b,c,ca,cb,cc]",
            source=path,
            where=f"line {lines[0][0]}",
        )
    cols = list(POSITION)
    if all(k in names and "c" + k in names for k in ORIENTATION):
        cols += list(ORIENTATION)
    data = parse_rows(lines[1:], names, path)
    idx = {c: names.index(c) for c in names}
    poses = data[:, idx["pose"]]
    out = {}
    for pose in sorted(set(poses.tolist())):
        rows = data[poses == pose]
        attained = rows[:, [idx[c] for c in cols]]
        commanded = rows[:, [idx["c" + c] for c in cols]]
        if len(rows) < MIN_REPEATS:
            raise MeasurementError(
                f"pose {pose:g} has {len(rows)} measurement; repeatability needs at least "
                f"{MIN_REPEATS} (the standard: 30)",
                source=path,
            )
        if np.ptp(commanded, axis=0).max() > 0:
            raise MeasurementError(
                f"pose {pose:g}: the commanded pose differs between its lines", source=path
            )
        out[f"{pose:g}"] = (attained, commanded[0])
    return out


def _floats(text: str, option: str, n: int | None = None) -> list[float]:
    import math

    try:
        values = [float(v) for v in text.split(",")]
    except ValueError as err:
        raise RobokinError(f"expected numbers, got {text[:40]!r}", source=option) from err
    if (n is not None and len(values) != n) or not all(math.isfinite(v) for v in values):
        raise RobokinError(
            f"expected {n or 'some'} finite numbers, got {text[:40]!r}", source=option
        )
    return values


def _predict(args) -> int:
    from robokin.analysis.iso9283 import predict_ap_rp
    from robokin.sources import table_from_source

    table = table_from_source(args.predict)
    if args.q is None:
        raise RobokinError(f"give the configuration: {table.nq} values", source="--q")
    q = _floats(args.q, "--q", table.nq)
    s_len, s_ang = _floats(args.sigma_params, "--sigma-params", 2)
    for name, v in (
        ("--sigma-q", args.sigma_q),
        ("--sigma-params", s_len),
        ("--sigma-params", s_ang),
    ):
        if not 0 <= v <= 1:
            raise RobokinError(f"must be from 0 to 1, got {v!r}", source=name)
    if not 2 <= args.samples <= 1_000_000:
        raise RobokinError(f"must be from 2 to 1000000, got {args.samples}", source="--samples")
    r = predict_ap_rp(table, q, args.sigma_q, s_len, s_ang, args.samples)
    if args.json:
        print_json(r | {"units": {"length": "m"}})
    else:
        print(
            f"{table.name} at q = {q}: predicted repeatability RP {r['RP_l'] * 1e3:.4g} mm "
            f"(joint noise {args.sigma_q:g}), accuracy AP {r['AP_P'] * 1e3:.4g} mm (parameter "
            f"std {s_len:g} m, {s_ang:g} rad; {r['samples']} Monte-Carlo samples)"
        )
    return 0


def run(args) -> int:  # noqa: D103
    from robokin.analysis.iso9283 import pose_accuracy

    if args.plan:
        return _plan(args)
    if args.predict:
        return _predict(args)
    if not args.measurements:
        raise RobokinError("give MEAS.csv, or --plan to write the test positions", source=NAME)
    per_pose = {k: pose_accuracy(a, c) for k, (a, c) in _read(args.measurements).items()}
    if args.json:
        print_json({"poses": per_pose, "units": {"length": "m", "angle": "rad"}})
        return 0
    for key, r in per_pose.items():
        line = (
            f"pose {key} ({r['n']} measurements): accuracy AP {r['AP_P'] * 1e3:.4g} mm, "
            f"repeatability RP {r['RP_l'] * 1e3:.4g} mm"
        )
        if "AP_a" in r:
            ap = "/".join(f"{r['AP_' + k] * 1e3:.3g}" for k in "abc")
            rp = "/".join(f"{r['RP_' + k] * 1e3:.3g}" for k in "abc")
            line += f"; orientation AP a/b/c {ap} mrad, RP +-{rp} mrad"
        print(line)
    return 0
