"""Flash–Hogan's fifth-order minimum-jerk reach and its fit."""

from __future__ import annotations

import numpy as np
import pytest
from _reaches import (
    AMPLITUDE,
    DIRECTION,
    START,
    T,
    flash_hogan_reach,
)

from taskrec.models.flash_hogan import FlashHoganModel
from taskrec.models.minimum_jerk import minimum_jerk_profile


def test_flash_hogan_profile_and_its_derivatives() -> None:
    tau = np.linspace(-0.2, 1.2, 1401)
    phi, d1, d2, d3 = minimum_jerk_profile(tau)
    assert phi[tau <= 0].max() == 0 and phi[tau >= 1].min() == 1
    assert d1.max() == pytest.approx(1.875)
    step = tau[1] - tau[0]
    for f, df in ((phi, d1), (d1, d2), (d2, d3)):
        inside = (tau > 0.01) & (tau < 0.99)
        np.testing.assert_allclose(np.gradient(f, step)[inside], df[inside], atol=1e-3)


@pytest.mark.parametrize("sigma", [0.0, 1e-3])
def test_flash_hogan_fit_recovers_its_own_reach(sigma: float) -> None:
    fit = FlashHoganModel().fit(T, flash_hogan_reach(sigma=sigma, seed=6))
    tolerance = 1e-9 if sigma == 0 else 1e-3
    assert fit.params.t0 == pytest.approx(0.3, abs=5 * tolerance)
    assert fit.params.duration == pytest.approx(0.9, abs=5 * tolerance)
    np.testing.assert_allclose(fit.params.start, START, atol=tolerance)
    np.testing.assert_allclose(fit.params.end, START + AMPLITUDE * DIRECTION, atol=tolerance)
    assert fit.params.peak_speed == pytest.approx(1.875 * AMPLITUDE / 0.9, rel=0.01)
    assert fit.r2 > 0.999
    assert fit.residual_rms < 1.1 * sigma + 1e-9


def test_flash_hogan_extra_holds_consistent_derivatives() -> None:
    fit = FlashHoganModel().fit(T, flash_hogan_reach())
    velocity, acceleration, jerk = (fit.extra[k] for k in ("velocity", "acceleration", "jerk"))
    np.testing.assert_allclose(velocity, np.gradient(fit.fitted, T, axis=0), atol=2e-3)
    inside = (T > 0.32) & (T < 1.18)  # away from the onset and the end, where the jerk jumps
    derivative = np.gradient(velocity, T, axis=0)
    np.testing.assert_allclose(acceleration[inside], derivative[inside], atol=2e-2)
    np.testing.assert_allclose(jerk[inside], np.gradient(acceleration, T, axis=0)[inside], atol=0.2)
    assert np.linalg.norm(velocity, axis=1).max() == pytest.approx(fit.params.peak_speed, 1e-3)
