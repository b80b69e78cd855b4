"""Kinematic calibration: identify DH (and base/tool) errors from measured poses.

The notes' section 2.11: x = k(a, alpha, d, theta) (87); Delta x =
Phi(gamma_n) Delta gamma (88), stacked over l poses (89), solved by least
squares (90) and iterated (gamma = gamma_n + Delta gamma). See
docs/calibration.md.

>>> from robokin.calibration import simulate, calibrate     # doctest: +SKIP
>>> meas, truth = simulate(table, poses=100, noise=1e-5)     # doctest: +SKIP
>>> result = calibrate(table, meas, identify="dh")           # doctest: +SKIP
>>> result.table, result.report()["residuals"]              # doctest: +SKIP
"""

from robokin.calibration.api import CalibrationResult, calibrate, errors
from robokin.calibration.chain import ChainModel
from robokin.calibration.chain_fit import ChainFit, fit_chain
from robokin.calibration.chain_use import CalibratedChain
from robokin.calibration.demo import demo_section
from robokin.calibration.identify import Weights
from robokin.calibration.jacobian import phi_analytic, phi_rebuild
from robokin.calibration.marker_file import MarkerData, read_marker_file
from robokin.calibration.measurements import (
    Measurements,
    measurements_from_text,
    read_measurements,
    text_from_measurements,
    write_measurements,
)
from robokin.calibration.model import ParamModel, parallel_axes
from robokin.calibration.simulate import measure, perturb_table, simulate
from robokin.calibration.study import calibration_study
from robokin.calibration.table_markers import MarkerCalibration, calibrate_markers, read_for_table

__all__ = [
    "CalibratedChain",
    "CalibrationResult",
    "ChainFit",
    "ChainModel",
    "MarkerCalibration",
    "MarkerData",
    "fit_chain",
    "read_marker_file",
    "Measurements",
    "ParamModel",
    "Weights",
    "calibrate",
    "calibrate_markers",
    "calibration_study",
    "demo_section",
    "errors",
    "measure",
    "measurements_from_text",
    "parallel_axes",
    "perturb_table",
    "phi_analytic",
    "phi_rebuild",
    "read_for_table",
    "read_measurements",
    "simulate",
    "text_from_measurements",
    "write_measurements",
]
