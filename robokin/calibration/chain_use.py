"""Using a URDF-chain calibration: poses at given joint readings, gravity deflection included.

A URDF cannot hold the joint compliances that ``--identify ...,elasticity``
estimates, so a :class:`CalibratedChain` applies them: at joint readings q
the joints stand at q + offset + c tau(q) (tau the torque gravity exerts,
from the URDF's inertias; :meth:`robokin.calibration.chain.ChainModel.torques`),
the joint origins carry the estimated placement corrections, and the markers
sit where the fit put them in the measurement frame. This is the model the
held-out figures of ``robokin calibrate --validate`` score.

Build one from a fit (:meth:`robokin.calibration.chain_fit.ChainFit.calibrated`)
or from the JSON report of ``robokin calibrate --report`` and the URDF it
calibrated (:meth:`CalibratedChain.from_report`).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from robokin.calibration.chain import ChainModel
from robokin.calibration.urdf_write import calibrated_origins, urdf_with_origins
from robokin.errors import RobokinError


def text_digest(text: str) -> str:
    """SHA-256 of a URDF text (the report's ``source_sha256``)."""
    return hashlib.sha256(text.encode()).hexdigest()


@dataclass(frozen=True)
class CalibratedChain:
    """A calibrated chain: model, parameter vector and measurement frame.

    Attributes:
        model: The chain (nominal URDF, base, tip, markers).
        theta: Its parameter vector (``model.names``), the estimates.
        T_meas_base: (4, 4) pose of the base link in the measurement frame.
    """

    model: ChainModel
    theta: np.ndarray
    T_meas_base: np.ndarray

    @property
    def joint_names(self) -> list[str]:
        """The chain's moving joints, the columns of Q."""
        return list(self.model.joint_names)

    @property
    def compliances(self) -> dict[str, float]:
        """Joint name -> compliance [rad/(N m), or m/N for a prismatic joint]."""
        return dict(zip(self.joint_names, self.theta[self.model.sl_elastic].tolist(), strict=True))

    def _Q(self, Q) -> np.ndarray:
        Q = np.atleast_2d(np.asarray(Q, dtype=float))
        if Q.shape[1] != len(self.joint_names):
            raise RobokinError(
                f"expected {len(self.joint_names)} joint values ({', '.join(self.joint_names)}) "
                f"per row, got {Q.shape[1]}",
                source="q",
            )
        return Q

    def deflection(self, Q) -> np.ndarray:
        """Gravity deflection c tau(q) of each joint (l, n) [rad or m] at readings Q (l, n)."""
        Q = self._Q(Q)
        return self.theta[self.model.sl_elastic] * self.model.torques(Q) + 0.0  # no -0.0

    def joint_values(self, Q) -> np.ndarray:
        """Where the joints stand (l, n): q + offset + c tau(q), readings Q (l, n) [rad or m]."""
        return self.model.joint_values(self.theta, self._Q(Q))

    def tip_poses(self, Q) -> np.ndarray:
        """Poses (l, 4, 4) of the tip link in the base link at joint readings Q (l, n) [m]."""
        return self.model.tip_poses(self.theta, self._Q(Q))

    def markers(self, Q) -> np.ndarray:
        """Predicted marker positions (l, K, 3) in the measurement frame [m]."""
        return self.model.predict(self.theta, self.T_meas_base, self._Q(Q))

    def urdf_text(self) -> str:
        """The nominal URDF with this calibration's joint origins (zero offsets folded in).

        Its FK at ``joint_values(Q)`` is :meth:`tip_poses` at Q: the rigid part
        of the calibration; the deflection is in the joint values.
        """
        if self.model.urdf_text is None:
            raise RobokinError("the chain was built without its URDF text", source="urdf")
        origins = calibrated_origins(self.model, self.theta)
        return urdf_with_origins(self.model.urdf_text, origins, self.model.tree.source)

    @classmethod
    def from_report(cls, report, urdf) -> CalibratedChain:
        """The calibration a ``robokin calibrate --report`` file describes.

        Args:
            report: The report (a path or the parsed dict).
            urdf: The URDF it calibrated (a path, or its text): the report's
                ``source``, not the URDF ``-o`` wrote (that one already holds
                a rigid calibration).

        Raises:
            RobokinError: Not a URDF-chain report, or a URDF other than the
                one calibrated (its SHA-256 differs from ``source_sha256``).
        """
        from robokin.extract.urdf_chain import tree_from_urdf_text
        from robokin.limits import MAX_REPORT_BYTES, MAX_URDF_BYTES
        from robokin.textfile import read_text

        where = str(report) if not isinstance(report, dict) else "the report"
        if not isinstance(report, dict):
            try:
                report = json.loads(read_text(report, RobokinError, MAX_REPORT_BYTES))
            except ValueError as err:
                raise RobokinError(f"not JSON: {err}", source=where) from err
        need = ("base", "tip", "joints", "parameters", "markers", "frame", "source_sha256")
        missing = [k for k in need if not isinstance(report, dict) or k not in report]
        if missing:
            raise RobokinError(
                f"not the report of a URDF-chain calibration (no {', '.join(missing)})",
                source=where,
            )
        if isinstance(urdf, Path) or "<robot" not in str(urdf):
            from robokin.errors import DescriptionError

            name, text = str(urdf), read_text(urdf, DescriptionError, MAX_URDF_BYTES)
        else:
            name, text = "<urdf>", str(urdf)
        if text_digest(text) != report["source_sha256"]:
            raise RobokinError(
                f"this is not the URDF the report calibrated (its SHA-256 differs; the report "
                f"names {report.get('source')!r}: give that one, not the URDF -o wrote)",
                source=name,
            )
        tree = tree_from_urdf_text(text, source=name)
        if [j.name for j in tree.path(report["base"], report["tip"]) if j.is_moving] != list(
            report["joints"]
        ):
            raise RobokinError(
                f"the chain {report['base']} -> {report['tip']} of this URDF is not the "
                f"report's ({', '.join(report['joints'])})",
                source=name,
            )
        markers = tuple(report["markers"])
        model = ChainModel(tree, report["base"], report["tip"], markers, urdf_text=text)
        try:
            theta, T = _estimates(model, report)
        except (KeyError, TypeError, ValueError) as err:
            raise RobokinError(f"malformed report: {err!r}"[:200], source=where) from err
        return cls(model, theta, T)


def _estimates(model: ChainModel, report: dict) -> tuple[np.ndarray, np.ndarray]:
    """(theta, T_meas_base) of a report; KeyError/ValueError when they are not there."""
    theta = np.zeros(model.size)
    index = {n: k for k, n in enumerate(model.names)}
    for p in report["parameters"]:
        theta[index[p["name"]]] = float(p["estimated"])
    m = [report["markers"][name] for name in model.markers]
    theta[model.sl_markers] = np.asarray(m, dtype=float).reshape(-1)
    T = np.asarray(report["frame"]["T_meas_base"], dtype=float)
    if T.shape != (4, 4):
        raise ValueError(f"frame.T_meas_base has shape {T.shape}, not (4, 4)")
    if not (np.isfinite(theta).all() and np.isfinite(T).all()):
        raise ValueError("a value is not finite")
    return theta, T
