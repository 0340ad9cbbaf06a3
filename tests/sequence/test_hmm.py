"""The HMM's numerics: the diagonal Gaussian density and hmmlearn's model with set parameters."""

from __future__ import annotations

import numpy as np
from scipy.stats import multivariate_normal

from taskrec.sequence.hmm import hmmlearn_model, log_gaussian


def test_log_gaussian_is_the_diagonal_normal_log_density() -> None:
    x = np.array([[0.1, -0.3], [2.0, 0.5], [0.0, 0.0]])
    means = np.array([[0.0, 0.0], [1.0, 1.0]])
    variances = np.array([[0.5, 2.0], [0.1, 0.3]])
    got = log_gaussian(x, means, variances)
    assert got.shape == (3, 2)
    for i in range(2):
        expected = multivariate_normal(means[i], np.diag(variances[i])).logpdf(x)
        np.testing.assert_allclose(got[:, i], expected, rtol=1e-12)


def test_hmmlearn_models_carry_the_parameters_as_given() -> None:
    start = np.array([0.6, 0.4])
    transitions = np.array([[0.9, 0.1], [0.2, 0.8]])
    means = np.array([[0.0, 1.0], [2.0, 3.0]])
    variances = np.array([[0.1, 0.2], [0.3, 0.4]])
    plain = hmmlearn_model(start, transitions, means, variances, 0.0, 0.3)
    np.testing.assert_array_equal(plain.means_, means)
    np.testing.assert_array_equal(plain.transmat_, transitions)
    mixed = hmmlearn_model(start, transitions, means, variances, 0.05, 0.3)
    np.testing.assert_allclose(mixed.weights_, [[0.95, 0.05], [0.95, 0.05]])
    np.testing.assert_allclose(mixed.covars_[:, 1], np.full((2, 2), 0.09))
    np.testing.assert_array_equal(mixed.startprob_, start)
    _, states = mixed.decode(np.array([[0.0, 1.0], [2.1, 2.9], [2.0, 3.0]]))
    assert states.tolist() == [0, 1, 1]
