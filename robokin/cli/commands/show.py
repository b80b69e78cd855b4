"""``robokin show``: a DH table, in SI units (or degrees / millimetres)."""

from __future__ import annotations

from robokin.cli.common import print_json
from robokin.cli.units import Units, add_unit_arguments, units_from_args
from robokin.dh.parse import dict_from_table
from robokin.sources import table_from_source

NAME = "show"
HELP = "print a DH table (SI units; --deg, --mm)"
EXAMPLES = [
    "robokin show stanford",
    "robokin show puma560 --deg --mm",
    "robokin show arm.yaml --json",
]

ANGLE_KEYS = ("alpha", "theta", "beta")
LENGTH_KEYS = ("a", "d")


def add_arguments(parser) -> None:  # noqa: D103
    parser.add_argument("source", help="catalog name or table file")
    parser.add_argument("--json", action="store_true", help="print the table as JSON (YAML schema)")
    add_unit_arguments(parser)


def dict_in_units(table, units: Units) -> dict:
    """The table in the file schema, every row with its beta, values in ``units``.

    The result loads back as the same table (its ``units`` says which).
    """
    data = dict_from_table(table)
    a, m = 1 / units.angle_scale, 1 / units.length_scale
    for link, row in zip(data["links"], table.rows, strict=True):
        link["beta"] = row.beta  # every row: the table shown is the model
        for key in ANGLE_KEYS:
            link[key] *= a
        for key in LENGTH_KEYS:
            link[key] *= m
        if "limits" in link:
            scale = a if row.joint == "revolute" else m
            link["limits"] = [v * scale for v in link["limits"]]
    for frame in ("base", "tool"):
        data[frame] = {
            "xyz": [v * m for v in data[frame]["xyz"]],
            "rpy": [v * a for v in data[frame]["rpy"]],
        }
    data["units"] = {"length": units.length, "angle": units.angle}
    return data


def run(args) -> int:  # noqa: D103
    table = table_from_source(args.source)
    units = units_from_args(args)
    data = dict_in_units(table, units)
    if args.json:
        print_json(data)
        return 0
    print(f"{table.name} ({'standard DH' if table.convention == 'dh' else 'modified DH (ZDH)'})")
    sub = "" if table.convention == "dh" else "_{i-1}"
    a, m = f"[{units.angle}]", f"[{units.length}]"
    labels = [r.label or str(i) for i, r in enumerate(table.rows, 1)]
    w = max(4, *(len(label) for label in labels))
    header = f"{'row':>{w}} {'alpha' + sub + ' ' + a:>14} {'a ' + m:>10} {'d ' + m:>10}"
    header += f" {'theta ' + a:>12}"
    header += f" {'beta' + sub + ' ' + a:>13}"
    print(f"{header}  {'joint':<20} limits")
    for label, r, link in zip(labels, table.rows, data["links"], strict=True):
        limits = "" if r.lower is None else "[{:.4g}, {:.4g}]".format(*link["limits"])
        kind = r.joint + (" (passive)" if r.passive else "")
        if r.parent != labels.index(label):
            kind += f" on {'base' if r.parent == 0 else labels[r.parent - 1]}"
        print(
            f"{label:>{w}} {link['alpha']:>14.6g} {link['a']:>10.6g} {link['d']:>10.6g} "
            f"{link['theta']:>12.6g} {link['beta']:>13.6g}  {kind:<20} {limits}"
        )
    for loop in table.loops:
        first, second = (("base" if k == 0 else labels[k - 1]) for k in loop.frames)
        print(f"loop: origins of frames {first} and {second} coincide")
    for frame in ("base", "tool"):
        if not getattr(table, frame).is_identity:
            pose = data[frame]
            print(f"{frame}: xyz {pose['xyz']} {m} rpy {pose['rpy']} {a}")
    return 0
