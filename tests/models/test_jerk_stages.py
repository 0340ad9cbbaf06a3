"""The paper's four-stage jerk profile (eq. 10) and its fit (eq. 11)."""

from __future__ import annotations

import numpy as np
import pytest
from _reaches import (
    AMPLITUDE,
    DIRECTION,
    ONSET,
    START,
    T,
    flash_hogan_reach,
    random_valid_stages,
    reach_stages,
    stages_reach,
)
from scipy.integrate import cumulative_trapezoid
from scipy.optimize import minimize

from taskrec.errors import TaskrecError
from taskrec.models.flash_hogan import FlashHoganModel
from taskrec.models.jerk_stages import JerkStages, JerkStagesModel, fit_profile
from taskrec.models.minimum_jerk import estimate_reach

# --- eq. (10): the closed profile --------------------------------------------------------------


def test_closed_profile_ends_at_rest_at_its_displacement_for_random_valid_parameters() -> None:
    rng = np.random.default_rng(3)
    for _ in range(200):
        s = random_valid_stages(rng)
        assert s.t3 > 0
        # The state at the end of stage 2, computed here from (t1, t2, K1, K2) alone.
        a1, v1, x1 = s.k1 * s.t1, s.k1 * s.t1**2 / 2, s.k1 * s.t1**3 / 6
        a2, v2 = a1 + s.k2 * s.t2, v1 + a1 * s.t2 + s.k2 * s.t2**2 / 2
        x2 = x1 + v1 * s.t2 + a1 * s.t2**2 / 2 + s.k2 * s.t2**3 / 6
        # Stage 3 integrated over t3 ends at rest (eq. 10 continuity) at the displacement.
        a_end = a2 + s.k3 * s.t3
        v_end = v2 + a2 * s.t3 + s.k3 * s.t3**2 / 2
        x_end = x2 + v2 * s.t3 + a2 * s.t3**2 / 2 + s.k3 * s.t3**3 / 6
        assert abs(a_end) <= 1e-9 * (abs(a1) + abs(a2))
        assert abs(v_end) <= 1e-9 * (abs(v1) + abs(v2))
        assert x_end == pytest.approx(s.displacement, rel=1e-9)
        assert np.sign(s.displacement) == np.sign(s.k1)  # the movement is monotone
        # The sampled profile approaches that state continuously and then stays there.
        delta = 1e-6 * s.t3
        k = s.kinematics(np.array([s.duration - delta, s.duration, s.duration + 1.0]))
        assert abs(k[0, 2]) <= 1.01 * abs(s.k3) * delta
        assert abs(k[0, 1]) <= abs(s.k3) * delta**2 + 1e-9 * abs(v2)
        np.testing.assert_allclose(k[:, 0], s.displacement, rtol=1e-9)
        np.testing.assert_array_equal(k[1:, 1:], 0.0)


def test_kinematics_are_the_triple_integral_of_the_piecewise_constant_jerk() -> None:
    stages = JerkStages.close(0.2, 0.5, 30.0, -25.0)
    tau = np.linspace(-0.1, stages.duration + 0.2, 400_001)
    k = stages.kinematics(tau)
    jerk = np.select(
        [tau < 0, tau < 0.2, tau < 0.7, tau < stages.duration],
        [0.0, 30.0, -25.0, stages.k3],
        0.0,
    )
    np.testing.assert_array_equal(k[:, 3], jerk)
    acceleration = cumulative_trapezoid(jerk, tau, initial=0)
    velocity = cumulative_trapezoid(acceleration, tau, initial=0)
    position = cumulative_trapezoid(velocity, tau, initial=0)
    np.testing.assert_allclose(k[:, 2], acceleration, atol=2e-3)
    np.testing.assert_allclose(k[:, 1], velocity, atol=1e-3)
    np.testing.assert_allclose(k[:, 0], position, atol=1e-3)
    np.testing.assert_allclose(k[:, 0], stages.position(tau), atol=1e-15)
    assert stages.peak_velocity == pytest.approx(k[:, 1].max(), rel=1e-9)
    assert stages.peak_velocity_time == pytest.approx(tau[np.argmax(k[:, 1])], abs=1e-5)


def test_three_durations_describe_the_same_profiles_as_the_closure() -> None:
    rng = np.random.default_rng(4)
    for _ in range(50):
        closed = random_valid_stages(rng)
        again = JerkStages.from_durations(closed.t1, closed.t2, closed.t3, closed.k1)
        np.testing.assert_allclose(
            [again.k2, again.k3], [closed.k2, closed.k3], rtol=1e-9, atol=1e-12
        )
        assert again.deceleration_ratio == pytest.approx(
            -(closed.k1 * closed.t1 + closed.k2 * closed.t2) / (closed.k1 * closed.t1)
        )


@pytest.mark.parametrize(
    "k2",
    [
        -30.0 * 0.2 / 0.5,  # a2 = 0: the acceleration never turns negative
        10.0,  # a2 > 0 and v2 > 0: never decelerates
        -30.0 * 0.2 * (0.2 + 2 * 0.5) / 0.5**2 - 1.0,  # v2 < 0: moves backwards first
    ],
)
def test_parameters_without_a_positive_t3_are_refused(k2: float) -> None:
    with pytest.raises(TaskrecError, match="no positive t3"):
        JerkStages.close(0.2, 0.5, 30.0, k2)


def test_non_positive_stage_durations_are_refused() -> None:
    with pytest.raises(TaskrecError, match="positive durations"):
        JerkStages.close(0.0, 0.5, 30.0, -25.0)
    with pytest.raises(TaskrecError, match="positive durations"):
        JerkStages.from_durations(0.2, 0.5, -0.1, 1.0)


# --- each model on its own trajectories -------------------------------------------------------


@pytest.mark.parametrize("mode", ["axis", "direction"])
def test_jerk_stages_fit_recovers_its_own_noise_free_reach(mode: str) -> None:
    fit = JerkStagesModel(mode).fit(T, stages_reach())
    truth = reach_stages()
    moving = [0, 2] if mode == "axis" else slice(None)
    scale = DIRECTION[moving] if mode == "axis" else 1.0
    p = {key: np.atleast_1d(getattr(fit.params, key))[moving] for key in ("t0", "t1", "t2", "t3")}
    np.testing.assert_allclose(p["t0"], ONSET, atol=2e-4)
    np.testing.assert_allclose(p["t1"], truth.t1, atol=5e-4)
    np.testing.assert_allclose(p["t2"], truth.t2, atol=5e-4)
    np.testing.assert_allclose(p["t3"], truth.t3, atol=5e-4)
    for key, true in (("K1", truth.k1), ("K2", truth.k2), ("K3", truth.k3)):
        fitted = np.atleast_1d(getattr(fit.params, key))[moving]
        np.testing.assert_allclose(fitted, true * scale, rtol=5e-3)
    np.testing.assert_allclose(fit.params.start, START, atol=1e-5)
    np.testing.assert_allclose(fit.params.end, START + AMPLITUDE * DIRECTION, atol=1e-5)
    assert fit.r2 > 1 - 1e-8
    assert fit.fitted.shape == (len(T), 3)


@pytest.mark.parametrize("mode", ["axis", "direction"])
def test_jerk_stages_fit_recovers_its_own_reach_under_1mm_noise(mode: str) -> None:
    fit = JerkStagesModel(mode).fit(T, stages_reach(sigma=1e-3, seed=5))
    truth = reach_stages()
    pick = (lambda v: v[2]) if mode == "axis" else (lambda v: v)  # z moves most
    scale = DIRECTION[2] if mode == "axis" else 1.0
    assert pick(fit.params.t0) == pytest.approx(ONSET, abs=0.02)
    assert pick(fit.params.duration) == pytest.approx(truth.duration, abs=0.03)
    for key in ("t1", "t2", "t3"):
        assert pick(getattr(fit.params, key)) == pytest.approx(getattr(truth, key), abs=0.04)
    assert pick(fit.params.K2) == pytest.approx(truth.k2 * scale, rel=0.1)
    assert pick(fit.params.peak_velocity) == pytest.approx(truth.peak_velocity * scale, rel=0.02)
    np.testing.assert_allclose(fit.params.end, START + AMPLITUDE * DIRECTION, atol=1e-3)
    assert fit.r2 > 0.999
    assert fit.residual_rms < 1.1e-3


# --- fit outputs and options --------------------------------------------------------------------


def test_extra_holds_the_jerk_profile_and_the_fitted_velocity() -> None:
    fit = JerkStagesModel("direction").fit(T, stages_reach())
    p, stages = fit.params, fit.extra["stages"][0]
    assert fit.extra["jerk"].shape == fit.extra["velocity"].shape == (len(T), 3)
    tau = T - p.t0
    jerk_along = fit.extra["jerk"] @ DIRECTION
    for k, (lo, hi) in zip(
        ("K1", "K2", "K3"),
        ((0, p.t1), (p.t1, p.t1 + p.t2), (p.t1 + p.t2, p.duration)),
        strict=True,
    ):
        inside = (tau > lo + 1e-3) & (tau < hi - 1e-3)
        np.testing.assert_allclose(jerk_along[inside], getattr(p, k), rtol=1e-9)
    assert np.all(jerk_along[(tau < 0) | (tau > p.duration)] == 0)
    velocity = np.gradient(fit.fitted, T, axis=0)
    np.testing.assert_allclose(fit.extra["velocity"], velocity, atol=2e-3)
    assert p.peak_speed == pytest.approx(stages.peak_velocity, rel=1e-3)
    np.testing.assert_allclose(p.direction, DIRECTION, atol=1e-6)


def eq11_objective(
    t: np.ndarray, x: np.ndarray, onset: float, stages: JerkStages, start: float, weight: float
) -> float:
    """Mean squared residual plus ``λ² ((K1 D³/60)² + (K2 D³/60)²)`` (``weight = λ D³ / 60``)."""
    misfit = x - start - stages.position(t - onset)
    return float(np.mean(misfit**2)) + weight**2 * (stages.k1**2 + stages.k2**2)


def test_fit_minimizes_the_regularized_objective_of_eq11() -> None:
    x = stages_reach(sigma=1e-3, seed=10) @ DIRECTION
    guess = estimate_reach(T, x[:, None])
    regularization = 1e-2
    fit = fit_profile(T, x, guess, regularization)
    weight = regularization * guess.duration**3 / 60.0
    best = eq11_objective(T, x, fit.onset, fit.stages, fit.start, weight)
    assert fit.cost == pytest.approx(best, rel=1e-9)
    s = fit.stages
    for d_onset, d1, d2, d3, d_jerk, d_start in np.eye(6) * [2e-3, 2e-3, 2e-3, 2e-3, 0.02, 1e-4]:
        for sign in (-1.0, 1.0):
            moved = JerkStages.from_durations(
                s.t1 + sign * d1, s.t2 + sign * d2, s.t3 + sign * d3, s.k1 * (1 + sign * d_jerk)
            )
            other = eq11_objective(
                T, x, fit.onset + sign * d_onset, moved, fit.start + sign * d_start, weight
            )
            assert other > best

    # Start and K1 enter linearly: no other pair does better for the fitted timing.
    def linear_part(pair: np.ndarray) -> float:
        scaled = JerkStages.from_durations(s.t1, s.t2, s.t3, s.k1 * pair[1])
        return eq11_objective(T, x, fit.onset, scaled, fit.start + pair[0], weight)

    polished = minimize(
        linear_part,
        np.array([0.0, 1.0]),
        method="Nelder-Mead",
        options={"xatol": 1e-10, "fatol": 1e-16},
    )
    assert polished.fun > best * (1 - 1e-9)


def test_regularization_limits_the_jerks() -> None:
    y = stages_reach(sigma=1e-3, seed=9)
    jerks = []
    for weight in (0.0, 1e-4, 1e-2, 1e-1):
        fit = JerkStagesModel("direction", regularization=weight).fit(T, y)
        jerks.append(np.hypot(fit.params.K1, fit.params.K2))
    assert jerks == sorted(jerks, reverse=True)
    assert jerks[-1] < 0.8 * jerks[0]


def test_one_dimensional_trajectory() -> None:
    for model, y in ((JerkStagesModel(), stages_reach()), (FlashHoganModel(), flash_hogan_reach())):
        fit = model.fit(T, y[:, 2])
        assert fit.fitted.shape == (len(T), 1)
        assert fit.r2 > 0.9999
