"""The batched null-space projections (:mod:`taskrec.recognition.projection`)."""

from __future__ import annotations

import numpy as np
import pytest

from taskrec.recognition import projection as proj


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
