"""``robokin convert``: a DH table to URDF (and the xacro it came from)."""

from __future__ import annotations

import sys

from robokin.cli.common import check_outputs, write_outputs
from robokin.description import urdf_from_xacro_text, xacro_from_table
from robokin.description.urdf_cache import cached_urdf
from robokin.sources import table_from_source

NAME = "convert"
HELP = "convert a DH table to URDF (stdout without -o), optionally writing the xacro"


EXAMPLES = [
    "robokin convert stanford -o stanford.urdf",
    "robokin convert arm.yaml -o arm.urdf --xacro arm.urdf.xacro",
    "robokin convert puma560 > puma560.urdf",
]


def add_arguments(parser) -> None:  # noqa: D103
    parser.add_argument("source", help="catalog name or table file")
    parser.add_argument("-o", "--output", metavar="OUT.urdf", help="URDF file to write")
    parser.add_argument(
        "--xacro", metavar="OUT.urdf.xacro", help="also write the self-contained xacro model"
    )


def run(args) -> int:  # noqa: D103
    check_outputs([args.output, args.xacro], inputs=[args.source])
    table = table_from_source(args.source)
    xacro_text = xacro_from_table(table)
    urdf = cached_urdf(xacro_text, lambda text: urdf_from_xacro_text(text, source=args.source))
    outputs = [(args.xacro, xacro_text)] if args.xacro else []
    if args.output:
        outputs.append((args.output, urdf))
    write_outputs(outputs, inputs=[args.source])
    if not args.output:
        sys.stdout.write(urdf)
    return 0
