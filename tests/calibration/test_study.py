"""The Monte-Carlo calibration study against its trials redone by hand."""

import numpy as np
import pytest
from conftest import reference_frames

from robokin.calibration import calibrate
from robokin.calibration.identify import Weights
from robokin.calibration.simulate import measure, perturb_table, random_configurations
from robokin.calibration.study import calibration_study
from robokin.catalog import load_table
from robokin.errors import RobokinError
from robokin.parallel import chunk_seeds


def _held_out_by_hand(table, truth, V):
    """RMS tool-position difference over V from the independent DH product of conftest."""
    d = [
        reference_frames(table, q)["tool0"][:3, 3] - reference_frames(truth, q)["tool0"][:3, 3]
        for q in V
    ]
    return float(np.sqrt(np.mean(np.sum(np.square(d), axis=1))))


def test_study_equals_its_trials_redone_by_hand():
    nominal = load_table("puma560")
    out = calibration_study(nominal, trials=3, poses=40, noise=2e-5, seed=4, validation=50)
    rows = []
    for ss in chunk_seeds(4, 3):
        rng = np.random.default_rng(ss)
        truth = perturb_table(nominal, 1e-3, rng)
        Q = random_configurations(nominal, 40, rng)
        res = calibrate(nominal, measure(truth, Q, 2e-5, rng), weights=Weights(2e-5, 2e-5))
        V = random_configurations(nominal, 50, rng)
        rows.append((_held_out_by_hand(nominal, truth, V), _held_out_by_hand(res.table, truth, V)))
    rows = np.array(rows)
    assert out["trials"] == 3 and out["converged"] == 3
    assert out["held_out_before"]["mean"] == pytest.approx(rows[:, 0].mean(), rel=1e-9)
    assert out["held_out_after"]["mean"] == pytest.approx(rows[:, 1].mean(), rel=1e-6)
    assert out["held_out_after"]["std"] == pytest.approx(rows[:, 1].std(ddof=1), rel=1e-5)
    assert out["held_out_after"]["max"] == pytest.approx(rows[:, 1].max(), rel=1e-6)
    # calibration works: mm before, near the 20 um noise after
    assert out["held_out_before"]["mean"] > 1e-3 and out["held_out_after"]["mean"] < 5e-5
    assert out["improvement"] > 20


def test_study_needs_a_trial():
    with pytest.raises(RobokinError, match="at least one trial"):
        calibration_study(load_table("planar_2r"), trials=0)
