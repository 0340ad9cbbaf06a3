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


def test_features_are_smoothed_like_the_velocities_once_per_window() -> None:
    from dataclasses import replace

    from _synthetic import constant, problem
    from scipy.signal import savgol_filter

    from taskrec.velocity import SMOOTHING_ORDER

    base = problem(constant([1.0, 0.5]))
    values = np.cumsum(np.random.default_rng(0).normal(size=(50, 3)), axis=0)
    assert base.smoothed(values) is values  # window 1: not smoothed
    windowed = replace(base, window=7)
    smoothed = windowed.smoothed(values)
    expected = savgol_filter(values, 7, SMOOTHING_ORDER, axis=0, mode="interp")
    np.testing.assert_allclose(smoothed, expected, rtol=0, atol=1e-12)
    assert windowed.smoothed(values) is smoothed  # the controller-law test asks many times
    assert replace(windowed, window=9).smoothed(values) is not smoothed


def test_a_law_test_is_kept_per_series_null_space_and_law() -> None:
    """Asked again for the same series, null space and law, the controller-law test is the one
    computed, and read-only; another law, another null space or a problem copied with other
    settings compute it anew."""
    from dataclasses import replace

    import pytest
    from _synthetic import DT, SAMPLES, problem

    from taskrec.control.controller import SolverSettings
    from taskrec.recognition.candidates import Candidate
    from taskrec.recognition.features import FeatureSeries
    from taskrec.recognition.law import consistency

    t = np.arange(SAMPLES) * DT
    values = (np.exp(-4.0 * t) - 1.0)[:, None]  # a joint's error decaying at 4 /s
    v = np.zeros((SAMPLES, 2))
    v[:, 0] = -4.0 * np.exp(-4.0 * t)
    jacobians = np.broadcast_to(np.array([[1.0, 0.0]]), (SAMPLES, 1, 2)).copy()
    series = FeatureSeries(
        Candidate("posture", "posture:a", joints=("a",)), values, jacobians, [0.0]
    )
    prob = problem(v)
    first = consistency(prob, series, prob.basis0)
    assert consistency(prob, series, prob.basis0) is first
    assert first.consistent and abs(first.gain - 4.0) < 0.05
    with pytest.raises(ValueError):
        first.final[0] = 1.0
    damped = consistency(prob, series, prob.basis0, SolverSettings(damping=0.3))
    assert damped is not first
    other = proj.NullSpace(prob.basis0.base, prob.basis0.rows)
    assert consistency(prob, series, other) is not first
    stricter = replace(prob, settings=replace(prob.settings, significance=1e-9))
    assert consistency(stricter, series, stricter.basis0) is not first
