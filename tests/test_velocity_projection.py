"""Joint velocities from samples, the noise estimate, and the batched null-space projections."""

from __future__ import annotations

import numpy as np
import pytest

import taskrec
from taskrec.control.examples import example_stack
from taskrec.errors import MotionError
from taskrec.motion import Motion
from taskrec.recognition import projection as proj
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


@pytest.mark.parametrize("deficient", [False, True])
def test_recursive_projector_matches_the_literal_formula(deficient: bool, monkeypatch) -> None:
    """Full-rank constraints (the QR path) and constraints whose rank varies in time (a joint
    limit's row is zero where the joint is not at it: the SVD path)."""
    rng = np.random.default_rng(0)
    samples, nv = 4, 9
    constraints = rng.normal(size=(samples, 2, nv))
    if deficient:
        constraints[1:3, 1] = 0.0
    monkeypatch.setattr(proj, "TIME_BLOCK", 3)  # the QR path in two blocks
    jac1, jac2 = rng.normal(size=(samples, 3, nv)), rng.normal(size=(samples, 2, nv))
    basis = proj.initial_basis(constraints, nv, samples)
    for jac in (jac1, jac2):
        basis = proj.reduce(basis, proj.row_space(jac, basis))
    for k in range(samples):
        projector = np.eye(nv)
        for jac in (constraints[k], jac1[k], jac2[k]):
            jp = jac @ projector
            projector = projector - np.linalg.pinv(jp) @ jp
        z = basis.matrix()[k]
        np.testing.assert_allclose(z @ z.T, projector, atol=1e-10)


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
    start = proj.initial_basis(None, nv, 1)
    basis = proj.reduce(start, proj.row_space(jac, start))
    assert np.linalg.matrix_rank(basis.matrix()[0], tol=1e-9) == nv - 1


def test_row_space_from_the_gram_matrix_matches_the_svd() -> None:
    """The eigendecomposition path (and its SVD fallback for ill-conditioned samples) gives the
    SVD's singular values and the same row-space projector, rank-deficient samples included."""
    rng = np.random.default_rng(3)
    samples, m, nv = 60, 3, 8
    jac = rng.normal(size=(samples, m, nv))
    jac[:20, 2] = 2.0 * jac[:20, 0]  # rank 2
    jac[20:40, 2] = jac[20:40, 0] + 1e-5 * rng.normal(size=(20, nv))  # ill-conditioned
    basis = proj.initial_basis(rng.normal(size=(samples, 2, nv)), nv, samples)
    space = proj.row_space(jac, basis)
    u, s, vt = np.linalg.svd(jac @ basis.matrix(), full_matrices=False)
    keep = s > proj.RANK_TOLERANCE * np.maximum(1.0, s[:, :1])
    np.testing.assert_allclose(space.values[keep], s[keep], rtol=1e-9)
    scale = np.broadcast_to(np.maximum(1.0, s[:, :1]), s.shape)
    assert np.all(space.values[~keep] <= proj.RANK_TOLERANCE * scale[~keep])
    for k in range(samples):
        rows = vt[k][keep[k]]
        np.testing.assert_allclose(space.rows[k].T @ space.rows[k], rows.T @ rows, atol=1e-9)
        left = u[k][:, keep[k]]
        got = space.left[k]
        np.testing.assert_allclose(got @ got.T, left @ left.T, atol=1e-9)
    assert np.all(np.linalg.norm(space.rows[:20, 2], axis=1) == 0.0)


def test_deciding_on_a_subsample_gives_the_full_rate_result(talos: taskrec.Robot) -> None:
    """The decision grid (every 50 ms) against every sample, on a noisy two-task reach."""
    from taskrec.control.simulate import EncoderNoise, add_encoder_noise
    from taskrec.recognition.settings import RecognitionSettings

    scenario = taskrec.load_stack_file(example_stack("paper_reach_task.yaml"))
    clean = taskrec.simulate(talos, scenario.q0, scenario.stack, scenario.dt, 3.0)
    motion = add_encoder_noise(talos, clean, EncoderNoise(joints=1e-4, free_flyer=0.0, seed=4))
    feet = ["left_foot", "right_foot"]
    grid = taskrec.recognize(talos, motion, feet)
    full = taskrec.recognize(talos, motion, feet, settings=RecognitionSettings(decision_step=0))
    assert grid.info["decision_samples"] < full.info["decision_samples"] == len(motion)
    assert [t.name for t in grid.tasks] == [t.name for t in full.tasks]
    for a, b in zip(grid.moving, full.moving, strict=True):
        assert a.gain == pytest.approx(b.gain, rel=5e-3)
        np.testing.assert_allclose(a.target, b.target, atol=2e-4)


@pytest.mark.parametrize("block", [1024, 3])
def test_shares_of_several_tasks_equal_their_explained_energies(block: int, monkeypatch) -> None:
    """The batched Gram-matrix shares give what each task's row space removes, and the noise
    it would remove, for tasks of several sizes, rank-deficient ones included, below a task
    already selected and with noise that varies in time."""
    rng = np.random.default_rng(5)
    samples, nv = 7, 9
    v, weights = rng.normal(size=(samples, nv)), rng.uniform(0.05, 0.2, size=samples)
    sigma_v = rng.uniform(0.1, 1.0, size=(samples, nv))
    basis = proj.initial_basis(rng.normal(size=(samples, 2, nv)), nv, samples)
    basis = proj.reduce(basis, proj.row_space(rng.normal(size=(samples, 2, nv)), basis))
    jacobians = [rng.normal(size=(samples, m, nv)) for m in (3, 1, 3, 6, 2)]
    jacobians[2][:, 2] = jacobians[2][:, 0] - jacobians[2][:, 1]  # rank 2
    u = proj.coordinates(basis, v)
    monkeypatch.setattr(proj, "TIME_BLOCK", block)  # one block, or several
    gains, noises = proj.shares(weights, basis, u, jacobians, sigma_v)
    for jac, gain, noise in zip(jacobians, gains, noises, strict=True):
        space = proj.row_space(jac, basis)
        expected_gain, expected_noise = proj.explained(weights, basis, u, space, sigma_v)
        assert gain == pytest.approx(expected_gain, rel=1e-9)
        assert noise == pytest.approx(expected_noise, rel=1e-9)
        after = proj.energy(weights, proj.coordinates(proj.reduce(basis, space), v))
        assert gain == pytest.approx(proj.energy(weights, u) - after, rel=1e-9)
        through = space.rows @ basis.base.transpose(0, 2, 1)  # the noise from its definition: V Zᵀ
        assert noise == pytest.approx(
            np.sum(weights * np.sum(through**2 * sigma_v[:, None] ** 2, axis=(1, 2)))
        )
    z = basis.matrix()  # the remaining noise, trace(diag(σ²) Z Zᵀ), from the explicit basis
    power = np.sum(z**2 * sigma_v[:, :, None] ** 2, axis=(1, 2))
    np.testing.assert_allclose(proj.noise_power(basis, sigma_v), power, rtol=1e-10)


def test_realized_share_is_the_damped_projector_of_the_singular_values() -> None:
    """The controller-law test's ``R = U diag(σ d(σ)) Uᵀ``: the identity where every singular
    value is above the damping threshold, and the damped form elsewhere (small and
    rank-deficient samples), as computed from the SVD of ``J Z``."""
    from taskrec.control.controller import SolverSettings, damped_inverse_singular_values
    from taskrec.recognition.evidence import _realized

    rng = np.random.default_rng(6)
    samples, m, r = 30, 3, 7
    product = rng.normal(size=(samples, m, r))
    product[:10, 2] *= 0.03  # a singular value below the threshold of 0.1: damped
    product[10:15, 2] = product[10:15, 0]  # rank 2
    control = SolverSettings()
    realized, exact = _realized(product, control)
    u, s, _ = np.linalg.svd(product, full_matrices=False)
    keep = s > proj.RANK_TOLERANCE * np.maximum(1.0, s[:, :1])
    rho = np.where(
        keep, s * damped_inverse_singular_values(s, control.damping, control.damping_threshold), 0
    )
    expected = (u * rho[:, None, :]) @ u.transpose(0, 2, 1)
    np.testing.assert_allclose(realized, expected, atol=1e-9)
    assert not np.any(exact[:15]) and np.count_nonzero(exact[15:]) >= 10
    np.testing.assert_array_equal(
        realized[exact], np.broadcast_to(np.eye(m), realized[exact].shape)
    )


@pytest.mark.parametrize("m", [1, 2, 3, 6])
def test_adjugate_over_determinant_is_the_inverse(m: int) -> None:
    rng = np.random.default_rng(m)
    a = rng.normal(size=(5, 4, m, m + 2))
    gram = a @ a.transpose(0, 1, 3, 2)
    adj, det = proj.adjugate(gram)
    np.testing.assert_allclose(det, np.linalg.det(gram), rtol=1e-10)
    np.testing.assert_allclose(adj / det[..., None, None], np.linalg.inv(gram), rtol=1e-8)
    bound = proj.smallest_eigenvalue_bound(gram, det)
    assert np.all(bound <= np.linalg.eigvalsh(gram)[..., 0] * (1 + 1e-12))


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
