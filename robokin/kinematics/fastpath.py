"""The per-call fast paths of ``Robot.fk`` and ``Robot.jacobian``, written out once per robot.

A Pinocchio FK call costs well under a microsecond; a numpy limit test costs
more than that, and a Python loop over the joints about as much. So when a
robot is built, its fast paths are written out as small functions with the
limits as float literals: ``q.tolist()``, one chained comparison per joint,
then the raw Pinocchio calls. A vector of another length fails the
unpacking, NaN every comparison, a nested list the comparison (TypeError),
anything that is not an array ``tolist``: each falls through to the full
path (``Robot.fk`` / ``Robot.jacobian`` of the class), which validates and
reports. Only robots whose q-map is the identity get them (the others expand
q on every call anyway). Nothing is evaluated but float literals and names.
"""

from __future__ import annotations

from collections.abc import Callable

import pinocchio as pin


def inside_test(lower: list[float], upper: list[float]) -> tuple[str, str]:
    """(unpacking target, test expression) of the limit test for len(lower) joints."""
    n = len(lower)
    names = ", ".join(f"v{k}" for k in range(n)) + ","
    test = " and ".join(f"{float(lower[k])!r} <= v{k} <= {float(upper[k])!r}" for k in range(n))
    return f"({names})", test or "True"


def _build(code: str, name: str, env: dict) -> Callable:
    namespace: dict = {}
    exec(compile(code, f"<robokin {name}>", "exec"), env, namespace)  # noqa: S102 (literals only)
    return namespace[name]


def _entry(code: str, name: str, robot, full: Callable, env: dict) -> Callable:
    """Build an entry point of ``robot`` whose full path is ``full``."""
    env = {
        **env,
        "_fid_of": robot._fid_of,
        "_default": robot._fid_of[None],
        "_model": robot.model,
        "_data": robot.data,
        "_full": full,
        "Exception": Exception,
    }
    function = _build(code, name, env)
    function.__doc__ = full.__doc__
    return function


def inside_function(lower: list[float], upper: list[float]) -> Callable:
    """A test q -> bool: q is a float vector of len(lower) values in [lower, upper] (may raise)."""
    if not lower:
        return lambda q: q.tolist() == []
    target, test = inside_test(lower, upper)
    code = f"def inside(q):\n    {target} = q.tolist()\n    return {test}\n"
    return _build(code, "inside", {"__builtins__": {}})


def fk_function(robot, full: Callable) -> Callable | None:
    """``robot.fk``'s fast path (falls back to ``full(q, frame, strict)``), or None."""
    if not robot.qmap.identity or robot.nq == 0:
        return None
    target, test = inside_test(robot.joints.fast_lower.tolist(), robot.joints.fast_upper.tolist())
    code = f"""def fk(q, frame=None, strict=None):
    try:
        {target} = q.tolist()
        if {test} and strict is None:
            fid = _default if frame is None else _fid_of[frame]
            _forward(_model, _data, q)
            return _placement(_model, _data, fid).homogeneous
    except Exception:
        pass
    return _full(q, frame, strict)
"""
    env = {"_forward": pin.forwardKinematics, "_placement": pin.updateFramePlacement}
    return _entry(code, "fk", robot, full, env)


def jacobian_function(robot, full: Callable, references: dict) -> Callable | None:
    """``robot.jacobian``'s fast path (falls back to ``full``), or None."""
    if not robot.qmap.identity or robot.nq == 0:
        return None
    target, test = inside_test(robot.joints.fast_lower.tolist(), robot.joints.fast_upper.tolist())
    result = "J.reshape(6, 1)" if robot.model.nv == 1 else "J"  # Pinocchio gives (6,) for nv = 1
    code = f"""def jacobian(q, frame=None, reference="local_world_aligned", strict=None):
    try:
        {target} = q.tolist()
        if {test} and strict is None:
            fid = _default if frame is None else _fid_of[frame]
            ref = _lwa if reference == "local_world_aligned" else _references[reference]
            J = _jacobian(_model, _data, q, fid, ref)
            return {result}
    except Exception:
        pass
    return _full(q, frame, reference, strict)
"""
    env = {
        "_jacobian": pin.computeFrameJacobian,
        "_references": references,
        "_lwa": references["local_world_aligned"],
    }
    return _entry(code, "jacobian", robot, full, env)


__all__ = ["fk_function", "inside_function", "inside_test", "jacobian_function"]
