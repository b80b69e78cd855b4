"""The URDF naming contract (contract section 2), in one place: written and read through it.

- ``base_link``: the root link; ``base_joint`` fixes ``link_0`` to it.
- ``link_i``: DH frame i (i = 0 .. N); ``tool0``: link_N composed with the
  table's ``tool`` (through ``tool_joint``).
- ``joint_i``: row i's joint (a fixed row gives a fixed joint).
- ``body_i`` and ``dh_i``: a standard-DH moving row i is split into
  ``joint_i`` (parent link -> ``body_i``, the joint motion) and the fixed
  ``dh_i`` (``body_i`` -> ``link_i``, Tx(a) Rx(alpha)).
- Closed chains: ``<robokin_loop frame_a="link_a" frame_b="link_b"/>`` and
  ``<robokin_passive joint="joint_i"/>`` children of ``<robot>`` record the
  loops and the passive joints (URDF parsers ignore unknown elements).
"""

from __future__ import annotations

import re

BASE_LINK = "base_link"
BASE_JOINT = "base_joint"
TOOL = "tool0"
TOOL_JOINT = "tool_joint"
LOOP_TAG = "robokin_loop"
PASSIVE_TAG = "robokin_passive"

_JOINT = re.compile(r"joint_(\d+)")
_LINK = re.compile(r"link_(\d+)")


def link(i: int) -> str:
    """Name of the link of DH frame ``i`` (``link_i``)."""
    return f"link_{int(i)}"


def joint(i: int) -> str:
    """Name of row ``i``'s joint (``joint_i``)."""
    return f"joint_{int(i)}"


def body(i: int) -> str:
    """Name of the moving body of a standard-DH row ``i`` (``body_i``)."""
    return f"body_{int(i)}"


def dh_joint(i: int) -> str:
    """Name of the fixed joint ``dh_i`` (``body_i`` -> ``link_i``) of a standard-DH row."""
    return f"dh_{int(i)}"


def row_of_joint(name: str) -> int | None:
    """Row number of a joint named ``joint_<row>``, else None."""
    match = _JOINT.fullmatch(name)
    return int(match.group(1)) if match else None


def row_of_link(name: str) -> int | None:
    """Frame number of a link named ``link_<i>``, else None."""
    match = _LINK.fullmatch(name)
    return int(match.group(1)) if match else None


__all__ = [
    "BASE_JOINT",
    "BASE_LINK",
    "LOOP_TAG",
    "PASSIVE_TAG",
    "TOOL",
    "TOOL_JOINT",
    "body",
    "dh_joint",
    "joint",
    "link",
    "row_of_joint",
    "row_of_link",
]
