"""``robokin export``: a robot as MJCF (MuJoCo) or as a ROS 2 description package."""

from __future__ import annotations

import sys

NAME = "export"
HELP = "export a robot as MJCF for MuJoCo (--format mjcf) or a ROS 2 package (--format ros2)"


def add_arguments(parser) -> None:  # noqa: D103
    parser.add_argument("source", help="catalog name, table file or (mjcf) URDF file")
    parser.add_argument("--format", required=True, metavar="FORMAT", help="mjcf | ros2", dest="fmt")
    parser.add_argument(
        "-o",
        "--output",
        metavar="PATH",
        help="mjcf: the .xml file (stdout without -o; meshes beside it in <stem>_meshes/); "
        "ros2: the package folder, named as the package (default <robot>_description)",
    )
    parser.add_argument(
        "--actuators", action="store_true", help="mjcf: a position actuator on each active joint"
    )
    parser.add_argument(
        "--frame", metavar="LINK", help="mjcf: the link that carries the tool0 site"
    )
    parser.add_argument(
        "--force", action="store_true", help="replace an existing file or non-empty folder"
    )


def run(args) -> int:  # noqa: D103
    import robokin
    from robokin import export

    export.writer(args.fmt)  # an unknown format before any work
    robot = robokin.load(args.source)
    if args.output is None and args.fmt == "mjcf":
        files = export.mjcf_files(robot, "model.xml", frame=args.frame, actuators=args.actuators)
        if len(files) > 1:
            from robokin.errors import OutputError

            raise OutputError("this robot has mesh files: give -o OUT.xml", source=args.source)
        sys.stdout.write(files["model.xml"])
        return 0
    output = args.output or f"{robot.name.lower()}_description"
    written = export.export(
        robot, args.fmt, output, force=args.force, frame=args.frame, actuators=args.actuators
    )
    for path in written:
        print(f"wrote {path}", file=sys.stderr)
    return 0
