"""Descriptions: xacro models and URDF generated from DH tables."""

from robokin.description.urdf import (
    urdf_from_table,
    urdf_from_xacro_file,
    urdf_from_xacro_text,
    write_atomic,
)
from robokin.description.xacro_model import MACROS_FILE, xacro_from_table

__all__ = [
    "MACROS_FILE",
    "urdf_from_table",
    "urdf_from_xacro_file",
    "urdf_from_xacro_text",
    "write_atomic",
    "xacro_from_table",
]
