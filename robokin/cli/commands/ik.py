"""``robokin ik``: inverse kinematics of one frame for one target pose."""

from __future__ import annotations

import math

import numpy as np

from robokin.cli.common import (
    add_robot_arguments,
    frame_from_args,
    load_robot,
    print_json,
    q_from_text,
)
from robokin.cli.units import (
    add_unit_arguments,
    revolute_mask,
    units_from_args,
    warn_if_degree_like,
)
from robokin.errors import TargetError

NAME = "ik"
HELP = "inverse kinematics: joint values that put a frame at a target pose"


EXAMPLES = [
    "robokin ik puma560 --xyz 0.4,0.1,0.3 --rpy 3.14159,0,0",
    "robokin ik ur5 --xyz 0.3,0.2,0.4 --rpy 0,1.5708,0 --all --json",
    "robokin ik anthropomorphic_3r --xyz 0.5,0.2,0.3 --task position",
]


def _numbers(text: str, count: int, option: str) -> np.ndarray:
    values = []
    for k, part in enumerate(text.split(","), 1):
        try:
            value = float(part.strip())
        except ValueError as err:
            raise TargetError(
                f"value {k} is not a number: {part.strip()[:40]!r}", where=option
            ) from err
        if not math.isfinite(value):
            raise TargetError(f"value {k} is not finite: {part.strip()!r}", where=option)
        values.append(value)
    if len(values) != count:
        raise TargetError(
            f"expected {count} comma-separated numbers, got {len(values)}", where=option
        )
    return np.array(values)


def target_from_args(args) -> np.ndarray:
    """The (4, 4) target [m] from --T (16 numbers, row-major) or --xyz [--rpy] (URDF rpy).

    With ``--mm`` the translation is read in millimetres, with ``--deg`` rpy in
    degrees; radian rpy values beyond 2 pi get a warning.
    """
    from robokin.dh.transforms import T_from_xyz_rpy

    units = units_from_args(args)
    if args.T is not None:
        if args.xyz is not None or args.rpy is not None:
            raise TargetError("give either --T or --xyz [--rpy], not both", where="--T")
        T = _numbers(args.T, 16, "--T").reshape(4, 4)
        T[:3, 3] *= units.length_scale
        return T
    if args.xyz is None:
        raise TargetError("a target is needed: --T T16 or --xyz X,Y,Z [--rpy R,P,Y]", where="--T")
    rpy = np.zeros(3) if args.rpy is None else _numbers(args.rpy, 3, "--rpy")
    warn_if_degree_like(rpy, "--rpy", units)
    xyz = _numbers(args.xyz, 3, "--xyz") * units.length_scale
    return np.asarray(T_from_xyz_rpy(xyz, rpy * units.angle_scale), dtype=float)


def add_arguments(parser) -> None:  # noqa: D103
    add_robot_arguments(parser)
    parser.add_argument("--T", metavar="T16", help="target 4x4 pose, 16 numbers, row-major (m)")
    parser.add_argument("--xyz", metavar="X,Y,Z", help="target position (m)")
    parser.add_argument(
        "--rpy", metavar="R,P,Y", help="target orientation, URDF roll-pitch-yaw (rad)"
    )
    parser.add_argument("--frame", default=None, help="frame to place (default: tool0)")
    parser.add_argument("--q0", metavar="Q", help="seed, comma-separated SI (default: mid-limits)")
    parser.add_argument(
        "--task",
        default="pose",
        help="pose | position | planar | planar_pose | comma list of x,y,z,wx,wy,wz",
    )
    parser.add_argument(
        "--all",
        action="store_true",
        help="also every closed-form configuration inside the limits, labelled, nearest --q0 first",
    )
    parser.add_argument(
        "--copies",
        action="store_true",
        help="with --all: list every 2 pi copy of an angle inside the limits too",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    add_unit_arguments(parser)


def _in_units(out: dict, robot, units) -> dict:
    """The result dict with q, solutions and errors in the user's units (and ``units``)."""
    if units.is_si:
        return out
    revolute = revolute_mask(robot)
    out = dict(out)
    out["q"] = units.q_from_si(out["q"], revolute).tolist()
    if "solutions" in out:
        out["solutions"] = [units.q_from_si(s, revolute).tolist() for s in out["solutions"]]
    out["position_error"] = out["position_error"] / units.length_scale
    out["orientation_error"] = out["orientation_error"] / units.angle_scale
    return out | {"units": units.to_dict()}


def _solutions(robot, T, frame, task, result, q0, copies):
    """(closed-form solutions, result); a failed numerical result becomes the nearest one.

    Raises:
        NotSupported: No closed form for this robot, frame or task.
    """
    from robokin.ik import ik_all
    from robokin.ik.target import error_norms
    from robokin.kinematics.task import task_error_from_poses, task_mask

    solutions = ik_all(robot, T, frame, task, q0=q0, copies=copies, engine="numpy")
    if result.success or not solutions:
        return solutions, result
    q = min(solutions, key=lambda s: float(np.linalg.norm(s - result.q)))
    pe, oe = error_norms(task_error_from_poses(robot.fk(q, frame), T)[None], task_mask(task))
    result.q, result.success = q, True
    result.position_error, result.orientation_error = float(pe[0]), float(oe[0])
    return solutions, result


def run(args) -> int:  # noqa: D103
    from robokin.kinematics.task import task_rows

    task_rows(args.task, where="--task")  # validate before loading
    T = target_from_args(args)
    q0 = q_from_text(args.q0, "--q0", source=args.source)
    robot = load_robot(args)
    frame = frame_from_args(robot, args)
    if q0 is not None and q0.shape != (robot.nq,):
        raise TargetError(f"expected {robot.nq} joint values, got {q0.size}", where="--q0")
    units = units_from_args(args)
    if q0 is not None:
        warn_if_degree_like(q0, "--q0", units, revolute_mask(robot))
        q0 = units.q_to_si(q0, revolute_mask(robot))
    # one target in a one-shot process: numpy, no numba import or kernel load (~1 s)
    result = robot.ik(T, frame, q0, args.task, engine="numpy")
    out = None
    if args.copies and not args.all:
        raise TargetError("--copies lists closed-form solutions: give --all", where="--copies")
    if args.all:
        solutions, result = _solutions(robot, T, frame, args.task, result, q0, args.copies)
        out = result.to_dict()
        out["solutions"] = [s.tolist() for s in solutions]
        out["labels"] = list(solutions.labels)
    out = _in_units(result.to_dict() if out is None else out, robot, units)
    if args.json:
        print_json(out)
        return 0 if result.success else 1
    state = "solved" if result.success else "NOT solved"
    print(f"{robot.name}: {frame} at the target ({args.task}): {state}")
    print(f"q = [{', '.join(f'{v:.9g}' for v in out['q'])}]")
    print(
        f"position error {out['position_error']:.3g} {units.length}, orientation error "
        f"{out['orientation_error']:.3g} {units.angle}, {result.iterations} iterations"
    )
    if args.all:
        kind = "solution(s), every 2 pi copy" if args.copies else "configuration(s)"
        print(f"{len(out['solutions'])} closed-form {kind} inside the limits:")
        width = max((len(k) for k in out["labels"] if k), default=0)
        for s, k in zip(out["solutions"], out["labels"], strict=True):
            tag = f"{k or '':<{width}}  " if width else ""
            print(f"  {tag}[" + ", ".join(f"{v:.9g}" for v in s) + "]")
    return 0 if result.success else 1
