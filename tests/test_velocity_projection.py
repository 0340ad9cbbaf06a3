"""Joint velocities from samples, the noise estimate, and the batched null-space projections."""

from __future__ import annotations

import numpy as np
import pytest

import taskrec
from taskrec import projection as proj
from taskrec.cli import example_stack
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


def test_recursive_projector_matches_the_literal_formula() -> None:
    rng = np.random.default_rng(0)
    samples, nv = 4, 9
    constraints = rng.normal(size=(samples, 2, nv))
    jac1, jac2 = rng.normal(size=(samples, 3, nv)), rng.normal(size=(samples, 2, nv))
    basis = proj.initial_basis(constraints, nv, samples)
    for jac in (jac1, jac2):
        basis = proj.reduce(basis, proj.row_space(jac, basis))
    for k in range(samples):
        projector = np.eye(nv)
        for jac in (constraints[k], jac1[k], jac2[k]):
            jp = jac @ projector
            projector = projector - np.linalg.pinv(jp) @ jp
        np.testing.assert_allclose(basis[k] @ basis[k].T, projector, atol=1e-10)


def test_explained_energy_is_what_the_projection_removes() -> None:
    rng = np.random.default_rng(1)
    samples, nv = 6, 8
    v, weights = rng.normal(size=(samples, nv)), np.full(samples, 0.1)
    basis = proj.initial_basis(rng.normal(size=(samples, 2, nv)), nv, samples)
    jac = rng.normal(size=(samples, 3, nv))
    u = proj.coordinates(basis, v)
    space = proj.row_space(jac, basis)
    gained, noise = proj.explained(weights, basis, u, space, np.full(nv, 0.5))
    after = proj.energy(weights, proj.coordinates(proj.reduce(basis, space), v))
    assert gained == pytest.approx(proj.energy(weights, u) - after)
    # Noise of σ per coordinate in 3 of the 6 free directions: 3 σ² per sample.
    assert noise == pytest.approx(np.sum(weights) * 3 * 0.25)


def test_a_rank_deficient_row_space_keeps_the_null_space() -> None:
    rng = np.random.default_rng(2)
    nv = 5
    row = rng.normal(size=(1, 1, nv))
    jac = np.concatenate([row, 2 * row], axis=1)  # two identical directions
    basis = proj.reduce(proj.initial_basis(None, nv, 1), proj.row_space(jac, np.eye(nv)[None]))
    assert np.linalg.matrix_rank(basis[0], tol=1e-9) == nv - 1
