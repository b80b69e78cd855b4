"""Former home of the closed-chain solver (kept so that old imports work): see loops.py."""

from robokin.kinematics.loops import (  # noqa: F401
    LOOP_TAG,
    PASSIVE_TAG,
    LoopClosure,
    LoopSettings,
    LoopSpec,
    loop_records_from_urdf,
    specs_from_table,
)
