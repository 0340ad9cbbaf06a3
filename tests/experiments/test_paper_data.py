"""What the paper's run computes (:mod:`taskrec.experiments.paper.data`): the hand fit's
residual, per-axis R² and early / late residual RMS."""

from __future__ import annotations

import numpy as np
import pytest

from taskrec.experiments.paper.data import EARLY_SHARE, TrajectoryFit
from taskrec.models.base import Fit


def _fit(observed: np.ndarray, fitted: np.ndarray) -> TrajectoryFit:
    t = np.linspace(0.0, 2.0, len(observed))
    fit = Fit("exponential", {"rate": 1.0, "gain": 1.0}, fitted, 0.0, 0.0)
    return TrajectoryFit("left_hand", t, observed, fit, np.zeros(3))


def test_residual_and_r2_per_axis() -> None:
    t = np.linspace(0.0, 1.0, 11)
    observed = np.stack([t, 2 * t, np.ones_like(t)], axis=1)
    fitted = observed.copy()
    fitted[:, 1] = 2 * t.mean()  # the mean: R² = 0 on y
    trajectory = _fit(observed, fitted)
    np.testing.assert_allclose(trajectory.residual[:, 1], 2 * (t - t.mean()))
    np.testing.assert_allclose(trajectory.residual[:, [0, 2]], 0.0)
    r2 = trajectory.r2_per_axis
    assert r2[0] == pytest.approx(1.0) and r2[1] == pytest.approx(0.0, abs=1e-12)
    assert r2[2] == pytest.approx(1.0)  # a constant axis fitted exactly: no division by zero


def test_residual_rms_splits_the_motion_at_the_early_share() -> None:
    n = 101  # t = 0, 0.02, ..., 2 s: the first EARLY_SHARE is t <= 0.5 s, 26 samples
    observed = np.zeros((n, 3))
    fitted = np.zeros((n, 3))
    t = np.linspace(0.0, 2.0, n)
    early = t <= EARLY_SHARE * t[-1]
    fitted[early, 0] = 3e-3
    fitted[~early, 2] = 4e-3
    trajectory = _fit(observed, fitted)
    assert early.sum() == 26
    assert trajectory.residual_rms(True) == pytest.approx(3e-3)
    assert trajectory.residual_rms(False) == pytest.approx(4e-3)
