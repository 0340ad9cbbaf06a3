"""Explained energies, one task or many at once (:mod:`taskrec.recognition.energy_shares`)."""

from __future__ import annotations

import numpy as np
import pytest

from taskrec.recognition import energy_shares as es
from taskrec.recognition import projection as proj


def test_explained_energy_is_what_the_projection_removes() -> None:
    rng = np.random.default_rng(1)
    samples, nv = 6, 8
    v, weights = rng.normal(size=(samples, nv)), np.full(samples, 0.1)
    basis = proj.initial_basis(rng.normal(size=(samples, 2, nv)), nv, samples)
    jac = rng.normal(size=(samples, 3, nv))
    u = proj.coordinates(basis, v)
    space = proj.row_space(jac, basis)
    gained, noise = es.explained(weights, basis, u, space, np.full(nv, 0.5))
    after = proj.energy(weights, proj.coordinates(proj.reduce(basis, space), v))
    assert gained == pytest.approx(proj.energy(weights, u) - after)
    # Noise of σ per coordinate in 3 of the 6 free directions: 3 σ² per sample.
    assert noise == pytest.approx(np.sum(weights) * 3 * 0.25)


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
    monkeypatch.setattr(es, "TIME_BLOCK", block)  # one block, or several
    gains, noises = es.shares(weights, basis, u, jacobians, sigma_v)
    for jac, gain, noise in zip(jacobians, gains, noises, strict=True):
        space = proj.row_space(jac, basis)
        expected_gain, expected_noise = es.explained(weights, basis, u, space, sigma_v)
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


@pytest.mark.parametrize("m", [1, 2, 3, 6])
def test_adjugate_over_determinant_is_the_inverse(m: int) -> None:
    rng = np.random.default_rng(m)
    a = rng.normal(size=(5, 4, m, m + 2))
    gram = a @ a.transpose(0, 1, 3, 2)
    adj, det = es.adjugate(gram)
    np.testing.assert_allclose(det, np.linalg.det(gram), rtol=1e-10)
    np.testing.assert_allclose(adj / det[..., None, None], np.linalg.inv(gram), rtol=1e-8)
    bound = es.smallest_eigenvalue_bound(gram, det)
    assert np.all(bound <= np.linalg.eigvalsh(gram)[..., 0] * (1 + 1e-12))
