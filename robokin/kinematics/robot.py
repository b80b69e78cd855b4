"""The :class:`Robot`: a Pinocchio model and data behind the contract's API.

Minimal first version (core issue): loading, ``fk``, ``fk_batch`` (a loop) and
``jacobian``. The kinematics issue extends it (operational space, checks,
fast batch FK).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin

from robokin.description.urdf import urdf_from_table
from robokin.dh.table import DHTable
from robokin.errors import DescriptionError, FrameNotFound, JointError
from robokin.sources import is_urdf, table_from_source

REFERENCES = {
    "world": pin.ReferenceFrame.WORLD,
    "local": pin.ReferenceFrame.LOCAL,
    "local_world_aligned": pin.ReferenceFrame.LOCAL_WORLD_ALIGNED,
}


class Robot:
    """A kinematic model: Pinocchio model + data, and the DH table if known.

    Attributes:
        model: The ``pinocchio.Model``.
        data: Its ``pinocchio.Data``.
        table: The DH table it was built from, or None for a foreign URDF.
        urdf: The URDF text.
        name: The robot name.
    """

    def __init__(self, urdf: str, table: DHTable | None = None, source: str | None = None):
        self.urdf = urdf
        self.table = table
        self.source = source
        try:
            self.model = pin.buildModelFromXML(urdf)
        except Exception as err:  # Pinocchio raises RuntimeError/ValueError on bad URDF
            raise DescriptionError(f"Pinocchio cannot read the URDF: {err}", source=source) from err
        self.data = self.model.createData()
        self.name = table.name if table is not None else self.model.name

    @classmethod
    def from_table(cls, table: DHTable) -> Robot:
        """Build from a DH table (via its xacro model and URDF)."""
        return cls(urdf_from_table(table), table=table, source=table.source or table.name)

    @classmethod
    def from_urdf(cls, path: str | Path) -> Robot:
        """Build from any URDF file."""
        path = Path(path)
        try:
            text = path.read_text(encoding="utf-8")
        except FileNotFoundError as err:
            raise DescriptionError("no such file", source=str(path)) from err
        except (OSError, UnicodeDecodeError) as err:
            raise DescriptionError(f"cannot read the file: {err}", source=str(path)) from err
        return cls(text, source=str(path))

    @classmethod
    def load(cls, source) -> Robot:
        """Build from a catalog name, a table file or a URDF file."""
        if isinstance(source, DHTable):
            return cls.from_table(source)
        if is_urdf(source):
            return cls.from_urdf(source)
        return cls.from_table(table_from_source(source))

    @property
    def nq(self) -> int:
        """Number of joint coordinates."""
        return self.model.nq

    @property
    def lower(self) -> np.ndarray:
        """Lower joint limits (nq,) [rad or m]."""
        return np.array(self.model.lowerPositionLimit)

    @property
    def upper(self) -> np.ndarray:
        """Upper joint limits (nq,) [rad or m]."""
        return np.array(self.model.upperPositionLimit)

    @property
    def frame_names(self) -> list[str]:
        """Names of every frame of the model."""
        return [f.name for f in self.model.frames]

    def frame_id(self, frame: str) -> int:
        """Pinocchio id of a frame; raises FrameNotFound listing the valid ones."""
        if not self.model.existFrame(frame):
            names = [f.name for f in self.model.frames if f.name != "universe"]
            raise FrameNotFound(f"no frame {frame!r}; valid: {', '.join(names)}",
                                source=self.source)
        return self.model.getFrameId(frame)

    def check_q(self, q) -> np.ndarray:
        """Validate a joint vector (length, finite) and return it as floats."""
        q = np.asarray(q, dtype=float).reshape(-1)
        if q.shape != (self.nq,):
            raise JointError(f"expected {self.nq} joint values, got {q.size}", source=self.source)
        if not np.all(np.isfinite(q)):
            raise JointError(f"joint values must be finite, got {q.tolist()}", source=self.source)
        return q

    def fk(self, q, frame: str = "tool0") -> np.ndarray:
        """(4, 4) pose of ``frame`` in the world (``base_link``) at ``q``."""
        fid = self.frame_id(frame)
        q = self.check_q(q)
        pin.forwardKinematics(self.model, self.data, q)
        return pin.updateFramePlacement(self.model, self.data, fid).homogeneous

    def fk_batch(self, Q, frame: str = "tool0") -> np.ndarray:
        """Poses (N, 4, 4) of ``frame`` for configurations Q (N, nq)."""
        Q = np.asarray(Q, dtype=float)
        fid = self.frame_id(frame)
        out = np.empty((len(Q), 4, 4))
        for k, q in enumerate(Q):
            pin.forwardKinematics(self.model, self.data, q)
            out[k] = pin.updateFramePlacement(self.model, self.data, fid).homogeneous
        return out

    def jacobian(self, q, frame: str = "tool0", reference: str = "local_world_aligned") -> np.ndarray:
        """(6, nq) frame Jacobian, rows [v; omega], in the given reference."""
        if reference not in REFERENCES:
            raise ValueError(f"unknown reference {reference!r}; valid: {', '.join(REFERENCES)}")
        fid = self.frame_id(frame)
        q = self.check_q(q)
        J = pin.computeFrameJacobian(self.model, self.data, q, fid, REFERENCES[reference])
        return np.asarray(J).reshape(6, self.nq)
