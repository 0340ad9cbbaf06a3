"""The Flash–Hogan minimum-jerk reach (Flash & Hogan, 1985), with one timing for all coordinates.

.. math:: x(t) = x_0 + (x_f - x_0)\\,φ(τ), \\quad φ(τ) = 10τ^3 - 15τ^4 + 6τ^5, \\quad
          τ = \\operatorname{clip}((t - t_0) / D, 0, 1),

the movement of least integrated squared jerk from rest at ``x0`` to rest at ``xf`` in time ``D``
(:func:`taskrec.models.minimum_jerk.minimum_jerk_profile`). Its peak speed is
``1.875 |xf - x0| / D`` at ``t0 + D/2``.

**Fit (variable projection).** For given ``(t0, D)`` the trajectory is linear in the vectors
``x0`` and ``xf``: ``y ≈ [1 - φ, φ] [x0; xf]``, solved by linear least squares for all
coordinates at once. Only ``(t0, log D)`` are searched, by bounded trust-region least squares
(:func:`scipy.optimize.least_squares`) on the projected residual, from the first guess of
:func:`taskrec.models.minimum_jerk.estimate_reach`; when the misfit stays above the noise level
(:data:`taskrec.models.minimum_jerk.NOISE_MARGIN`), also from the same onset with the duration
scaled by each of the other :data:`DURATION_STARTS`, keeping the best. The profile is twice
continuously differentiable at ``τ = 0`` and ``τ = 1``, so the residual is smooth in ``(t0, D)``
despite the clipping. The onset is not searched before the first sample (a reach starts at
rest); the end may fall after the last sample.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares

from taskrec.models.base import Fit, ReachGuess, ReachParams, TemporalModel, fit_quality
from taskrec.models.minimum_jerk import (
    NOISE_MARGIN,
    PEAK_SPEED_FACTOR,
    check_reach,
    estimate_reach,
    minimum_jerk_position,
    minimum_jerk_profile,
)
from taskrec.velocity import estimate_noise

#: Factors applied to the guessed duration to start the search from.
DURATION_STARTS = (1.0, 0.6, 1.6)


def _solve_endpoints(
    t: np.ndarray, y: np.ndarray, onset: float, duration: float
) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares ``(x0, xf)`` (each ``(m,)``) for the timing ``(onset, duration)`` [s].

    With ``y ≈ x0 + (xf - x0) φ``: ``xf - x0 = Σ(φ - φ̄)(y - ȳ) / Σ(φ - φ̄)²`` and
    ``x0 = ȳ - (xf - x0) φ̄`` (no motion when ``φ`` is constant over the record).
    """
    phi = minimum_jerk_position((t - onset) / duration)
    centered = phi - phi.mean()
    spread = float(centered @ centered)
    y_mean = y.mean(axis=0)
    delta = centered @ (y - y_mean) / spread if spread > 0 else np.zeros_like(y_mean)
    start = y_mean - delta * phi.mean()
    return start, start + delta


def evaluate(
    t: np.ndarray, onset: float, duration: float, start: np.ndarray, end: np.ndarray
) -> np.ndarray:
    """Position, velocity, acceleration and jerk at times ``t``, shape ``(T, 4, m)``."""
    derivatives = np.stack(minimum_jerk_profile((t - onset) / duration), axis=1)  # (T, 4)
    derivatives[:, 1:] /= duration ** np.arange(1, 4)
    kinematics = derivatives[:, :, None] * (end - start)[None, None, :]
    kinematics[:, 0, :] += start
    return kinematics


class FlashHoganModel(TemporalModel):
    """``x(t) = x0 + (xf - x0) φ((t - t0)/D)``, one timing for every coordinate.

    The fit's ``params``: ``t0`` (onset [s] from the first sample), ``duration`` (``D`` [s]),
    ``start`` and ``end`` (``x0``, ``xf``, shape ``(m,)``), ``peak_velocity`` (``1.875 (xf-x0)/D``,
    shape ``(m,)``), ``peak_speed`` (its norm), ``peak_velocity_time`` (``t0 + D/2``) and
    ``first_guess``, in a :class:`~taskrec.models.base.ReachParams`. ``extra`` holds ``velocity``,
    ``acceleration`` and ``jerk`` at the samples (``(T, m)``).
    """

    name = "flash_hogan"

    def fit(self, t: np.ndarray, y: np.ndarray, period: float | None = None) -> Fit:
        t, y = check_reach(t, y)
        guess = estimate_reach(t, y)
        onset, duration, evaluations = self._search_timing(t, y, guess.onset, guess.duration)
        start, end = _solve_endpoints(t, y, onset, duration)
        kinematics = evaluate(t, onset, duration, start, end)
        fitted = kinematics[:, 0, :]
        rms, score = fit_quality(y, fitted)
        peak_velocity = PEAK_SPEED_FACTOR * (end - start) / duration
        params = ReachParams(
            t0=onset,
            duration=duration,
            start=start,
            end=end,
            peak_velocity=peak_velocity,
            peak_velocity_time=onset + 0.5 * duration,
            peak_speed=float(np.linalg.norm(peak_velocity)),
            first_guess=ReachGuess(guess.onset, guess.duration),
        )
        extra = {
            "velocity": kinematics[:, 1, :],
            "acceleration": kinematics[:, 2, :],
            "jerk": kinematics[:, 3, :],
        }
        return Fit(self.name, params, fitted, rms, score, evaluations, extra)

    @staticmethod
    def _search_timing(
        t: np.ndarray, y: np.ndarray, onset: float, duration: float
    ) -> tuple[float, float, int]:
        """Best ``(t0, D)`` and the number of residual evaluations."""
        span = float(t[-1] - t[0])
        shortest = float(np.min(np.diff(t)))
        lower = np.array([t[0], np.log(shortest)])
        upper = np.array([t[-1], np.log(4.0 * span + duration)])

        evaluations = 0

        def residual(theta: np.ndarray) -> np.ndarray:
            nonlocal evaluations
            evaluations += 1
            d = float(np.exp(theta[1]))
            start, end = _solve_endpoints(t, y, theta[0], d)
            phi = minimum_jerk_position((t - theta[0]) / d)
            return (y - start - phi[:, None] * (end - start)).ravel()

        best: tuple[float, np.ndarray] | None = None
        margin = 1e-9 * (upper - lower)
        noise = float(np.sqrt(np.sum(estimate_noise(y) ** 2)))
        for factor in DURATION_STARTS:
            theta0 = np.array([onset, np.log(factor * duration)])
            theta0 = np.clip(theta0, lower + margin, upper - margin)
            result = least_squares(residual, theta0, bounds=(lower, upper), x_scale="jac")
            if best is None or result.cost < best[0]:
                best = (float(result.cost), result.x)
            if np.sqrt(2.0 * result.cost / len(t)) <= NOISE_MARGIN * noise:
                break  # the misfit is at the noise level: no other start can do much better
        assert best is not None
        theta = best[1]
        return float(theta[0]), float(np.exp(theta[1])), evaluations
