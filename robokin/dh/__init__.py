"""DH tables: the model, the file format, and their transforms."""

from robokin.dh.parse import (
    dict_from_table,
    table_from_dict,
    table_from_file,
    table_from_yaml,
    yaml_from_table,
)
from robokin.dh.table import DHRow, DHTable, Loop, Pose
from robokin.dh.transforms import T_from_xyz_rpy, dh_matrix, frames_from_table, rpy_from_R

__all__ = [
    "DHRow",
    "DHTable",
    "Loop",
    "Pose",
    "T_from_xyz_rpy",
    "dh_matrix",
    "dict_from_table",
    "frames_from_table",
    "rpy_from_R",
    "table_from_dict",
    "table_from_file",
    "table_from_yaml",
    "yaml_from_table",
]
