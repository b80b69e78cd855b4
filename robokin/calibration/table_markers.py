"""A DH table calibrated from a marker file (contract section 5.1).

For a table source the marker (one, ``m1`` or the one ``--markers`` names) is
a point rigid with ``tool0``, measured in an unknown measurement frame.

1. Registration, closed form, on the nominal table
   (:func:`robokin.calibration.registration.register_points`): the frame R
   (base_link in the measurement frame) and the marker m. A measurement frame
   far from base_link (metres, any rotation) costs nothing.
2. The measured points are expressed in R (R^-1 y: near base_link; the rigid
   motion leaves the noise as it is), and the table fit
   (:func:`robokin.calibration.api.calibrate`) runs on an equivalent table
   whose tool0 positions these are: its base (link_0 in R) starts at the
   nominal base, so its corrections are small angles away from the rpy
   singularity whatever R is; its tool is tool Trans(m), ending at the
   marker with tool0's orientation. The base and tool parameters are chosen
   before the DH parameters they cannot be told apart from (with standard DH
   d_1, theta_1 next to the frame, the last row's next to the marker): those
   are held at nominal.
3. :func:`split`: the calibrated table keeps the nominal base and tool,
   T_meas_base = R B_fit B^-1 (B the nominal base, B_fit the fitted one), and
   the marker is the fitted tool's origin in the nominal tool0.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace

import numpy as np

from robokin.calibration.marker_file import MarkerData, marker_data_from_text
from robokin.calibration.measurements import (
    MAX_FILE_BYTES,
    Measurements,
    data_lines,
    measurements_from_text,
)
from robokin.calibration.model import FRAME_KEYS, ParamModel, pose_from_T
from robokin.calibration.registration import register_points
from robokin.dh.table import DHTable
from robokin.errors import MeasurementError, RobokinError
from robokin.textfile import read_text

_MARKER_COLUMN = re.compile(r"^(m\d+\.[xyz]|[xyz]\d+)$")


def read_for_table(
    path: str, joint_names: list[str], nq: int, markers: str | None = None
) -> Measurements | MarkerData:
    """A measurement file for a table: section 5 data, or marker data (one marker).

    Args:
        path: The CSV file.
        joint_names: The table's joint names (``joint_1`` ...), in q order.
        nq: The table's active joint count.
        markers: ``--markers``: the one marker to use (default: the file's only one).

    Raises:
        MeasurementError: A bad file (line and column named); marker data with
            more than one marker and none chosen (what to do instead is said).
        RobokinError: ``--markers`` with a section 5 file, or naming more than one.
    """
    text = read_text(path, MeasurementError, MAX_FILE_BYTES)
    names = data_lines(text, path)[1]
    if {"x", "y", "z"} <= set(names) or not any(_MARKER_COLUMN.match(c) for c in names):
        if markers:
            raise RobokinError(f"{path} has no marker columns m<k>.x,...", source="--markers")
        return measurements_from_text(text, source=path, nq=nq, joint_names=joint_names)
    data = marker_data_from_text(text, joint_names, source=path)
    if markers:
        data = data.only(markers.split(","))
    if len(data.markers) != 1:
        raise MeasurementError(
            f"{len(data.markers)} markers ({','.join(data.markers)[:80]}); a table source "
            "takes one, a point rigid with tool0: choose one with --markers m1, or for all "
            "of them convert the table (robokin convert SOURCE -o ROBOT.urdf) and calibrate "
            "that URDF with --tip tool0",
            source=path,
        )
    return data


def as_measurements(data: MarkerData) -> tuple[Measurements, list[str]]:
    """The rows where the marker is fully measured, as tool0 positions of the equivalent table.

    Returns:
        The measurements, and a note naming the rows left out (or none).

    Raises:
        MeasurementError: No row has all three coordinates.
    """
    full = np.isfinite(data.Y[:, 0]).all(axis=1)
    notes = []
    if not full.all():
        if not full.any():
            raise MeasurementError(f"no row has all of {data.markers[0]}.x,y,z", source=data.source)
        notes.append(
            f"{data.source}: {int((~full).sum())} of {data.n} rows do not have all of "
            f"{data.markers[0]}.x,y,z: left out"
        )
    sigma = None if data.sigma is None else data.sigma[full]
    meas = Measurements(data.Q[full], data.Y[full, 0], None, data.source, sigma)
    return meas, notes


@dataclass(frozen=True)
class MarkerStart:
    """The registered start of a table fit from marker data.

    Attributes:
        nominal: The nominal table.
        table: The equivalent table (base' and tool', see the module docstring).
        T_meas_base: Registered pose R (4, 4) of base_link in the measurement frame.
        marker: Registered marker position (3,) in tool0 [m].
        name: The marker's name (``m1``).
        source: The measurement file, for messages.
    """

    nominal: DHTable
    table: DHTable
    T_meas_base: np.ndarray
    marker: np.ndarray
    name: str
    source: str = "<measurements>"

    def registered(self, meas: Measurements) -> Measurements:
        """The measured points expressed in the registered frame R (R^-1 y)."""
        F = np.linalg.inv(self.T_meas_base)
        return replace(meas, p=meas.p @ F[:3, :3].T + F[:3, 3])


def equivalent_table(nominal: DHTable, marker) -> DHTable:
    """The nominal table with its tool moved to the marker: tool Trans(marker)."""
    tool = nominal.tool.matrix().copy()
    tool[:3, 3] += tool[:3, :3] @ np.asarray(marker, dtype=float)
    return replace(nominal, tool=pose_from_T(tool))


def register_table(nominal: DHTable, meas: Measurements, name: str) -> MarkerStart:
    """Register the measurement frame and the marker on the nominal table (closed form)."""
    model = ParamModel(nominal)
    T_tool = model.tool_poses(model.gamma0, meas.Q)
    F, m = register_points(T_tool, np.zeros((1, 3)), meas.p[:, None, :], True, True)
    table = equivalent_table(nominal, m[0])
    return MarkerStart(nominal, table, F, m[0], name, meas.source)


def check_determined(start: MarkerStart, result) -> None:
    """Raise MeasurementError when the fit could not estimate the frame and the marker.

    Without them the calibrated table would carry the measurement frame's
    errors: the poses must determine link_0 in the measurement frame (6) and
    the marker (3), except what ``--fix`` holds. What no poses of the arm can
    separate (a planar arm: the marker's offset from the plane and the
    frame's) must be held with ``--fix``.
    """
    names = result.model.names
    cand = {names[j] for j in np.flatnonzero(result.candidates)}
    needed = [f"base.{k}" for k in FRAME_KEYS] + ["tool.x", "tool.y", "tool.z"]
    missing = [n for n in needed if n in cand and n not in set(result.identifiable)]
    never = [n for n in missing if n in set(result.by_construction)]
    if never:
        raise MeasurementError(
            f"no poses of {start.nominal.name} can separate {', '.join(never)} (the "
            f"measurement frame and marker {start.name}) from the other parameters: hold "
            f"them with --fix {','.join(never)}",
            source=start.source,
        )
    if missing:
        raise MeasurementError(
            f"these {result.measurements} poses do not determine the measurement frame and "
            f"marker {start.name} ({', '.join(missing)} not estimated): give more, and more "
            "varied, poses",
            source=start.source,
        )


def split(start: MarkerStart, result) -> tuple[DHTable, np.ndarray, np.ndarray, np.ndarray]:
    """The calibrated table, T_meas_base (4, 4), the marker (3,) in tool0 and its std (3,).

    Args:
        start: The registered start.
        result: The :class:`~robokin.calibration.api.CalibrationResult` of the
            equivalent table.
    """
    nominal, fitted = start.nominal, result.table
    T_meas_link_0 = start.T_meas_base @ fitted.base.matrix()
    T_meas_base = T_meas_link_0 @ np.linalg.inv(nominal.base.matrix())
    tool = nominal.tool.matrix()
    marker = (np.linalg.inv(tool) @ fitted.tool.matrix())[:3, 3]
    model, sol = result.model, result.solution
    kept = sol.identifiability.kept.tolist()
    idx = [model.index(k, group="tool") for k in "xyz"]
    cov = np.zeros((3, 3))
    for a, i in enumerate(idx):
        for b, j in enumerate(idx):
            if i in kept and j in kept:
                cov[a, b] = sol.covariance[kept.index(i), kept.index(j)]
    R = tool[:3, :3]
    std = np.sqrt(np.maximum(np.diag(R.T @ cov @ R), 0.0))
    table = replace(fitted, base=nominal.base, tool=nominal.tool)
    return table, T_meas_base, marker, std


def add_marker_sections(rep: dict, start: MarkerStart, result) -> dict:
    """Contract 5.1's ``frame``, ``markers`` and ``rms`` in a table report (``rep``, changed)."""
    _, T_meas_base, marker, std = split(start, result)
    model, sol = result.model, result.solution
    kept = sol.identifiability.kept.tolist()
    sd = np.sqrt(np.maximum(np.diag(sol.covariance), 0.0))
    link0 = [
        float(sd[kept.index(j)]) if j in kept else None
        for j in (model.index(k, group="base") for k in FRAME_KEYS)
    ]
    rep["frame"] = {
        "T_meas_base": T_meas_base.tolist(),
        "T_meas_link_0": (start.T_meas_base @ result.table.base.matrix()).tolist(),
        "registered": start.T_meas_base.tolist(),
        # link_0 in the registered frame: base.x .. base.yaw, and their std
        "T_registered_link_0": result.table.base.matrix().tolist(),
        "link_0_std": link0,
    }
    rep["markers"] = {start.name: marker.tolist()}
    rep["markers_std"] = {start.name: std.tolist()}
    rep["markers_frame"] = "tool0"
    rep["rms"] = {"fit": _rms(start.name, result.fit_after)}
    if result.validate_after is not None:
        rep["rms"]["validate"] = _rms(start.name, result.validate_after)
    rep["marker_model"] = (
        "base.* is link_0 in the registered frame (frame.registered), tool.* the "
        "marker's frame in link_N "
        "(tool0's orientation); the calibrated table keeps the nominal base and tool; "
        "'before' errors are the nominal table's after the closed-form registration"
    )
    return rep


def _rms(name: str, errors: dict) -> dict:
    return {name: errors["position_rms"], "overall": errors["position_rms"]}


def marker_summary(rep: dict) -> str:
    """Two lines for the terminal: the measurement frame and the marker."""
    from robokin.dh.transforms import rpy_from_R

    T = np.array(rep["frame"]["T_meas_base"])
    (name, m), std = next(iter(rep["markers"].items())), next(iter(rep["markers_std"].values()))
    xyz = ", ".join(f"{v:.6g}" for v in T[:3, 3])
    rpy = ", ".join(f"{v:.6g}" for v in rpy_from_R(T[:3, :3]))
    mm = ", ".join(f"{v * 1e3:.4g} +- {s * 1e3:.2g}" for v, s in zip(m, std, strict=True))
    return (
        f"measurement frame: base_link at xyz [{xyz}] m, rpy [{rpy}] rad in it\n"
        f"marker {name} in tool0: [{mm}] mm"
    )


@dataclass
class MarkerCalibration:
    """What :func:`calibrate_markers` found.

    Attributes:
        result: The fit of the equivalent table (its ``table``, ``report()``
            speak of base' and tool', see the module docstring).
        start: The registered start.
        table: The calibrated table (nominal base and tool).
        T_meas_base: Pose (4, 4) of base_link in the measurement frame.
        marker: The marker (3,) in tool0 [m].
        marker_std: Its std (3,) [m].
        measurements: The fitting rows as the equivalent table's tool0 positions.
        held: The held-out rows likewise, or None.
    """

    result: object
    start: MarkerStart
    table: DHTable
    T_meas_base: np.ndarray
    marker: np.ndarray
    marker_std: np.ndarray
    measurements: Measurements
    held: Measurements | None = None

    def report(self) -> dict:
        """The table report with contract 5.1's ``frame``, ``markers`` and ``rms``."""
        return add_marker_sections(self.result.report(), self.start, self.result)

    def summary(self) -> str:
        """The table fit's summary and the frame and marker lines."""
        from robokin.calibration.report import summary_from_result

        return summary_from_result(self.result) + "\n" + marker_summary(self.report())


def calibrate_markers(
    table: DHTable,
    data: MarkerData,
    validate: MarkerData | None = None,
    identify="dh",
    **options,
) -> MarkerCalibration:
    """Calibrate a table from one marker rigid with tool0 in an unknown measurement frame.

    Args:
        table: The nominal table.
        data: Fitting data with one marker (:func:`read_for_table`).
        validate: Held-out data of the same marker in the same frame, or None.
        identify: Groups as for :func:`~robokin.calibration.api.calibrate`;
            the frame (``base``) and the marker (``tool``) are always added.
        **options: The other keyword arguments of
            :func:`~robokin.calibration.api.calibrate` (weights, max_iter, ...).

    Raises:
        MeasurementError: Data that do not determine the frame and the marker
            (what to hold with ``--fix`` is named when no poses could).
    """
    from robokin.calibration.api import calibrate
    from robokin.calibration.model import parse_identify

    meas, notes = as_measurements(data)
    held = None
    if validate is not None:
        held, more = as_measurements(validate)
        notes += more
    start = register_table(table, meas, data.markers[0])
    meas = start.registered(meas)
    held = None if held is None else start.registered(held)
    groups = parse_identify(identify) + ("base", "tool")
    result = calibrate(
        start.table, meas, identify=groups, validate=held, prefer=("base", "tool"), **options
    )
    result.warnings[:0] = notes
    check_determined(start, result)
    calibrated, T_meas_base, marker, std = split(start, result)
    return MarkerCalibration(result, start, calibrated, T_meas_base, marker, std, meas, held)
