"""The second-order (PD) model: its free response, the variable-projection fit, the discrete
controller's gains and the BIC comparison with the exponential model."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from taskrec.errors import TaskrecError
from taskrec.models import (
    ExponentialModel,
    Fit,
    PDModel,
    compare_evidence,
    parameter_count,
    pd_response,
)
from taskrec.models.pd import SCHEMES, continuous_gains, discrete_gains, integral_guess, pd_basis

DT = 0.005
T = np.arange(801) * DT  # 4 s at 200 Hz
ERROR = np.array([0.3, -0.1, 0.2])  # y0 - x3
TARGET = np.array([0.5, 0.2, 1.0])

#: (ω [rad/s], ζ): critically, under- and over-damped, ω from 1 to 10 rad/s.
REGIMES = [(1.0, 1.0), (10.0, 1.0), (3.0, 0.3), (10.0, 0.15), (2.0, 2.0), (10.0, 1.6)]


def response(omega: float, zeta: float, velocity: np.ndarray | None = None) -> np.ndarray:
    v0 = np.zeros(3) if velocity is None else velocity
    return pd_response(T, omega**2, 2 * zeta * omega, ERROR + TARGET, v0, TARGET)[:, 0]


def noisy(y: np.ndarray, relative: float, seed: int = 0) -> np.ndarray:
    """``y`` plus white noise of ``relative`` times the largest initial error."""
    sigma = relative * float(np.abs(ERROR).max())
    return y + sigma * np.random.default_rng(seed).standard_normal(y.shape)


def simulate(kp: float, kd: float, dt: float, scheme: str, duration: float) -> np.ndarray:
    """A discrete controller of period ``dt`` from rest at ``ERROR``, every step, ``(K+1, 3)``."""
    x, v = ERROR.copy(), np.zeros(3)
    out = [x.copy()]
    for _ in range(round(duration / dt)):
        a = -kp * x - kd * v
        if scheme == "semi_implicit":
            v = v + a * dt
            x = x + v * dt
        elif scheme == "constant_acceleration":
            x, v = x + v * dt + 0.5 * a * dt * dt, v + a * dt
        else:
            x, v = x + v * dt, v + a * dt
        out.append(x.copy())
    return np.array(out) + TARGET


@pytest.mark.parametrize(
    ("kp", "kd"), [(100.0, 4.0), (9.0, 6.0), (1.0, 10.0), (25.0, 10.0 + 1e-7), (25.0, 10.0 - 1e-7)]
)
def test_basis_is_the_first_row_of_the_matrix_exponential(kp, kd) -> None:
    phi1, phi2 = pd_basis(T, kp, kd)
    a = np.array([[0.0, 1.0], [-kp, -kd]])
    expected = np.array([expm(a * s)[0] for s in T[::40]])
    np.testing.assert_allclose(phi1[::40], expected[:, 0], atol=1e-12)
    np.testing.assert_allclose(phi2[::40], expected[:, 1], atol=1e-12)


def test_response_starts_with_the_stiffness_acceleration_and_not_the_damping() -> None:
    kinematics = pd_response(T, 9.0, 1.0, ERROR + TARGET, np.zeros(3), TARGET)
    np.testing.assert_allclose(kinematics[0, 0], ERROR + TARGET)
    np.testing.assert_allclose(kinematics[0, 2], -9.0 * ERROR)
    velocity = np.gradient(kinematics[:, 0], T, axis=0)
    np.testing.assert_allclose(velocity[1:-1], kinematics[1:-1, 1], atol=2e-3)


@pytest.mark.parametrize(("omega", "zeta"), REGIMES)
def test_gains_are_recovered_from_a_noise_free_trajectory(omega, zeta) -> None:
    fit = PDModel().fit(T, response(omega, zeta))
    p = fit.params
    assert p.stiffness == pytest.approx(omega**2, rel=0.01)
    assert p.damping == pytest.approx(2 * zeta * omega, rel=0.01)
    assert p.damping_ratio == pytest.approx(zeta, rel=0.01)
    assert p.natural_frequency == pytest.approx(omega, rel=0.01)
    np.testing.assert_allclose(p.final, TARGET, atol=1e-6)
    np.testing.assert_allclose(p.initial, ERROR + TARGET, atol=1e-6)
    np.testing.assert_allclose(p.initial_velocity, 0.0, atol=1e-5)
    assert fit.model == "pd" and fit.score < 1e-12 and fit.fitted.shape == (len(T), 3)
    np.testing.assert_allclose(fit.extra["acceleration"][0], -(omega**2) * ERROR, rtol=0.01)


def test_distinct_gains_are_not_swapped() -> None:
    p = PDModel().fit(T, response(3.0, 1.0 / 6.0)).params  # Kp = 9, Kd = 1
    assert p.stiffness == pytest.approx(9.0, rel=0.01)
    assert p.damping == pytest.approx(1.0, rel=0.01)
    assert p.damping_ratio < 1.0


@pytest.mark.parametrize(("relative", "tolerance"), [(1e-4, 0.005), (1e-3, 0.04)])
@pytest.mark.parametrize(("omega", "zeta"), [(1.0, 1.0), (3.0, 0.3), (10.0, 1.6)])
def test_gains_are_recovered_under_noise(omega, zeta, relative, tolerance) -> None:
    y = noisy(response(omega, zeta), relative, seed=3)
    fit = PDModel().fit(T, y)
    assert fit.params.stiffness == pytest.approx(omega**2, rel=tolerance)
    assert fit.params.damping == pytest.approx(2 * zeta * omega, rel=tolerance)
    sigma = relative * float(np.abs(ERROR).max())
    assert fit.residual_rms < 1.05 * sigma


def test_an_initial_velocity_is_fitted_not_assumed_zero() -> None:
    velocity = np.array([1.0, 0.5, -2.0])
    p = PDModel().fit(T, response(4.0, 0.5, velocity)).params
    np.testing.assert_allclose(p.initial_velocity, velocity, atol=1e-6)
    assert p.stiffness == pytest.approx(16.0, rel=1e-6)


def test_an_exponential_is_one_pd_mode_found_from_the_grid() -> None:
    y = np.exp(-2.0 * T)[:, None] * ERROR + TARGET
    kp, _ = integral_guess(T, y)
    assert kp <= 0  # no usable first guess: the search starts from the grid
    fit = PDModel().fit(T, y)
    assert fit.score < 1e-12
    assert np.min(np.abs(np.array(fit.params.poles) + 2.0)) < 1e-6


def test_the_critically_damped_option_fits_one_gain() -> None:
    own = PDModel(critically_damped=True).fit(T, noisy(response(4.0, 1.0), 1e-3))
    assert own.params.critically_damped and own.params.damping_ratio == pytest.approx(1.0)
    assert own.params.stiffness == pytest.approx(16.0, rel=0.01)
    assert own.params.damping == pytest.approx(2 * np.sqrt(own.params.stiffness), rel=1e-12)
    under = response(4.0, 0.3)
    assert PDModel(critically_damped=True).fit(T, under).score > 1e-3
    assert PDModel().fit(T, under).score < 1e-12


@pytest.mark.parametrize("scheme", sorted(SCHEMES))
@pytest.mark.parametrize("dt", [0.001, 0.005])
def test_controller_gains_of_a_discrete_controller_are_exact(scheme, dt) -> None:
    kp, kd = 100.0, 20.0
    y = simulate(kp, kd, dt, scheme, T[-1])[:: round(DT / dt)]
    p = PDModel(scheme=scheme).fit(T, y, period=dt).params
    assert p.controller_stiffness == pytest.approx(kp, rel=1e-6)
    assert p.controller_damping == pytest.approx(kd, rel=1e-6)
    assert p.dt == dt and p.scheme == scheme
    assert abs(p.stiffness / kp - 1) > 0.005  # the continuous gains are biased by ~Kd dt / 2


@pytest.mark.parametrize("scheme", sorted(SCHEMES))
@pytest.mark.parametrize(("kp", "kd"), [(1.0, 0.5), (100.0, 2.0), (100.0, 20.0), (25.0, 40.0)])
def test_discrete_and_continuous_gains_are_inverse(scheme, kp, kd) -> None:
    continuous = continuous_gains(kp, kd, 0.005, scheme)
    assert continuous is not None
    assert discrete_gains(*continuous, 0.005, scheme) == pytest.approx((kp, kd), rel=1e-9)
    assert continuous_gains(kp, 1.0 / 0.005, 0.005, "semi_implicit") is None


def test_bic_prefers_the_exponential_model_on_an_exponential_trajectory() -> None:
    y = noisy(np.exp(-2.0 * T)[:, None] * ERROR + TARGET, 1e-3)
    fits = [ExponentialModel().fit(T, y), PDModel().fit(T, y)]
    evidence = compare_evidence(fits)
    assert evidence.best_model == "exponential"
    assert evidence.parameter_counts == (7, 11)
    assert evidence.bic[1] - evidence.bic[0] > 10


@pytest.mark.parametrize(("omega", "zeta"), [(3.0, 0.3), (10.0, 1.6)])
def test_bic_prefers_the_pd_model_on_a_pd_trajectory(omega, zeta) -> None:
    y = noisy(response(omega, zeta), 1e-3)
    evidence = compare_evidence([ExponentialModel().fit(T, y), PDModel().fit(T, y)])
    assert evidence.best_model == "pd"
    assert evidence.weights[1] > 0.99 and evidence.weights.sum() == pytest.approx(1.0)


def test_parameter_counts_follow_the_model() -> None:
    y = response(2.0, 1.0)
    assert parameter_count(PDModel(critically_damped=True).fit(T, y)) == 10
    assert parameter_count(PDModel().fit(T, y[:, :1])) == 5
    other = Fit("other", ExponentialModel().fit(T, y).params, y, 0.0, 0.0)
    with pytest.raises(TaskrecError, match="unknown parameter count"):
        parameter_count(other)
    other.extra["parameter_count"] = 4
    assert parameter_count(other) == 4
    with pytest.raises(TaskrecError, match="different trajectories"):
        compare_evidence([PDModel().fit(T, y), PDModel().fit(T[:-1], y[:-1])])


def test_bad_trajectories_are_refused() -> None:
    model = PDModel()
    with pytest.raises(TaskrecError, match="too few samples"):
        model.fit(T[:5], response(1.0, 1.0)[:5])
    with pytest.raises(TaskrecError, match="NaN"):
        model.fit(T, np.full((len(T), 3), np.nan))
    with pytest.raises(TaskrecError, match="do not match"):
        model.fit(T, response(1.0, 1.0)[:-1])
    with pytest.raises(TaskrecError, match="unknown integration scheme"):
        PDModel(scheme="rk4")
    with pytest.raises(TaskrecError, match="no fits"):
        compare_evidence([])
