"""The interface every temporal model follows, and the fit result they all return.

A temporal model explains a task's feature trajectory ``y(t)`` (``T × m``) by a few parameters.
Recognition compares models' fits across tasks of different units and sizes through
:attr:`Fit.score`, the unexplained share of the trajectory's variation (``1 - R²``).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from taskrec.errors import TaskrecError


@dataclass
class Fit:
    """The result of fitting a temporal model to a trajectory.

    Attributes:
        model: Name of the model (``"exponential"``, ...).
        params: The model's parameters (units of the trajectory and seconds).
        fitted: The model's trajectory at the sample times, shape ``(T, m)``.
        residual_rms: Root mean square of ``y - fitted`` over all samples and components, in
            the trajectory's units.
        score: ``Σ‖y - fitted‖² / Σ‖y - ȳ‖²`` (``1 - R²``): 0 for a perfect fit, about 1 when the
            model explains nothing; dimensionless, so comparable across tasks.
        evaluations: Number of residual evaluations the optimizer needed.
    """

    model: str
    params: dict[str, Any]
    fitted: np.ndarray
    residual_rms: float
    score: float
    evaluations: int = 0
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def r2(self) -> float:
        """Coefficient of determination ``1 - score``."""
        return 1.0 - self.score


class TemporalModel(ABC):
    """A parametric model of a task trajectory. Implement :meth:`fit` to add one."""

    name: str

    @abstractmethod
    def fit(self, t: np.ndarray, y: np.ndarray, period: float | None = None) -> Fit:
        """Fit the model to ``y`` (shape ``(T, m)`` or ``(T,)``) sampled at times ``t`` [s];
        ``period`` is the sampling period of the controller that produced it [s] (the median
        spacing of ``t`` when None; ``t`` may be a subsample of the controller's instants)."""


def check_trajectory(
    t: np.ndarray, y: np.ndarray, min_samples: int
) -> tuple[np.ndarray, np.ndarray]:
    """Return ``t`` (``(T,)``, starting at 0) and ``y`` (``(T, m)``), or raise a clear error."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if y.ndim == 1:
        y = y[:, None]
    if t.ndim != 1 or y.ndim != 2 or len(t) != len(y):
        raise TaskrecError(f"trajectory shapes do not match: t {t.shape}, y {y.shape}")
    if len(t) < min_samples:
        raise TaskrecError(f"too few samples to fit: {len(t)} (at least {min_samples} needed)")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(y))):
        raise TaskrecError("trajectory contains NaN or infinite values")
    if np.any(np.diff(t) <= 0):
        raise TaskrecError("trajectory times are not strictly increasing")
    return t - t[0], y


def fit_quality(y: np.ndarray, fitted: np.ndarray) -> tuple[float, float]:
    """``(residual_rms, score)`` of a fitted trajectory (see :class:`Fit`)."""
    residual = y - fitted
    energy = float(np.sum(residual**2))
    variation = float(np.sum((y - y.mean(axis=0)) ** 2))
    score = energy / variation if variation > 0 else (0.0 if energy == 0 else np.inf)
    return float(np.sqrt(energy / residual.size)), score
