"""``robokin dh-from-urdf``: extract a DH table from a serial chain of a URDF."""

from __future__ import annotations

import sys

from robokin.cli.common import check_outputs, write_output
from robokin.dh.parse import table_from_yaml, yaml_from_table
from robokin.errors import DescriptionError, TableError
from robokin.extract import table_from_urdf

NAME = "dh-from-urdf"
HELP = "extract a DH table (with base and tool frames) from a serial chain in a URDF"


EXAMPLES = [
    "robokin dh-from-urdf robot.urdf -o robot.yaml",
    "robokin dh-from-urdf robot.urdf --base base_link --tip tool0 --convention mdh",
]


def add_arguments(parser) -> None:  # noqa: D103
    parser.add_argument(
        "source", metavar="URDF", help="URDF file or example-robot-data name (robokin list --all)"
    )
    parser.add_argument("--base", metavar="LINK", help="base link (default: the root link)")
    parser.add_argument(
        "--tip",
        metavar="LINK",
        help="tip link (default: the deepest leaf below the base, if unique)",
    )
    parser.add_argument(
        "--convention",
        choices=("dh", "mdh"),
        default="dh",
        help="standard (dh, default) or modified/Craig (mdh) DH",
    )
    parser.add_argument("--name", help="table name (default: the URDF robot name)")
    parser.add_argument(
        "-o", "--output", metavar="TABLE.yaml", help="table file to write (stdout without -o)"
    )


def run(args) -> int:  # noqa: D103
    check_outputs([args.output], inputs=[args.source])
    from robokin import robots_by_name

    table = table_from_urdf(
        robots_by_name.resolve(args.source),
        base=args.base,
        tip=args.tip,
        convention=args.convention,
        name=args.name,
    )
    text = yaml_from_table(
        table,
        header=f"DH table extracted by robokin dh-from-urdf from "
        f"{args.source}\nq = the URDF's moving joints on the chain, in order, "
        f"same sign; SI units",
    )
    try:  # never write a table that robokin itself would refuse
        table_from_yaml(text, source=args.output or "<stdout>")
    except TableError as err:
        raise DescriptionError(
            f"the extracted table would not load ({err.where + ': ' if err.where else ''}"
            f"{err.what}); nothing written",
            source=args.source,
        ) from err
    if args.output:
        write_output(args.output, text, inputs=[args.source])
    else:
        sys.stdout.write(text)
    return 0
