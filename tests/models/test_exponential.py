"""The exponential-decay model: analytic first guess (eq. 7-9) and the two least-squares fits."""

from __future__ import annotations

import numpy as np
import pytest

from taskrec.errors import TaskrecError
from taskrec.models import ExponentialModel, first_guess, solve_offset

DT = 0.005
T = np.arange(801) * DT
AMPLITUDE = np.array([0.3, -0.1, 0.2])
TARGET = np.array([0.5, 0.2, 1.0])


def decay(rate: float) -> np.ndarray:
    return np.exp(-rate * T)[:, None] * AMPLITUDE + TARGET


@pytest.mark.parametrize(("k1", "k2", "k3"), [(0, 10, 20), (0, 10, 30), (5, 12, 40)])
def test_eq7_polynomial_gives_the_exact_target_for_any_sample_spacing(k1, k2, k3) -> None:
    p = 0.7 * np.exp(-0.05 * np.array([k1, k2, k3])) + 0.25
    roots = solve_offset(*p, k1, k2, k3)
    assert roots.size >= 1
    assert np.min(np.abs(roots - 0.25)) < 1e-8


def test_first_guess_is_exact_on_noise_free_data() -> None:
    rate, amplitude, target = first_guess(T, decay(2.0))
    assert rate == pytest.approx(2.0, rel=1e-9)
    np.testing.assert_allclose(amplitude, AMPLITUDE, atol=1e-9)
    np.testing.assert_allclose(target, TARGET, atol=1e-9)


@pytest.mark.parametrize("method", ["varpro", "least_squares"])
@pytest.mark.parametrize(("rate", "sigma"), [(0.5, 0.0), (2.0, 1e-4), (8.0, 1e-3)])
def test_both_fits_recover_rate_and_target_under_noise(method, rate, sigma) -> None:
    rng = np.random.default_rng(1)
    y = decay(rate) + sigma * rng.standard_normal((len(T), 3))
    fit = ExponentialModel(method).fit(T, y)
    assert fit.params.rate == pytest.approx(rate, rel=0.01)
    np.testing.assert_allclose(fit.params.target, TARGET, atol=max(5 * sigma, 1e-9) + 1e-4)
    assert fit.residual_rms < 1.5 * sigma + 1e-9
    assert fit.fitted.shape == y.shape


def test_varpro_and_full_least_squares_agree() -> None:
    rng = np.random.default_rng(2)
    y = decay(3.0) + 1e-3 * rng.standard_normal((len(T), 3))
    a = ExponentialModel("varpro").fit(T, y)
    b = ExponentialModel("least_squares").fit(T, y)
    assert a.params.rate == pytest.approx(b.params.rate, rel=1e-4)
    assert a.score == pytest.approx(b.score, rel=1e-3)


def test_controller_gain_accounts_for_discrete_decay() -> None:
    gain = 10.0
    k = np.arange(len(T))
    y = ((1 - gain * DT) ** k)[:, None] * AMPLITUDE + TARGET
    fit = ExponentialModel().fit(T, y)
    assert fit.params.gain == pytest.approx(gain, rel=1e-6)
    # exp-rate and controller gain differ by ~2.5 % at 10 1/s and 200 Hz.
    assert fit.params.rate / gain - 1 == pytest.approx(0.0258, abs=1e-3)


def test_score_separates_an_exponential_from_a_minimum_jerk_reach() -> None:
    s = np.clip(T / 3.0, 0, 1)
    reach = (10 * s**3 - 15 * s**4 + 6 * s**5)[:, None] * AMPLITUDE + TARGET
    own = ExponentialModel().fit(T, decay(2.0)).score
    other = ExponentialModel().fit(T, reach).score
    assert own < 1e-10
    assert other > 0.01


def test_bad_trajectories_are_refused() -> None:
    model = ExponentialModel()
    with pytest.raises(TaskrecError, match="too few samples"):
        model.fit(T[:3], decay(1.0)[:3])
    with pytest.raises(TaskrecError, match="NaN"):
        model.fit(T, np.full((len(T), 3), np.nan))
    with pytest.raises(TaskrecError, match="do not match"):
        model.fit(T, decay(1.0)[:-1])
    with pytest.raises(TaskrecError, match="unknown fitting method"):
        ExponentialModel("newton")
