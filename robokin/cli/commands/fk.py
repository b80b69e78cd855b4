"""``robokin fk``: forward kinematics of one frame at one configuration."""

from __future__ import annotations

import sys
import warnings
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from robokin.cli.common import (
    add_robot_arguments,
    frame_from_args,
    load_robot,
    print_json,
    q_from_text,
)
from robokin.cli.units import (
    Units,
    add_unit_arguments,
    revolute_mask,
    units_from_args,
    warn_if_degree_like,
)
from robokin.errors import JointError
from robokin.kinematics import JointLimitWarning
from robokin.kinematics.opspace import SINGULAR_TOL, angles_from_R
from robokin.robot import Robot

NAME = "fk"
HELP = "forward kinematics: pose of a frame (4x4, position, rpy and ZYZ angles)"


EXAMPLES = [
    "robokin fk stanford --q -0.5,0.2,0.5,0.3,-0.4,1",
    "robokin fk puma560 --q 0,0,0,0,0,0 --frame link_3 --json",
    "robokin fk robot.urdf --q 0.1,0.2 --strict",
]


def add_source_q_frame(parser) -> None:
    """Arguments shared by fk and jacobian: SOURCE, --q, --frame, --strict, --json."""
    add_robot_arguments(parser)
    parser.add_argument(
        "--q",
        required=True,
        metavar="Q",
        help="comma-separated joint values, SI (rad, m; --deg, --mm), e.g. --q -0.5,1.2",
    )
    parser.add_argument(
        "--frame",
        default=None,
        help="frame name (default: the robot's default frame, tool0 for robokin's models)",
    )
    parser.add_argument(
        "--strict", action="store_true", help="joint values outside the limits are an error"
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    add_unit_arguments(parser)


def user_q_to_si(robot: Robot, q: np.ndarray, units: Units, option: str = "--q") -> np.ndarray:
    """Joint values as given (``--deg``, ``--mm``) to SI; warns when radians look like degrees."""
    if q.shape != (robot.nq,):
        return q  # robot.check_q names the length error
    revolute = revolute_mask(robot)
    warn_if_degree_like(q, option, units, revolute)
    return units.q_to_si(q, revolute)


def robot_and_q(args, robot: Robot | None = None) -> tuple[Robot, np.ndarray, str]:
    """Load the robot (unless given), parse and check --q, resolve --frame.

    An out-of-limit value is an error with ``--strict``, else one warning line
    on stderr.
    """
    robot = load_robot(args) if robot is None else robot
    q = user_q_to_si(robot, q_from_text(args.q, source=args.source), units_from_args(args))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", JointLimitWarning)
        try:
            q = robot.check_q(q, strict=args.strict)
        except JointError as err:  # name the option: <source>: --q: <what>
            if err.where is not None:
                raise
            raise JointError(err.what, source=err.source, where="--q") from err
    for w in caught:
        print(f"robokin: warning: {w.message}", file=sys.stderr)
    return robot, q, frame_from_args(robot, args)


@contextmanager
def already_checked():
    """Silence JointLimitWarning for a q that robot_and_q already reported."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", JointLimitWarning)
        yield


def format_matrix(M: np.ndarray, row_labels=None, col_labels=None, width: int = 11) -> str:
    """A matrix as aligned text, optional row and column labels."""
    lines = []
    lw = max((len(s) for s in row_labels), default=0) if row_labels else 0
    if col_labels:
        lines.append(" " * (lw + 2) + "".join(f"{c:>{width}}" for c in col_labels))
    for i, row in enumerate(np.atleast_2d(M)):
        label = f"{row_labels[i]:<{lw}}  " if row_labels else "  "
        lines.append(label + "".join(f" {v:>{width - 1}.6f}" for v in row))  # always apart
    return "\n".join(lines)


def add_arguments(parser) -> None:  # noqa: D103
    add_source_q_frame(parser)
    parser.add_argument(
        "--calibration",
        metavar="R.json",
        help="apply a URDF-chain calibration (the report of robokin calibrate --report; "
        "SOURCE is the URDF it calibrated): corrected joint origins and zeros, and the "
        "joints' gravity deflection at q",
    )


def calibrated_robot_and_q(args) -> tuple[Robot, np.ndarray, str, dict]:
    """:func:`robot_and_q` with ``--calibration``: the calibrated robot and deflected q.

    Returns:
        (robot with the calibrated joint origins, joint values where the joints
        stand (q + compliance * gravity torque, SI), frame, details for the output).
    """
    from robokin import robots_by_name
    from robokin.calibration.chain_use import CalibratedChain
    from robokin.errors import RobokinError
    from robokin.sources import is_urdf

    source = robots_by_name.resolve(args.source)  # an example-robot-data name -> its URDF
    if not is_urdf(source):
        raise RobokinError(
            "a calibration report applies to the URDF it calibrated; give that URDF as SOURCE",
            source="--calibration",
        )
    cal = CalibratedChain.from_report(args.calibration, Path(source))
    args.base = args.base or cal.model.base
    args.tip = args.tip or cal.model.tip
    robot = Robot(cal.urdf_text(), source=args.source, base=args.base, tip=args.tip)
    robot, q, frame = robot_and_q(args, robot)
    names = list(robot.joint_names)
    missing = [n for n in cal.joint_names if n not in names]
    if missing:
        raise RobokinError(
            f"q of {args.base} -> {args.tip} lacks the calibrated joints {', '.join(missing)}",
            source="--calibration",
        )
    idx = [names.index(n) for n in cal.joint_names]
    bend = np.zeros_like(q)
    bend[idx] = cal.deflection(q[idx])[0]
    return robot, q + bend, frame, {"report": args.calibration, "deflection": bend}


def run(args) -> int:  # noqa: D103
    extra = None
    if args.calibration:
        robot, q_stand, frame, extra = calibrated_robot_and_q(args)
        q = q_stand - extra["deflection"]
    else:
        robot, q, frame = robot_and_q(args)
        q_stand = q
    with already_checked():
        T = robot.fk(q_stand, frame, strict=False)
    R = T[:3, :3]
    units = units_from_args(args)
    T = T.copy()
    T[:3, 3] /= units.length_scale
    p = T[:3, 3]
    x = {
        "p": p,
        "rpy": angles_from_R(R, "rpy") / units.angle_scale,
        "zyz": angles_from_R(R, "zyz") / units.angle_scale,
    }
    q = units.q_from_si(q, revolute_mask(robot))
    if extra is not None:
        bend = units.q_from_si(extra["deflection"], revolute_mask(robot))
        extra = {"report": extra["report"], "deflection": bend, "joint_values": q + bend}
    if args.json:
        obj = {"frame": frame, "q": q, "T": T, "x": x}
        obj = obj if extra is None else obj | {"calibration": extra}
        print_json(obj if units.is_si else obj | {"units": units.to_dict()})
        return 0
    vec = "  ".join(f"{v:.6f}" for v in q)
    print(f"{robot.name}: frame {frame} in base_link at q = [{vec}]")
    if extra is not None:
        bend = "  ".join(f"{v:.6f}" for v in extra["deflection"])
        print(f"calibrated by {extra['report']}; gravity deflection of the joints: [{bend}]")
    print("T =")
    print(format_matrix(T))
    print(f"p    {'[' + units.length + ']':<6} {format_matrix(p).strip()}")
    rpy_note = (
        "  (singular: pitch = +-pi/2, yaw set to 0)"
        if np.hypot(R[0, 0], R[1, 0]) < (SINGULAR_TOL)
        else ""
    )
    zyz_note = (
        "  (singular: theta = 0 or pi, phi set to 0)"
        if np.hypot(R[0, 2], R[1, 2]) < (SINGULAR_TOL)
        else ""
    )
    a = f"[{units.angle}]"
    print(f"rpy  {a:<6} {format_matrix(x['rpy']).strip()}   (roll, pitch, yaw){rpy_note}")
    print(f"zyz  {a:<6} {format_matrix(x['zyz']).strip()}   (phi, theta, psi){zyz_note}")
    return 0
