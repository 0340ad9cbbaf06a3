"""Candidate switches: the break statistic of the joint velocity and its peaks."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.stats import chi2

import taskrec
from taskrec.sequence.switches import break_statistic, candidate_switches, change_basis, threshold

STACKS = Path(taskrec.__file__).parent / "data" / "stacks"
FEET = ["left_foot", "right_foot"]


def test_change_basis_is_orthonormal_and_blind_to_a_single_line() -> None:
    q = change_basis(6)
    np.testing.assert_allclose(q.T @ q, np.eye(2), atol=1e-12)
    x = np.arange(12.0)
    np.testing.assert_allclose(q.T @ (3.0 - 0.7 * x), 0.0, atol=1e-12)
    kink = np.where(x < 6, 0.0, x - 5.0)
    assert np.linalg.norm(q.T @ kink) > 1.0


def test_break_statistic_is_chi2_under_forward_difference_noise() -> None:
    rng = np.random.default_rng(0)
    sigma, dt = 1e-3, 0.005
    q = sigma * rng.standard_normal((20001, 3))
    v = np.diff(q, axis=0) / dt
    stat = break_statistic(v, np.full(3, np.sqrt(2) * sigma / dt), 8)
    inner = stat.value[8:-8]
    # Mean of a χ² with 6 degrees of freedom, to sampling error; without the lag-one
    # correction it would be off by the filters' response to differenced noise.
    assert abs(inner.mean() - 6.0) < 0.15
    assert np.mean(inner > chi2.isf(1e-3, 6)) < 3e-3


def test_candidates_are_placed_at_a_kink_of_the_velocity() -> None:
    t = np.arange(600) * 0.005
    v = np.column_stack([np.where(t < 1.5, 0.2, 0.2 + 3.0 * (t - 1.5)), np.zeros_like(t)])
    sigma = np.full(2, 1e-3)
    coarse, fine = break_statistic(v, sigma, 12), break_statistic(v, sigma, 4)
    peaks = candidate_switches(coarse, fine, 60)
    assert t[peaks].tolist() == [1.5]
    assert threshold(coarse) >= chi2.isf(1e-6, 4)
