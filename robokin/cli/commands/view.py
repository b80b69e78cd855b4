"""``robokin view``: the arm in meshcat on 127.0.0.1, or as a standalone page."""

from __future__ import annotations

import sys

from robokin.cli.common import (
    add_robot_arguments,
    check_outputs,
    check_q_option,
    load_robot,
    port_value,
    q_from_text,
    write_output,
)
from robokin.cli.units import add_unit_arguments, units_from_args
from robokin.errors import JointError

NAME = "view"
HELP = "show the arm with its DH frames in meshcat (127.0.0.1) or write a standalone page"


EXAMPLES = [
    "robokin view stanford",
    "robokin view puma560 --q 0,0.5,-0.5,0,0.5,0 --html puma560.html",
    "robokin view stanford --sweep --port 7001",
]


def add_arguments(parser) -> None:  # noqa: D103
    add_robot_arguments(parser)
    parser.add_argument("--q", metavar="Q", help="joint values, comma-separated, SI")
    add_unit_arguments(parser)  # for --q
    parser.add_argument("--sweep", action="store_true", help="animate each joint through its range")
    parser.add_argument(
        "--trajectory", metavar="Q.csv", help="animate a CSV of q rows (header q1..qn optional)"
    )
    parser.add_argument(
        "--html",
        metavar="OUT.html",
        help="write a standalone page (works from file://) instead of serving",
    )
    parser.add_argument(
        "--port",
        type=port_value,
        metavar="P",
        help="serve on this port of 127.0.0.1 (error if taken; default: "
        "the first free port from 7000)",
    )
    parser.add_argument(
        "--no-frames",
        action="store_true",
        help="hide the DH frame triads (toggle them in meshcat's scene tree)",
    )
    parser.add_argument("--no-labels", action="store_true", help="no frame-name labels")
    parser.add_argument(
        "--no-teach",
        action="store_true",
        help="no teach panel (joint sliders, tool pose, jog); the page opens at "
        "PAGE.html#q=v1,v2,... (SI) otherwise",
    )
    parser.add_argument(
        "--package-dir",
        action="append",
        metavar="DIR",
        help="folder for package:// meshes of a foreign URDF (repeatable)",
    )


def _source_and_package_dirs(args):
    """SOURCE (an example-robot-data name becomes its URDF) and the mesh folders."""
    from robokin import robots_by_name

    source = robots_by_name.resolve(args.source)
    if source is args.source:
        return source, args.package_dir
    return source, [*(args.package_dir or []), *map(str, robots_by_name.package_dirs())]


def run(args) -> int:  # noqa: D103
    from robokin import viewer

    check_outputs([args.html], inputs=[args.source, args.trajectory])
    q = q_from_text(args.q, source=args.source)
    if q is not None:
        check_q_option(load_robot(args), q)
    if q is not None and not units_from_args(args).is_si:
        from robokin.cli.commands.fk import user_q_to_si

        q = user_q_to_si(load_robot(args), q, units_from_args(args))
    trajectory = viewer.q_rows_from_csv(args.trajectory) if args.trajectory else None
    if trajectory is not None:  # its width, and one warning for rows outside the limits
        try:
            trajectory = load_robot(args).check_Q(trajectory)
        except JointError as err:
            raise JointError(err.what, source=args.trajectory, where=err.where) from err
    source, package_dirs = _source_and_package_dirs(args)
    scene, _ = viewer.scene_for(
        load_robot(args) if args.base or args.tip else source,
        q=q,
        sweep=args.sweep,
        trajectory=trajectory,
        frames=not args.no_frames,
        labels=not args.no_labels,
        package_dirs=package_dirs,
    )
    scene.teach = not args.no_teach
    if args.html:
        write_output(args.html, scene.html(), inputs=[args.source, args.trajectory])
        if scene.teach_note:
            print(f"robokin: note: no teach panel: {scene.teach_note}", file=sys.stderr)
        return 0
    server = viewer.serve(
        scene, port=args.port, block=False, announce=lambda line: print(line, flush=True)
    )
    server.serve_forever()
    sys.stdout.flush()
    return 0
