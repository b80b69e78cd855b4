"""``robokin jacobian``: the frame Jacobian (geometric or analytical) at one configuration."""

from __future__ import annotations

import numpy as np

from robokin.cli.commands.fk import add_source_q_frame, already_checked, format_matrix, robot_and_q
from robokin.cli.common import print_json
from robokin.cli.units import Units, revolute_mask, units_from_args
from robokin.kinematics.opspace import ChoiceError

NAME = "jacobian"
HELP = "frame Jacobian, rows [v; omega], or the analytical one (rows [p; Omega])"

EXAMPLES = [
    "robokin jacobian stanford --q 0,0.5,0.4,0,0.3,0",
    "robokin jacobian puma560 --q 0,0,0,0,0.5,0 --reference world --json",
    "robokin jacobian anthropomorphic_6r --q 0,0.5,0.5,0,0.5,0 --analytic zyz",
]
ROWS = ["vx", "vy", "vz", "wx", "wy", "wz"]
ANALYTIC_ROWS = {
    "zyz": ["x", "y", "z", "phi", "theta", "psi"],
    "rpy": ["x", "y", "z", "roll", "pitch", "yaw"],
}


def add_arguments(parser) -> None:  # noqa: D103
    add_source_q_frame(parser)
    parser.add_argument(
        "--reference",
        default=None,
        help="world | local | local_world_aligned (default local_world_aligned)",
    )
    parser.add_argument(
        "--analytic",
        default=None,
        metavar="zyz|rpy",
        help="analytical Jacobian of x = [p; Omega], Omega in ZYZ or URDF rpy angles",
    )


def jacobian_in_units(J, revolute, units: Units):
    """J in the user's units: dx = J dq with x and q in ``--deg``/``--mm`` units.

    Row i scales by 1 / (metres or radians per user unit of x_i), column j by
    the SI per user unit of q_j (rows 0-2 lengths, rows 3-5 angles).
    """
    rows = [1 / units.length_scale] * 3 + [1 / units.angle_scale] * 3
    return J * np.array(rows)[:, None] * units.joint_scale(revolute)[None, :]


def _check_choices(args) -> None:
    """``--reference`` and ``--analytic`` against their choices: ``<source>: --option: ...``."""
    from robokin.kinematics.opspace import check_representation
    from robokin.kinematics.robot import REFERENCES

    if args.reference is not None and args.reference not in REFERENCES:
        raise ChoiceError(
            f"unknown reference {args.reference!r}; valid: {', '.join(REFERENCES)}",
            source=args.source,
            where="--reference",
        )
    if args.analytic is not None:
        try:
            check_representation(args.analytic, source=args.source)
        except ChoiceError as err:
            raise ChoiceError(err.what, source=err.source, where="--analytic") from err


def run(args) -> int:  # noqa: D103
    _check_choices(args)
    robot, q, frame = robot_and_q(args)
    reference = args.reference or "local_world_aligned"
    if args.analytic is not None:
        if reference != "local_world_aligned":
            raise ChoiceError(
                f"--analytic is defined from the local_world_aligned Jacobian; --reference "
                f"{reference} does not apply (leave it out)",
                source=args.source,
                where="--reference",
            )
        with already_checked():
            J = robot.analytic_jacobian(q, frame, args.analytic, strict=False)
        rows = ANALYTIC_ROWS[args.analytic]
        obj = {
            "frame": frame,
            "reference": reference,
            "analytic": args.analytic,
            "rows": rows,
            "J": J,
        }
    else:
        with already_checked():
            J = robot.jacobian(q, frame, reference, strict=False)
        rows = ROWS
        obj = {"frame": frame, "reference": reference, "J": J}
    units = units_from_args(args)
    if not units.is_si:
        obj["J"] = J = jacobian_in_units(J, revolute_mask(robot), units)
        obj["units"] = units.to_dict()
        q = units.q_from_si(q, revolute_mask(robot))
    if args.json:
        print_json(obj)
        return 0
    kind = (
        f"analytical ({args.analytic}), rows [p; Omega]"
        if args.analytic
        else (f"geometric, reference {reference}, rows [v; omega]")
    )
    vec = "  ".join(f"{v:.6f}" for v in q)
    print(f"{robot.name}: Jacobian of frame {frame} at q = [{vec}]")
    a, m = units.angle, units.length
    print(f"{kind}; units {m}/{a} or {m}/{m} (linear), {a}/{a} or {a}/{m} (angular)")
    print(
        format_matrix(
            J,
            rows,
            robot.joint_names,
            width=max(11, *map(len, robot.joint_names)) + 1 if robot.joint_names else 11,
        )
    )
    return 0
