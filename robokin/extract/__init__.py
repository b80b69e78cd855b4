"""DH tables extracted from URDF serial chains (``robokin dh-from-urdf``).

>>> from robokin.extract import table_from_urdf
>>> table = table_from_urdf("ur5_robot.urdf", base="base_link", tip="tool0")  # doctest: +SKIP
"""

from robokin.extract.extract import table_from_urdf, table_from_urdf_text
from robokin.extract.urdf_chain import UrdfJoint, UrdfTree, tree_from_urdf_file, tree_from_urdf_text

__all__ = [
    "UrdfJoint",
    "UrdfTree",
    "table_from_urdf",
    "table_from_urdf_text",
    "tree_from_urdf_file",
    "tree_from_urdf_text",
]
