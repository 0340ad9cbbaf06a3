"""Choosing between temporal models of different sizes by the Bayesian information criterion.

A model with more parameters fits at least as well; BIC charges each parameter ``log n``:

.. math:: \\mathrm{BIC} = n \\log(\\mathrm{RSS} / n) + k \\log n,

with ``n`` the number of scalar observations (samples × components), ``RSS`` the residual sum of
squares of the fit and ``k`` its number of fitted parameters (:func:`parameter_count`), linear
ones included. The lowest BIC wins; ``exp(-ΔBIC / 2)``, normalized, approximates the posterior
probability of each model under equal priors and independent Gaussian noise of equal variance on
every component. The criterion assumes noise: on noise-free data every exact fit has
``RSS ≈ 0`` and the comparison only reflects rounding.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from taskrec.errors import TaskrecError
from taskrec.models.base import Fit

#: Number of fitted parameters of each model, from its fit and the number of components ``m``.
#: Exponential: rate, ``x1``, ``x3``; PD: ``(Kp, Kd)`` (``Kp`` alone when critically damped),
#: ``y0``, ``v0``, ``x3``; Flash–Hogan: onset, duration, ``x0``, ``xf``; jerk stages per
#: profile: onset, three durations, ``K1``, start (``"axis"``: one profile per component;
#: ``"direction"``: one profile, a unit direction and an offset off its line).
PARAMETER_COUNTS: dict[str, Callable[[Fit, int], int]] = {
    "exponential": lambda fit, m: 1 + 2 * m,
    "pd": lambda fit, m: (1 if getattr(fit.params, "critically_damped", False) else 2) + 3 * m,
    "flash_hogan": lambda fit, m: 2 + 2 * m,
    "jerk_stages": lambda fit, m: (
        6 * m if getattr(fit.params, "mode", "axis") == "axis" else 4 + 2 * m
    ),
}


def parameter_count(fit: Fit) -> int:
    """Number of parameters ``fit`` adjusted to the trajectory (see :data:`PARAMETER_COUNTS`);
    ``fit.extra["parameter_count"]`` overrides it, and is required for other models."""
    if "parameter_count" in fit.extra:
        return int(fit.extra["parameter_count"])
    count = PARAMETER_COUNTS.get(fit.model)
    if count is None:
        raise TaskrecError(
            f"unknown parameter count of model '{fit.model}' "
            f"(known: {', '.join(PARAMETER_COUNTS)}; or set extra['parameter_count'])"
        )
    m = fit.fitted.shape[1] if fit.fitted.ndim == 2 else 1
    return count(fit, m)


@dataclass(frozen=True)
class Evidence:
    """BIC comparison of fits of one trajectory, in the order given.

    Attributes:
        models: Model name of each fit.
        parameter_counts: ``k`` of each fit.
        bic: BIC of each fit, shape ``(F,)`` (dimensionless; only differences matter).
        weights: ``exp(-ΔBIC/2)`` normalized to sum 1, shape ``(F,)``.
        best: Index of the fit of lowest BIC.
        samples: ``n``, the number of scalar observations.
    """

    models: tuple[str, ...]
    parameter_counts: tuple[int, ...]
    bic: np.ndarray
    weights: np.ndarray
    best: int
    samples: int

    @property
    def best_model(self) -> str:
        """Name of the model of lowest BIC."""
        return self.models[self.best]


def bic(fit: Fit, samples: int | None = None) -> float:
    """``n log(RSS/n) + k log n`` of ``fit``; ``n`` is ``samples`` (by default the number of
    values fitted, ``fit.fitted.size``) and ``RSS = residual_rms² × fitted.size``."""
    n = int(fit.fitted.size if samples is None else samples)
    if n < 1:
        raise TaskrecError(f"BIC needs at least one observation, got {n}")
    rss = max(fit.residual_rms**2 * fit.fitted.size, np.finfo(float).tiny)
    return float(n * np.log(rss / n) + parameter_count(fit) * np.log(n))


def compare_evidence(fits: Sequence[Fit], samples: int | None = None) -> Evidence:
    """Compare fits of the same trajectory (same ``fitted`` shape) by BIC.

    Args:
        fits: At least one fit, each of a model :func:`parameter_count` knows.
        samples: Number of scalar observations ``n``; by default ``fitted.size`` (``T × m``).
    """
    if not fits:
        raise TaskrecError("no fits to compare")
    shapes = {f.fitted.shape for f in fits}
    if len(shapes) != 1:
        raise TaskrecError(f"fits of different trajectories cannot be compared: {sorted(shapes)}")
    n = int(fits[0].fitted.size if samples is None else samples)
    scores = np.array([bic(f, n) for f in fits])
    relative = np.exp(-0.5 * (scores - scores.min()))
    return Evidence(
        models=tuple(f.model for f in fits),
        parameter_counts=tuple(parameter_count(f) for f in fits),
        bic=scores,
        weights=relative / relative.sum(),
        best=int(np.argmin(scores)),
        samples=n,
    )
