"""The models of a movement compete by BIC, which charges for parameters, not by R² alone."""

from __future__ import annotations

import numpy as np
import pytest

from taskrec.human.fits import fit_path
from taskrec.human.model_choice import CONTEST_KEYS, choose_model
from taskrec.models.minimum_jerk import minimum_jerk_position

T = np.arange(0.0, 1.2, 0.01)
DIRECTION = np.array([0.3, 0.2, -0.1])


def noisy(path: np.ndarray, sigma: float, seed: int) -> np.ndarray:
    """``path`` ``(T, 3)`` with white Gaussian noise of ``sigma`` [m]."""
    return path + np.random.default_rng(seed).normal(0.0, sigma, path.shape)


def test_bic_chooses_the_exponential_where_r2_chooses_a_larger_model() -> None:
    path = noisy(np.outer(np.exp(-2.5 * T), DIRECTION) + 0.1, 0.003, seed=1)
    choice = choose_model(fit_path(T, path))
    assert choice.chosen == "exponential"
    assert choice.by_r2 != "exponential"
    assert choice.parameters[choice.by_r2] > choice.parameters["exponential"] == 7


def test_bic_chooses_a_minimum_jerk_reach_where_r2_chooses_the_18_parameter_model() -> None:
    tau = np.clip((T - 0.2) / 0.8, 0.0, 1.0)
    path = noisy(np.outer(minimum_jerk_position(tau), DIRECTION), 0.003, seed=2)
    choice = choose_model(fit_path(T, path))
    assert choice.by_r2 == "jerk_stages" and choice.parameters["jerk_stages"] == 18
    assert choice.chosen == "flash_hogan" and choice.parameters["flash_hogan"] == 8
    assert choice.weights["flash_hogan"] > 0.9


def test_the_criterion_is_n_log_rss_over_n_plus_k_log_n() -> None:
    tau = np.clip((T - 0.2) / 0.8, 0.0, 1.0)
    path = noisy(np.outer(minimum_jerk_position(tau), DIRECTION), 0.002, seed=3)
    fits = fit_path(T, path)
    choice = choose_model(fits)
    n = path.size
    assert choice.samples == n and set(choice.bic) == set(CONTEST_KEYS)
    for key, fit in fits.items():
        rss = float(np.sum((path - fit.fitted) ** 2))
        assert choice.bic[key] == pytest.approx(
            n * np.log(rss / n) + choice.parameters[key] * np.log(n)
        )
    assert choice.chosen == min(choice.bic, key=choice.bic.get)
    assert sum(choice.weights.values()) == pytest.approx(1.0)
