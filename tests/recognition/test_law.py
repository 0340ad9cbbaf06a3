"""The controller-law test (:mod:`taskrec.recognition.law`)."""

from __future__ import annotations

import numpy as np

from taskrec.recognition import projection as proj


def test_realized_share_is_the_damped_projector_of_the_singular_values() -> None:
    """The controller-law test's ``R = U diag(σ d(σ)) Uᵀ``: the identity where every singular
    value is above the damping threshold, and the damped form elsewhere (small and
    rank-deficient samples), as computed from the SVD of ``J Z``."""
    from taskrec.control.controller import SolverSettings, damped_inverse_singular_values
    from taskrec.recognition.law import realized_projector

    rng = np.random.default_rng(6)
    samples, m, r = 30, 3, 7
    product = rng.normal(size=(samples, m, r))
    product[:10, 2] *= 0.03  # a singular value below the threshold of 0.1: damped
    product[10:15, 2] = product[10:15, 0]  # rank 2
    control = SolverSettings()
    realized, exact = realized_projector(product, control)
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
