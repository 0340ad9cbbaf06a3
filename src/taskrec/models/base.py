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


@dataclass(frozen=True)
class FitParams:
    """What a temporal model's fit says, one subclass per model (their fields name the units)."""


@dataclass(frozen=True)
class ReachGuess:
    """The first guess a point-to-point fit started from: onset and duration [s]."""

    t0: float
    duration: float


@dataclass(frozen=True)
class ReachParams(FitParams):
    """A point-to-point (minimum-jerk) movement: when it starts, how long it takes, where it
    goes. Scalars, or one value per axis (shape ``(m,)``) for a model fitted axis by axis.

    Attributes:
        t0: Onset [s] from the trajectory's first sample.
        duration: Movement duration [s].
        start: Position before the movement, shape ``(m,)`` (the trajectory's units).
        end: Position after it, shape ``(m,)``.
        peak_velocity: Largest velocity (units/s): per axis, or a scalar along the movement.
        peak_velocity_time: When it is reached [s].
        peak_speed: Largest speed ``‖ẏ‖`` (units/s).
        first_guess: Onset and duration the fit started from.
    """

    t0: float | np.ndarray
    duration: float | np.ndarray
    start: np.ndarray
    end: np.ndarray
    peak_velocity: float | np.ndarray
    peak_velocity_time: float | np.ndarray
    peak_speed: float
    first_guess: ReachGuess

    def span(self) -> tuple[float, float]:
        """``(onset, duration)`` [s] of the whole movement: per-axis fits give one onset and one
        duration per axis, and the movement runs from the earliest onset to the latest end."""
        onsets = np.atleast_1d(np.asarray(self.t0, dtype=float))
        durations = np.atleast_1d(np.asarray(self.duration, dtype=float))
        onset = float(onsets.min())
        return onset, float(np.max(onsets + durations)) - onset


@dataclass
class Fit:
    """The result of fitting a temporal model to a trajectory.

    Attributes:
        model: Name of the model (``"exponential"``, ...).
        params: The model's parameters (units of the trajectory and seconds), typed per model
            (:class:`~taskrec.models.exponential.ExponentialParams`, :class:`ReachParams`, ...).
        fitted: The model's trajectory at the sample times, shape ``(T, m)``.
        residual_rms: Root mean square of ``y - fitted`` over all samples and components, in
            the trajectory's units.
        score: ``Σ‖y - fitted‖² / Σ‖y - ȳ‖²`` (``1 - R²``): 0 for a perfect fit, about 1 when the
            model explains nothing; dimensionless, so comparable across tasks.
        evaluations: Number of residual evaluations the optimizer needed.
    """

    model: str
    params: FitParams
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
