"""What the minimum-jerk models share: the reach's first guess, which model explains which
motion, and the trajectories and options they refuse."""

from __future__ import annotations

import numpy as np
import pytest
from _reaches import (
    AMPLITUDE,
    DIRECTION,
    START,
    T,
    decay,
    flash_hogan_reach,
    stages_reach,
)

from taskrec.errors import TaskrecError
from taskrec.models.exponential import ExponentialModel
from taskrec.models.flash_hogan import FlashHoganModel
from taskrec.models.jerk_stages import JerkStagesModel
from taskrec.models.minimum_jerk import estimate_reach

# --- first guess --------------------------------------------------------------------------------


@pytest.mark.parametrize("sigma", [0.0, 5e-3])
def test_first_guess_finds_onset_duration_and_plateaus(sigma: float) -> None:
    guess = estimate_reach(T, flash_hogan_reach(sigma=sigma))
    assert guess.onset == pytest.approx(0.3, abs=0.03)
    assert guess.duration == pytest.approx(0.9, rel=0.05)
    np.testing.assert_allclose(guess.start, START, atol=2e-3)
    np.testing.assert_allclose(guess.end, START + AMPLITUDE * DIRECTION, atol=2e-3)
    np.testing.assert_allclose(guess.direction, DIRECTION, atol=0.02)


def test_a_reach_that_starts_with_the_record_and_ends_after_it() -> None:
    y = flash_hogan_reach(onset=0.0, duration=2.5, sigma=1e-4, seed=7)
    fit = FlashHoganModel().fit(T, y)
    assert fit.params.t0 == pytest.approx(0.0, abs=0.01)
    assert fit.params.duration == pytest.approx(2.5, rel=0.02)
    assert JerkStagesModel("direction").fit(T, y).r2 > 0.999


# --- which model explains which motion ----------------------------------------------------------


@pytest.mark.parametrize("mode", ["axis", "direction"])
def test_the_two_minimum_jerk_models_explain_each_other(mode: str) -> None:
    assert JerkStagesModel(mode).fit(T, flash_hogan_reach(sigma=1e-3)).r2 >= 0.99
    assert FlashHoganModel().fit(T, stages_reach(sigma=1e-3)).r2 >= 0.99
    # Noise-free, each model is exact on its own profile and only close on the other's.
    assert FlashHoganModel().fit(T, stages_reach()).score > 1e3 * (
        JerkStagesModel(mode).fit(T, stages_reach()).score
    )


@pytest.mark.parametrize("sigma", [0.0, 1e-3])
def test_an_exponential_decay_explains_a_reach_clearly_worse(sigma: float) -> None:
    for reach in (flash_hogan_reach(sigma=sigma), stages_reach(sigma=sigma)):
        own = min(
            JerkStagesModel("direction").fit(T, reach).score, FlashHoganModel().fit(T, reach).score
        )
        exponential = ExponentialModel().fit(T, reach).score
        assert exponential > 0.05
        assert exponential > 100 * own


@pytest.mark.parametrize("sigma", [0.0, 1e-3])
def test_a_reach_from_rest_explains_an_exponential_decay_clearly_worse(sigma: float) -> None:
    y = decay(sigma=sigma, seed=8)
    exponential = ExponentialModel().fit(T, y).score
    for model in (JerkStagesModel("axis"), JerkStagesModel("direction"), FlashHoganModel()):
        score = model.fit(T, y).score
        assert score > 3e-3, model.name
        assert score > 10 * exponential, model.name


@pytest.mark.parametrize("model", [JerkStagesModel(), FlashHoganModel()], ids=lambda m: m.name)
def test_bad_trajectories_are_refused(model) -> None:
    y = stages_reach()
    with pytest.raises(TaskrecError, match="too few samples"):
        model.fit(T[:5], y[:5])
    bad = y.copy()
    bad[10, 1] = np.nan
    with pytest.raises(TaskrecError, match="NaN"):
        model.fit(T, bad)
    backwards = T.copy()
    backwards[50] = backwards[49]
    with pytest.raises(TaskrecError, match="not strictly increasing"):
        model.fit(backwards, y)
    with pytest.raises(TaskrecError, match="does not move"):
        model.fit(T, np.tile(START, (len(T), 1)))
    with pytest.raises(TaskrecError, match="do not match"):
        model.fit(T, y[:-1])


def test_bad_options_are_refused() -> None:
    with pytest.raises(TaskrecError, match="unknown jerk-stages mode"):
        JerkStagesModel("diagonal")
    with pytest.raises(TaskrecError, match="regularization"):
        JerkStagesModel(regularization=-1.0)
