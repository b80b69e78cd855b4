"""``robokin list``: the catalog."""

from __future__ import annotations

from robokin import catalog
from robokin.cli.common import print_json

NAME = "list"
HELP = "list the catalog arms"


EXAMPLES = [
    "robokin list",
    "robokin list --json",
]


def add_arguments(parser) -> None:  # noqa: D103
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def run(args) -> int:  # noqa: D103
    arms = []
    for name in catalog.names():
        table = catalog.load_table(name)
        arms.append(
            {
                "name": name,
                "convention": table.convention,
                "joints": table.nq,
                "rows": table.n_rows,
                "closed_chain": table.is_closed_chain,
                "description": table.description or "",
            }
        )
    if args.json:
        print_json({"arms": arms})
        return 0
    width = max(len(a["name"]) for a in arms)
    for a in arms:
        print(
            f"{a['name']:<{width}}  {a['convention']:<3}  {a['joints']} joints  {a['description']}"
        )
    return 0
