"""Joint space vs operational space: workspace, dexterity, redundancy, accuracy.

Notes section 2.10: the reachable and dexterous workspace fixed by geometry and
joint ranges, kinematic redundancy (m < N), manipulability, and accuracy vs
repeatability.
"""

from robokin.analysis.dexterous import DexterousResult, dexterous, planar_3r_dexterous_radii
from robokin.analysis.workspace import WorkspaceResult, workspace

__all__ = [
    "DexterousResult",
    "WorkspaceResult",
    "dexterous",
    "planar_3r_dexterous_radii",
    "workspace",
]
