"""Exceptions raised by robokin.

Every error robokin raises on purpose derives from :class:`RobokinError`, so a
caller can catch one type; the subclasses say what went wrong in a way a caller
can act on. Messages name the bad value and, where there is a finite set, the
valid choices.
"""

from __future__ import annotations


class RobokinError(Exception):
    """Base class of every robokin error.

    Attributes:
        source: The file or catalog name the error is about, if any.
        where: The place inside the source (row, key, line), if any.
        what: The problem, in one line.

    """

    def __init__(self, what: str, *, source: str | None = None, where: str | None = None):
        self.what = what
        self.source = source
        self.where = where
        super().__init__(self.one_line())

    def one_line(self) -> str:
        """Return ``<source>: <where>: <what>`` with the parts that are known."""
        parts = [p for p in (self.source, self.where) if p]
        return ": ".join([*parts, self.what])


class TableError(RobokinError):
    """A DH table (file or data) is malformed or inconsistent."""


class DescriptionError(RobokinError):
    """A URDF or xacro description could not be generated, read or processed."""


class FrameNotFound(RobokinError):
    """A frame name does not exist in the model."""


class JointError(RobokinError):
    """A joint vector has the wrong length, a NaN, or a value out of limits.

    Attributes:
        joints: Names of the offending joints (empty when the whole vector is
            wrong, e.g. its length).
        values: Their values [rad or m], in the order of ``joints``.
        lower: Their lower limits [rad or m] (empty if not a limit problem).
        upper: Their upper limits [rad or m] (empty if not a limit problem).

    """

    def __init__(
        self,
        what: str,
        *,
        source: str | None = None,
        where: str | None = None,
        joints=(),
        values=(),
        lower=(),
        upper=(),
    ):
        self.joints = tuple(joints)
        self.values = tuple(float(v) for v in values)
        self.lower = tuple(float(v) for v in lower)
        self.upper = tuple(float(v) for v in upper)
        super().__init__(what, source=source, where=where)


class ChoiceError(RobokinError):
    """An option has a value outside its finite set of choices.

    Attributes:
        choice: The value given (None when not recorded).
        choices: The valid values (empty when not recorded).

    """

    def __init__(self, what: str, *, source=None, where=None, choice=None, choices=()):
        self.choice = choice
        self.choices = tuple(choices)
        super().__init__(what, source=source, where=where)


class ReferenceNotFound(ChoiceError):
    """Unknown Jacobian reference frame (valid: world, local, local_world_aligned)."""


class RepresentationNotFound(ChoiceError):
    """Unknown orientation representation (valid: zyz, rpy)."""


class ConvergenceError(RobokinError):
    """An iterative solver (loop closure, calibration, IK) did not converge."""


class SingularityError(RobokinError):
    """A representation or kinematic singularity makes the result undefined."""


class MeasurementError(RobokinError):
    """A measurement file for calibration is malformed."""


class OptionalDependencyError(RobokinError, ImportError):
    """An optional dependency (viewer, plots, ...) is not installed."""

    def __init__(self, package: str, extra: str, purpose: str):
        super().__init__(
            f"{purpose} needs the optional package '{package}'; "
            f"install it with: pip install 'robokin[{extra}]'"
        )


# every error class lives here (the modules that raise them re-export them)


class SamplingError(RobokinError):
    """Bad sampling request (unknown method, no samples, infinite joint range)."""


class TaskError(RobokinError):
    """An unknown task or task coordinate."""


class PortInUse(RobokinError):
    """The port asked for with ``--port`` is taken."""


class ExpressionError(RobokinError, ValueError):
    """The text is not an allowed numeric expression (also a ValueError, as before)."""


class EngineNotFound(ChoiceError):
    """Unknown batch engine (the message lists the valid ones)."""


# inverse kinematics


class TargetError(RobokinError):
    """An IK target pose or seed is malformed (shape, NaN/inf, not a rotation)."""


class Unsolvable(RobokinError):
    """A closed-form method does not fit the geometry (a detection answer, caught inside)."""


class NotSupported(RobokinError):
    """The request has no answer of the asked kind (e.g. ``ik_all`` without a closed form)."""


# hostile input


class OutputError(RobokinError):
    """An output file cannot be written (it is an input, not a regular file, no folder)."""


# issues 14 and 15: executors, reachability, the browser


class BrowserError(RobokinError):
    """Chromium did not start, or a script in the page threw."""


class TeachNotSupported(RobokinError):
    """The arm has a joint the teach panel cannot drive (only 1-DoF joints are)."""


class ParallelError(RobokinError):
    """Bad executor request (worker count, scheduler address, engine name)."""


class ReachabilityError(RobokinError):
    """Bad reachability request or map file (voxel size, orientation count, plane)."""


class IKUnavailable(RobokinError):
    """No inverse-kinematics solver can answer this query for this robot."""


# exports (MJCF, ROS 2 package)


class ExportError(RobokinError):
    """An export cannot be made as asked (invalid package name, a robot the format cannot hold)."""


class Terminated(KeyboardInterrupt):
    """A termination signal (SIGTERM) received by the command line, raised where Python runs.

    A KeyboardInterrupt, so every cleanup that Ctrl-C runs (outputs rolled back,
    worker processes stopped, the viewer closed) runs for ``kill PID`` too.

    Attributes:
        signum: The signal number.
    """

    def __init__(self, signum: int):
        super().__init__(f"signal {signum}")
        self.signum = signum


class RobokinWarning(UserWarning):
    """A warning about an input robokin still accepts (the command line prints it as one line)."""
