"""The numerics of the transition model's HMM: the Gaussian emission density, and hmmlearn's
decoder set up with given parameters (hmmlearn is an optional dependency, imported when a model
is decoded: ``pip install 'taskrec[sequence]'``)."""

from __future__ import annotations

from typing import Any

import numpy as np

from taskrec.errors import TaskrecError


def log_gaussian(x: np.ndarray, means: np.ndarray, variances: np.ndarray) -> np.ndarray:
    """``log N(x_k; μ_i, diag σ²_i)`` for every row ``k`` of ``x`` (shape ``(n, d)``) and
    state ``i`` (``means``, ``variances``: shape ``(m, d)``); shape ``(n, m)``."""
    diff = x[:, None, :] - means[None, :, :]
    return -0.5 * np.sum(diff**2 / variances[None] + np.log(2 * np.pi * variances[None]), axis=2)


def hmmlearn_model(
    start: np.ndarray,
    transitions: np.ndarray,
    means: np.ndarray,
    variances: np.ndarray,
    outlier: float,
    outlier_std: float,
) -> Any:
    """The hmmlearn model with these parameters (nothing left to initialize or re-estimate):
    a ``GaussianHMM`` (diagonal covariances), or with ``outlier > 0`` a ``GMMHMM`` whose two
    components per state are the Gaussian (weight ``1 - outlier``) and the broad one (standard
    deviation ``outlier_std`` on every coordinate). Shapes: ``start`` ``(n,)``, ``transitions``
    ``(n, n)``, ``means`` and ``variances`` ``(n, d)``."""
    gmm_hmm, gaussian_hmm = _hmmlearn()
    n, d = means.shape
    model: Any
    if outlier == 0:
        model = gaussian_hmm(n_components=n, covariance_type="diag", init_params="", params="")
        model.means_ = means.copy()
        model.covars_ = variances.copy()
    else:
        model = gmm_hmm(n_components=n, n_mix=2, covariance_type="diag", init_params="", params="")
        model.weights_ = np.tile([1.0 - outlier, outlier], (n, 1))
        model.means_ = np.stack([means, means], axis=1)
        model.covars_ = np.stack([variances, np.full_like(variances, outlier_std**2)], axis=1)
    model.n_features = d
    model.startprob_ = start.copy()
    model.transmat_ = transitions.copy()
    return model


def _hmmlearn() -> tuple[Any, Any]:
    """hmmlearn's ``GMMHMM`` and ``GaussianHMM`` classes, or a one-line error naming the
    optional dependency."""
    try:
        from hmmlearn.hmm import GMMHMM, GaussianHMM
    except ImportError:
        raise TaskrecError(
            "decoding a transition model needs hmmlearn: pip install 'taskrec[sequence]'"
        ) from None
    return GMMHMM, GaussianHMM
