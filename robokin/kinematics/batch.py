"""Former home of batch FK (kept so that old imports work): see engines.py and tree.py."""

from robokin.kinematics.engines import AUTO_NUMBA_MIN, CHUNK, numba_available  # noqa: F401
from robokin.kinematics.engines import ENGINE_NAMES as ENGINES  # noqa: F401
from robokin.kinematics.tree import PRISMATIC, REV_X, REV_Y, REV_Z, REVOLUTE, Chain  # noqa: F401
