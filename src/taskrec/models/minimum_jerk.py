"""What the two minimum-jerk models of a reach share (section V.A of Hak, Mansard & Stasse, 2010).

A human point-to-point movement starts at rest at ``x0``, ends at rest at ``xf`` and, following
Flash & Hogan (1985), minimizes the integrated squared jerk, which gives the normalized profile

.. math:: φ(τ) = 10 τ^3 - 15 τ^4 + 6 τ^5, \\qquad τ = (t - t_0) / D \\in [0, 1],

``x(t) = x0 + (xf - x0) φ(τ)``. Two models build on it:

* :class:`taskrec.models.flash_hogan.FlashHoganModel`: the profile itself;
* :class:`taskrec.models.jerk_stages.JerkStagesModel`: the paper's four-stage piecewise-constant
  jerk (eq. 10, 11).

This module holds the profile, the checks every reach must pass, and the first guess both fits
start from (:func:`estimate_reach`).

**First guess.** Differentiating noisy positions is unreliable (1 mm of noise at 100 Hz is 0.14 m/s
of velocity noise, a quarter of a typical reach's peak speed), so the onset and duration are read
from *positions*: the movement's progress ``p(t) = (y(t) - start)·u / |end - start|`` along the
unit vector ``u`` from the start plateau to the end plateau, and the times where it crosses 10 %,
50 % and 90 %. Each crossing time is estimated by *counting* the samples whose progress is below
the level (the time the record spends below it), which a monotone movement turns into the
crossing time exactly and which noise hardly moves (a noise spike changes one sample's count, not
the first crossing). On the Flash–Hogan profile these levels are reached at ``τ10 ≈ 0.2``,
``τ50 = 0.5`` and ``τ90 ≈ 0.8``, so ``D = (t90 - t10) / (τ90 - τ10)``, ``t0 = t50 - D/2``; the
peak velocity is at ``t50`` and worth ``1.875 |end - start| / D``. The start and end plateaus
are the mean positions before the onset and after ``t0 + D`` (the first and last samples when
there are none), re-estimated once with the refined timing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from taskrec.errors import TaskrecError
from taskrec.models.base import check_trajectory

#: Fewest samples a minimum-jerk fit accepts.
MIN_SAMPLES = 8
#: Peak speed of the Flash–Hogan profile in units of ``|xf - x0| / D`` (``φ'(1/2) = 15/8``).
PEAK_SPEED_FACTOR = 1.875
#: Progress levels whose crossing times give the first guess of onset and duration.
PROGRESS_LEVELS = (0.1, 0.5, 0.9)
#: Relative size below which a trajectory's extent counts as no motion at all.
STILL_TOLERANCE = 1e-12
#: A fit whose root-mean-square misfit is within this factor of the noise estimated from the data
#: (:func:`taskrec.velocity.estimate_noise`, per coordinate) is at the noise level: the fits try
#: their other starting points only when the first one ends above it.
NOISE_MARGIN = 1.5


def minimum_jerk_profile(tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The Flash–Hogan profile ``φ`` and its first three derivatives in ``τ``.

    Args:
        tau: Normalized times, any shape; values outside ``[0, 1]`` are clipped (rest before
            the onset and after the end, where the derivatives are 0).

    Returns:
        ``(φ, φ', φ'', φ''')``: ``10τ³ - 15τ⁴ + 6τ⁵``, ``30τ² - 60τ³ + 30τ⁴``,
        ``60τ - 180τ² + 120τ³``, ``60 - 360τ + 360τ²``; multiply the ``k``-th derivative by
        ``(xf - x0) / D^k`` for the derivative in time.
    """
    tau = np.asarray(tau, dtype=float)
    inside = (tau >= 0.0) & (tau <= 1.0)
    s = np.clip(tau, 0.0, 1.0)
    position = minimum_jerk_position(s)
    velocity = 30.0 * s**2 * (1.0 - s) ** 2
    acceleration = np.where(inside, 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s), 0.0)
    jerk = np.where(inside, 60.0 - 360.0 * s + 360.0 * s**2, 0.0)
    return position, velocity, acceleration, jerk


def minimum_jerk_position(tau: np.ndarray) -> np.ndarray:
    """The Flash–Hogan profile ``φ(τ) = 10τ³ - 15τ⁴ + 6τ⁵`` alone, ``τ`` clipped to [0, 1]."""
    s = np.clip(tau, 0.0, 1.0)
    return s**3 * (10.0 + s * (-15.0 + 6.0 * s))


def _profile_time(level: float) -> float:
    """Normalized time ``τ`` at which the Flash–Hogan profile reaches ``level`` ∈ (0, 1)."""
    return float(brentq(lambda s: float(minimum_jerk_position(s)) - level, 0.0, 1.0))


_LEVEL_TIMES = tuple(_profile_time(level) for level in PROGRESS_LEVELS)


@dataclass(frozen=True)
class ReachEstimate:
    """First guess of a reach, read from positions (see the module documentation).

    Attributes:
        onset: Onset time ``t0`` [s] from the first sample (never before it).
        duration: Movement duration ``D`` [s].
        start: Start plateau, shape ``(m,)``.
        end: End plateau, shape ``(m,)``.
        direction: Unit vector from start to end, shape ``(m,)``.
        amplitude: ``|end - start|`` (trajectory units).
    """

    onset: float
    duration: float
    start: np.ndarray
    end: np.ndarray
    direction: np.ndarray
    amplitude: float

    @property
    def peak_time(self) -> float:
        """Time of the peak velocity [s] for a symmetric (Flash–Hogan) profile."""
        return self.onset + 0.5 * self.duration

    @property
    def peak_speed(self) -> float:
        """Peak speed of the Flash–Hogan profile with this amplitude and duration [units/s]."""
        return PEAK_SPEED_FACTOR * self.amplitude / self.duration


def check_reach(t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`check_trajectory` with :data:`MIN_SAMPLES`, refusing a trajectory that never moves."""
    t, y = check_trajectory(t, y, MIN_SAMPLES)
    extent = float(np.max(np.ptp(y, axis=0)))
    if extent <= STILL_TOLERANCE * max(1.0, float(np.max(np.abs(y)))):
        raise TaskrecError("trajectory does not move: a reach needs distinct start and end")
    return t, y


def _sample_durations(t: np.ndarray) -> np.ndarray:
    """Time each sample stands for [s], shape ``(T,)``: the interval to the next sample (the last
    sample repeats the last interval), so that the durations add up to the record's span plus
    one period."""
    steps = np.diff(t)
    return np.append(steps, steps[-1])


def _crossing_times(t: np.ndarray, progress: np.ndarray, levels: tuple[float, ...]) -> np.ndarray:
    """Times [s] at which a (noisy, roughly monotone) progress signal crosses each level: the
    first time plus the total duration of the samples below the level."""
    durations = _sample_durations(t)
    return np.array([t[0] + durations[progress < level].sum() for level in levels])


def _direction(start: np.ndarray, end: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, float]:
    """Unit vector and distance from ``start`` to ``end``; towards the sample farthest from the
    start when the plateaus coincide (a movement that comes back)."""
    delta = end - start
    amplitude = float(np.linalg.norm(delta))
    if amplitude <= STILL_TOLERANCE * max(1.0, float(np.max(np.abs(y)))):
        delta = y[np.argmax(np.linalg.norm(y - start, axis=1))] - start
        amplitude = float(np.linalg.norm(delta))
    return delta / amplitude, amplitude


def estimate_reach(t: np.ndarray, y: np.ndarray) -> ReachEstimate:
    """First guess of onset, duration, start and end of a reach (see the module documentation).

    Args:
        t: Times [s] from 0, shape ``(T,)``, strictly increasing.
        y: Trajectory, shape ``(T, m)``, that moves (see :func:`check_reach`).
    """
    edge = max(1, len(t) // 20)
    start, end = y[:edge].mean(axis=0), y[-edge:].mean(axis=0)
    span = float(t[-1] - t[0])
    shortest = 2.0 * float(np.median(np.diff(t)))
    tau10, _, tau90 = _LEVEL_TIMES
    for _ in range(2):
        direction, amplitude = _direction(start, end, y)
        progress = (y - start) @ direction / amplitude
        t10, t50, t90 = _crossing_times(t, progress, PROGRESS_LEVELS)
        duration = float(np.clip((t90 - t10) / (tau90 - tau10), shortest, 2.0 * span + shortest))
        onset = float(np.clip(t50 - 0.5 * duration, t[0], t[-1]))
        before, after = t < onset, t > onset + duration
        start = y[before].mean(axis=0) if before.any() else y[0]
        end = y[after].mean(axis=0) if after.any() else y[-1]
    direction, amplitude = _direction(start, end, y)
    return ReachEstimate(onset, duration, start, end, direction, amplitude)
