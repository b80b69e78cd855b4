"""``robokin show``: a DH table, in SI units."""

from __future__ import annotations

from robokin.cli.common import print_json
from robokin.dh.parse import dict_from_table
from robokin.sources import table_from_source

NAME = "show"
HELP = "print a DH table (SI units)"


EXAMPLES = [
    "robokin show stanford",
    "robokin show arm.yaml --json",
]


def add_arguments(parser) -> None:  # noqa: D103
    parser.add_argument("source", help="catalog name or table file")
    parser.add_argument("--json", action="store_true", help="print the table as JSON (YAML schema)")


def run(args) -> int:  # noqa: D103
    table = table_from_source(args.source)
    if args.json:
        data = dict_from_table(table)
        for link, row in zip(data["links"], table.rows, strict=True):
            link["beta"] = row.beta  # every row: the table shown is the model
        print_json(data)
        return 0
    print(f"{table.name} ({'standard DH' if table.convention == 'dh' else 'modified DH (ZDH)'})")
    a_name = "alpha" if table.convention == "dh" else "alpha_{i-1}"
    b_name = "beta [rad]" if table.convention == "dh" else "beta_{i-1}"
    labels = [r.label or str(i) for i, r in enumerate(table.rows, 1)]
    w = max(4, *(len(label) for label in labels))
    header = f"{'row':>{w}} {a_name:>12} {'a [m]':>10} {'d [m]':>10} {'theta [rad]':>12}"
    header += f" {b_name:>11}"
    print(f"{header}  {'joint':<20} limits")
    for label, r in zip(labels, table.rows, strict=True):
        limits = "" if r.lower is None else f"[{r.lower:.4g}, {r.upper:.4g}]"
        kind = r.joint + (" (passive)" if r.passive else "")
        if r.parent != labels.index(label):
            kind += f" on {'base' if r.parent == 0 else labels[r.parent - 1]}"
        print(
            f"{label:>{w}} {r.alpha:>12.6g} {r.a:>10.6g} {r.d:>10.6g} {r.theta:>12.6g} "
            f"{r.beta:>11.6g}  "
            f"{kind:<20} {limits}"
        )
    for loop in table.loops:
        a, b = (("base" if k == 0 else labels[k - 1]) for k in loop.frames)
        print(f"loop: origins of frames {a} and {b} coincide")
    if not table.base.is_identity:
        print(f"base: xyz {list(table.base.xyz)} rpy {list(table.base.rpy)}")
    if not table.tool.is_identity:
        print(f"tool: xyz {list(table.tool.xyz)} rpy {list(table.tool.rpy)}")
    return 0
