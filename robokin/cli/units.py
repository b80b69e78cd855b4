"""``--deg`` and ``--mm``: the units a command reads and prints (default SI: rad, m).

``--deg`` makes every angle a command reads or prints degrees (revolute joint
values in ``--q``/``--q0``, ``--rpy``, joint limits, table angles, printed
angles, and the JSON's angles); ``--mm`` does the same for lengths
(prismatic joint values, ``--xyz``, the translation of ``--T``, table
lengths, printed positions). A JSON object printed with either option carries
``"units": {"length": ..., "angle": ...}``. Without them everything is SI, as
the contract says.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass

import numpy as np

DEGREE_LIKE = 2 * math.pi  # |angle| beyond this [rad] is probably degrees
MAX_DEGREE_LIKE = 3600.0  # ... up to ten turns in degrees; beyond that it is no angle at all


@dataclass(frozen=True)
class Units:
    """The user's units: degrees and/or millimetres instead of SI."""

    deg: bool = False
    mm: bool = False

    @property
    def angle(self) -> str:
        """Name of the angle unit (``deg`` or ``rad``)."""
        return "deg" if self.deg else "rad"

    @property
    def length(self) -> str:
        """Name of the length unit (``mm`` or ``m``)."""
        return "mm" if self.mm else "m"

    @property
    def is_si(self) -> bool:
        """Whether both are SI."""
        return not (self.deg or self.mm)

    @property
    def angle_scale(self) -> float:
        """Radians per user angle unit."""
        return math.pi / 180 if self.deg else 1.0

    @property
    def length_scale(self) -> float:
        """Metres per user length unit."""
        return 1e-3 if self.mm else 1.0

    def joint_scale(self, revolute) -> np.ndarray:
        """SI per user unit of each joint value (revolute: angle, prismatic: length)."""
        revolute = np.asarray(revolute, dtype=bool)
        return np.where(revolute, self.angle_scale, self.length_scale)

    def q_to_si(self, q, revolute) -> np.ndarray:
        """Joint values in user units to SI."""
        return np.asarray(q, dtype=float) * self.joint_scale(revolute)

    def q_from_si(self, q, revolute) -> np.ndarray:
        """Joint values in SI to user units."""
        return np.asarray(q, dtype=float) / self.joint_scale(revolute)

    def to_dict(self) -> dict[str, str]:
        """``{"length": ..., "angle": ...}`` as in a table's ``units:``."""
        return {"length": self.length, "angle": self.angle}


def add_unit_arguments(parser) -> None:
    """Add ``--deg`` and ``--mm`` to a command's parser."""
    parser.add_argument(
        "--deg",
        action="store_true",
        help="angles in degrees, read and printed (revolute q, rpy, limits); default rad",
    )
    parser.add_argument(
        "--mm",
        action="store_true",
        help="lengths in millimetres, read and printed (prismatic q, xyz, T); default m",
    )


def add_length_argument(parser) -> None:
    """Add ``--mm`` alone (a command whose values are lengths, areas and volumes, no angles)."""
    parser.add_argument(
        "--mm",
        action="store_true",
        help="lengths in millimetres, read and printed (areas mm^2, volumes mm^3); default m",
    )


def scaled(obj: dict, units: Units, powers: dict[str, int]) -> dict:
    """A copy of the JSON-ready ``obj`` with SI values in the user's length unit.

    Args:
        obj: Nested dicts of numbers and lists.
        units: The user's units.
        powers: ``{"key": p}`` or ``{"outer.inner": p}``: the value is in m^p
            (1 a length, 2 an area, 3 a volume; a list: every entry); a key
            that is absent or None is left alone.
    """
    out = dict(obj)
    inner: dict[str, dict[str, int]] = {}
    for key, p in powers.items():
        head, dot, rest = key.partition(".")
        if dot:
            inner.setdefault(head, {})[rest] = p
        elif out.get(key) is not None:
            out[key] = (np.asarray(out[key], dtype=float) / units.length_scale**p).tolist()
    for head, sub in inner.items():
        if isinstance(out.get(head), dict):
            out[head] = scaled(out[head], units, sub)
    return out


def units_from_args(args) -> Units:
    """The Units of parsed arguments (SI when the command has no unit options)."""
    return Units(deg=getattr(args, "deg", False), mm=getattr(args, "mm", False))


def revolute_mask(robot) -> np.ndarray:
    """Whether each entry of q drives a revolute joint (else prismatic)."""
    kinds = [robot.model.joints[j].shortname() for j in robot.joints.ids]
    return np.array([not k.startswith("JointModelP") for k in kinds], dtype=bool)


def warn_if_degree_like(values, option: str, units: Units, revolute=None) -> None:
    """Warn on stderr when radian values look like degrees (2 pi < |value| <= 3600).

    Args:
        values: The values as given (user units).
        option: The option they came from, named in the warning.
        units: The user's units (nothing to warn about with ``--deg``).
        revolute: Which values are angles (default: all).
    """
    if units.deg:
        return
    values = np.asarray(values, dtype=float)
    mask = np.ones(values.shape, bool) if revolute is None else np.asarray(revolute, bool)
    size = np.abs(values)
    big = np.flatnonzero(mask & (size > DEGREE_LIKE) & (size <= MAX_DEGREE_LIKE))
    if big.size:
        k = big[0]
        print(
            f"robokin: warning: {option}: value {k + 1} ({values[k]:g}) is more than 2 pi "
            "rad and looks like degrees: add --deg if it is",
            file=sys.stderr,
        )
