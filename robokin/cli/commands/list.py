"""``robokin list``: the catalog."""

from __future__ import annotations

from pathlib import Path

from robokin import catalog
from robokin.cli.common import print_json

NAME = "list"
HELP = "list the catalog arms (--all: also the robots of example-robot-data, by name)"


EXAMPLES = [
    "robokin list",
    "robokin list --json",
    "robokin list --all",
]


def add_arguments(parser) -> None:  # noqa: D103
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument(
        "--all",
        action="store_true",
        help="also every URDF of example-robot-data, with its file (catalog names win on a clash)",
    )


def example_robots() -> list[dict]:
    """The example-robot-data names with their source file (no URDF is parsed)."""
    from robokin import robots_by_name

    return [
        {"name": name, "source": str(robots_by_name.urdf_of(name))}
        for name in robots_by_name.names()
    ]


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
                "source": "catalog",
            }
        )
    others = example_robots() if args.all else []
    if args.json:
        print_json({"arms": arms, "example_robots": others} if args.all else {"arms": arms})
        return 0
    width = max(len(a["name"]) for a in arms + others)
    for a in arms:
        print(
            f"{a['name']:<{width}}  {a['convention']:<3}  {a['joints']} joints  {a['description']}"
        )
    if others:
        from robokin.extract.example_robots import robots_dir

        root = robots_dir()
        print(f"\nexample-robot-data, {len(others)} URDFs in {root} (robokin fk NAME ...):")
        for a in others:
            print(f"{a['name']:<{width}}  {Path(a['source']).relative_to(root)}")
    return 0
