"""Joint velocities from samples and the noise estimate (:mod:`taskrec.velocity`)."""

from __future__ import annotations

import numpy as np
import pytest

import taskrec
from taskrec.control.examples import example_stack
from taskrec.errors import MotionError
from taskrec.motion import Motion
from taskrec.velocity import NOISE_ENERGY_SHARE, joint_velocities


@pytest.fixture(scope="module")
def reach(talos: taskrec.Robot) -> tuple[Motion, np.ndarray]:
    """The paper's reach and the joint velocities the controller commanded at each step."""
    scenario = taskrec.load_stack_file(example_stack("paper_reach_task.yaml"))
    motion = taskrec.simulate(talos, scenario.q0, scenario.stack, scenario.dt, 1.0)
    commanded = np.array([scenario.stack.velocity(q, scenario.dt) for q in motion.q[:-1]])
    return motion, commanded


def test_noise_free_velocities_are_the_commanded_ones(
    talos: taskrec.Robot, reach: tuple[Motion, np.ndarray]
) -> None:
    motion, commanded = reach
    velocity = joint_velocities(talos, motion)
    assert velocity.window == 1
    np.testing.assert_allclose(velocity.v[:-1], commanded, atol=1e-9)
    assert np.max(velocity.sigma_q) < 1e-5


@pytest.mark.parametrize("sigma", [1e-4, 1e-3])
def test_noise_is_estimated_and_smoothed_away(
    talos: taskrec.Robot, reach: tuple[Motion, np.ndarray], sigma: float
) -> None:
    motion, commanded = reach
    noisy = taskrec.add_encoder_noise(talos, motion, taskrec.EncoderNoise(joints=sigma, seed=7))
    velocity = joint_velocities(talos, noisy)
    assert np.median(velocity.sigma_q[6:]) == pytest.approx(sigma, rel=0.15)
    assert velocity.window > 1
    error = velocity.v[:-1] - commanded
    # The noise left is a small share of the motion's energy (the raw differences' noise is not).
    own = np.mean(np.sum(commanded**2, axis=1))
    left = np.mean(np.sum(error[20:-20] ** 2, axis=1))
    raw = talos.nv * 2 * (sigma / motion.dt) ** 2
    assert left < 2 * NOISE_ENERGY_SHARE * own < raw
    # The predicted residual noise matches the actual one within a factor 2.
    predicted = np.median(velocity.sigma_v[20:-20, 6:])
    actual = np.median(np.sqrt(np.mean(error[20:-20, 6:] ** 2, axis=0)))
    assert 0.5 < actual / predicted < 2.0
    # At the first sample the filter extrapolates: more noise, and predicted so.
    assert velocity.sigma_v[0, 6] > 1.5 * velocity.sigma_v[len(error) // 2, 6]
    edge = np.sqrt(np.mean(error[0, 6:] ** 2))
    assert 0.5 < edge / np.median(velocity.sigma_v[0, 6:]) < 2.0


def test_too_few_samples_for_velocities(talos: taskrec.Robot) -> None:
    q = np.tile(talos.posture(), (5, 1))
    with pytest.raises(MotionError, match="too few samples"):
        joint_velocities(talos, Motion(np.arange(5) * 0.01, q, "talos", talos.joint_names))


def test_noise_from_differences_is_that_of_the_integrated_trajectory() -> None:
    """The encoder noise read from the forward differences' third differences equals the one
    read from the fourth differences of the trajectory they integrate to (uneven times)."""
    from taskrec.velocity import differences_noise, estimate_noise

    rng = np.random.default_rng(7)
    t = np.cumsum(rng.uniform(0.004, 0.006, size=400))
    v = rng.normal(size=(400, 5)) * np.array([1.0, 0.1, 2.0, 0.5, 0.01])
    steps = v[:-1] * np.diff(t)[:, None]
    trajectory = np.vstack([np.zeros((1, 5)), np.cumsum(steps, axis=0)])
    np.testing.assert_allclose(differences_noise(t, v), estimate_noise(trajectory), rtol=1e-9)


def _fast_start(sigma: float, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """A small motion that converges in a fifth of a second, as a task does from a standing
    start (6 of 30 coordinates, 4 s at 200 Hz, encoder noise ``sigma``): raw forward-difference
    velocities, their noise estimate, the exact velocities, the period."""
    from taskrec.velocity import differences_noise

    rng = np.random.default_rng(seed)
    dt, t = 0.005, np.arange(800) * 0.005
    amplitudes = np.zeros(30)
    amplitudes[:6] = rng.uniform(0.05, 0.1, size=6)  # [rad]; the other joints stay still
    exact_q = amplitudes * (1.0 - np.exp(-7.0 * t))[:, None]
    q = exact_q + sigma * rng.standard_normal(exact_q.shape)
    v = np.vstack([np.diff(q, axis=0) / dt, np.zeros((1, 30))])
    v[-1] = v[-2]
    exact = np.vstack([np.diff(exact_q, axis=0) / dt, np.zeros((1, 30))])
    return v, differences_noise(t, v), exact, dt


def _error(v: np.ndarray, exact: np.ndarray, window: int) -> float:
    """Squared error of ``v`` smoothed with ``window`` against the exact velocities."""
    from scipy.signal import savgol_filter

    smoothed = savgol_filter(v, window, 2, axis=0, mode="interp")
    return float(np.sum((smoothed[:-1] - exact[:-1]) ** 2))


def test_a_window_that_bends_a_fast_start_is_shortened() -> None:
    """At σ = 1e-3 the noise alone asks for a second-long window; a quadratic over it misses
    the first fifth of a second, where the motion is fastest. The window is shortened, and the
    velocities come closer to the exact ones."""
    from taskrec.velocity import noise_window, smoothing_window

    v, sigma_q, exact, dt = _fast_start(1e-3, seed=4)
    long, chosen = noise_window(v, sigma_q, dt), smoothing_window(v, sigma_q, dt)
    assert long >= 151 and chosen < 0.8 * long

    assert _error(v, exact, chosen) < 0.75 * _error(v, exact, long)


@pytest.mark.parametrize("seed", range(5))
def test_a_window_that_only_removes_noise_is_kept(seed: int) -> None:
    """A motion of constant acceleration, which the quadratic filter reproduces exactly: the
    window the noise asks for is kept (what the smoothing removes is noise alone)."""
    from taskrec.velocity import differences_noise, noise_window, smoothing_window

    rng = np.random.default_rng(seed)
    dt, t = 0.005, np.arange(800) * 0.005
    q = 0.002 * t[:, None] ** 2 * rng.uniform(0.5, 1.0, size=30) + 1e-3 * rng.standard_normal(
        (800, 30)
    )
    v = np.vstack([np.diff(q, axis=0) / dt, np.zeros((1, 30))])
    v[-1] = v[-2]
    sigma_q = differences_noise(t, v)
    assert noise_window(v, sigma_q, dt) > 5
    assert smoothing_window(v, sigma_q, dt) == noise_window(v, sigma_q, dt)


@pytest.mark.parametrize("seed", range(6))
def test_a_shortened_window_never_brings_the_velocities_further(seed: int) -> None:
    """Over draws of the fast start (not one picked): the window is never lengthened, and when
    it is shortened the velocities come closer to the exact ones."""
    from taskrec.velocity import noise_window, smoothing_window

    v, sigma_q, exact, dt = _fast_start(1e-3, seed=seed)
    long, chosen = noise_window(v, sigma_q, dt), smoothing_window(v, sigma_q, dt)
    assert chosen <= long

    assert chosen == long or _error(v, exact, chosen) < _error(v, exact, long)
