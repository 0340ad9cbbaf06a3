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
