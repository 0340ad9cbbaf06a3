"""Joint velocities of a recorded motion, and the encoder noise they carry.

Recognition needs ``q̇(t)`` in the model's tangent space (``nv`` entries: a free flyer's body
twist, then one entry per joint). It is read from the configuration samples:

* ``v_k = pin.difference(q_k, q_{k+1}) / (t_{k+1} - t_k)``, the forward difference on the
  configuration manifold. It is exact for a motion integrated by our simulator
  (``q_{k+1} = q_k ⊕ v_k Δt``) and is associated with the sample ``q_k``, where the controller
  computed it.
* Encoder noise of standard deviation ``σ`` becomes velocity noise ``√2 σ / Δt`` (0.28 rad/s for
  σ = 1e-3 rad at 200 Hz, more than most of the motion), so the velocities are smoothed with a
  Savitzky–Golay filter (order 2) whose window is the shortest that brings the predicted noise
  energy below :data:`NOISE_ENERGY_SHARE` of the motion's own energy. Noise-free motions keep
  the exact differences (window 1).
* A long window also bends the motion: a quadratic fitted over a second of a task that
  converges in a fifth of one (the first half-window, where the filter extrapolates, is where
  the motion is fastest). Recognition models the noise left after smoothing, not that bias: it
  stays in the motion as if some task had made it. So the window is then shortened until the
  smoothed velocities, integrated, give back the measured configurations as closely as noise
  alone allows (:func:`distortion`): what they miss beyond that is the filter's bias.
* The noise is estimated per velocity coordinate from the data themselves: the median absolute
  fourth difference of the tangent-space trajectory (the forward differences integrated, as
  ``pin.difference(q_0, q_k)`` over a few samples: :func:`differences_noise`). A fourth
  difference multiplies white noise by ``√70`` and a smooth motion by ``(Δt)^4`` times its fourth
  derivative, so the estimate sees the encoder noise and hardly the motion.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from scipy.signal import savgol_coeffs, savgol_filter

from taskrec.errors import MotionError
from taskrec.motion import Motion
from taskrec.robot import Robot

#: Largest predicted share of the motion's velocity energy that noise may keep after smoothing.
NOISE_ENERGY_SHARE = 0.01
#: Order of the Savitzky–Golay smoothing polynomial.
SMOOTHING_ORDER = 2
#: The shortest smoothing window [samples]; a distortion is measured against it, its bias being
#: negligible next to its noise.
SHORTEST_WINDOW = SMOOTHING_ORDER + 3
#: Standard deviations of the noise-only statistic beyond which a window distorts the motion.
DISTORTION_SIGNIFICANCE = 3.0
#: Unit white-noise records drawn to calibrate the distortion statistic (seeded: repeatable).
CALIBRATION_DRAWS = 64
#: 1.4826 · MAD estimates a Gaussian's σ; a fourth difference has variance 70 σ².
_MAD_TO_SIGMA = 1.4826 / np.sqrt(70.0)


@dataclass
class JointVelocity:
    """Joint velocities of a motion and what is known of their noise.

    Attributes:
        v: Velocities, shape ``(T, nv)`` [rad/s, m/s], row ``k`` at configuration ``q_k``.
        sigma_q: Estimated encoder noise per velocity coordinate, shape ``(nv,)`` [rad, m].
        sigma_v: Noise left on each velocity coordinate after smoothing, shape ``(T, nv)``
            (larger in the first and last half-window, where the filter extrapolates).
        window: Savitzky–Golay window in samples (1: no smoothing).
        weights: Integration weights ``Δt_k`` [s], shape ``(T,)``, so ``∫ f dt ≈ Σ w_k f_k``.
        period: The motion's sampling period [s] (median), also when the rows are a subsample
            (:func:`on_grid`).
    """

    v: np.ndarray
    sigma_q: np.ndarray
    sigma_v: np.ndarray
    window: int
    weights: np.ndarray
    period: float


def forward_differences(robot: Robot, t: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Forward-difference velocities on the manifold, shape ``(T, nv)`` (last row repeated)."""
    model = robot.model
    v = np.empty((len(q), robot.nv))
    for k in range(len(q) - 1):
        v[k] = pin.difference(model, q[k], q[k + 1]) / (t[k + 1] - t[k])
    v[-1] = v[-2]
    return v


def differences_noise(t: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Encoder noise σ per velocity coordinate, shape ``(nv,)``, from forward differences ``v``
    (``(T, nv)``, last row repeated) at times ``t``: :func:`estimate_noise` of the tangent-space
    trajectory ``x_k = Σ_{j<k} v_j Δt_j`` (whose fourth differences are those of
    ``pin.difference(q_0, q_k)`` up to the curvature of the configuration space over four
    samples), computed as the third differences of the steps ``v_k Δt_k`` since
    ``x_{k+1} - x_k`` is that step (no trajectory is formed: long motions stay cheap)."""
    if len(v) < 5:
        return np.zeros(v.shape[1])
    steps = v[:-1] * np.diff(t)[:, None]
    return _mad_sigma(np.diff(steps, n=3, axis=0))


def estimate_noise(x: np.ndarray) -> np.ndarray:
    """Encoder noise σ per coordinate of a tangent-space trajectory ``x`` (``(T, n)``)."""
    if len(x) < 5:
        return np.zeros(x.shape[1])
    return _mad_sigma(np.diff(x, n=4, axis=0))


def _mad_sigma(fourth: np.ndarray) -> np.ndarray:
    """σ of white noise from its fourth differences (``(T, n)``), by their median absolute
    deviation."""
    deviation = fourth - np.median(fourth, axis=0)
    np.abs(deviation, out=deviation)
    return _MAD_TO_SIGMA * np.median(deviation, axis=0)


@functools.lru_cache(maxsize=4096)
def _velocity_noise_gain(window: int, dt: float, pos: int | None = None) -> float:
    """Standard deviation of the smoothed forward-difference velocity per unit encoder noise
    [1/s]: the norm of the combined filter ``savgol ∗ [1, -1] / Δt``, for the sample at
    position ``pos`` of the window (its centre when None; the ends of a record use the
    polynomial fitted on the first or last window, evaluated off-centre)."""
    if window <= 1:
        return float(np.sqrt(2.0) / dt)
    coeffs = savgol_coeffs(window, SMOOTHING_ORDER, pos=pos, use="dot")
    combined = np.convolve(coeffs, [1.0, -1.0])
    return float(np.linalg.norm(combined) / dt)


def _noise_gains(window: int, dt: float, samples: int) -> np.ndarray:
    """:func:`_velocity_noise_gain` of every sample of a record of ``samples``, shape ``(T,)``."""
    gains = np.full(samples, _velocity_noise_gain(window, dt))
    half = window // 2
    if window > 1 and samples >= window:
        for k in range(half):
            gains[k] = _velocity_noise_gain(window, dt, pos=k)
            gains[samples - 1 - k] = _velocity_noise_gain(window, dt, pos=window - 1 - k)
    return gains


def joint_velocities(robot: Robot, motion: Motion, window: int | None = None) -> JointVelocity:
    """Joint velocities of ``motion`` (see the module doc), smoothed as its noise requires.

    Args:
        robot: The robot the motion is for (its configurations match ``robot.nq``).
        motion: The motion, at least 8 samples.
        window: Force a Savitzky–Golay window (odd, samples); chosen from the noise when None.
    """
    t, q = motion.t, motion.q
    if len(t) < 8:
        raise MotionError(f"too few samples to estimate velocities: {len(t)} (at least 8)")
    dt = float(np.median(np.diff(t)))
    v = forward_differences(robot, t, q)
    sigma_q = differences_noise(t, v)
    if window is None:
        window = smoothing_window(v, sigma_q, dt)
    if window > 1:
        v = savgol_filter(v, window, SMOOTHING_ORDER, axis=0, mode="interp")
    sigma_v = _noise_gains(window, dt, len(t))[:, None] * sigma_q[None, :]
    weights = np.diff(t, append=t[-1] + (t[-1] - t[-2]))
    return JointVelocity(v, sigma_q, sigma_v, int(window), weights, dt)


def smoothing_window(v: np.ndarray, sigma_q: np.ndarray, dt: float) -> int:
    """The Savitzky–Golay window [samples] for raw forward-difference velocities ``v``
    (``(T, nv)``) of encoder noise ``sigma_q`` (``(nv,)``) at period ``dt`` [s]: the
    :func:`noise_window`, shortened while it distorts the motion (:func:`undistorted_window`)."""
    return undistorted_window(v, sigma_q, dt, noise_window(v, sigma_q, dt))


def noise_window(v: np.ndarray, sigma_q: np.ndarray, dt: float) -> int:
    """The shortest Savitzky–Golay window [samples] whose predicted noise energy on ``v`` (as
    :func:`smoothing_window`) is under :data:`NOISE_ENERGY_SHARE` of the motion's."""
    energy = float(np.mean(np.sum(v**2, axis=1)))
    return _choose_window(sigma_q, energy, dt, len(v))


def undistorted_window(v: np.ndarray, sigma_q: np.ndarray, dt: float, window: int) -> int:
    """The longest window up to ``window`` [samples] that does not distort the raw
    forward-difference velocities ``v`` (``(T, nv)``, period ``dt`` [s]) of encoder noise
    ``sigma_q`` (``(nv,)`` [rad]): shortened by about a tenth at a time while
    :func:`distortion` is positive (module doc)."""
    if window <= SHORTEST_WINDOW:
        return window
    steps = v * dt
    reference = _drift(steps, SHORTEST_WINDOW)
    while window > SHORTEST_WINDOW and _distortion(steps, sigma_q, window, reference) > 0.0:
        window = max(SHORTEST_WINDOW, window - 2 * max(1, round(window / 20)))
    return window


def distortion(steps: np.ndarray, sigma_q: np.ndarray, window: int) -> float:
    """How far the ``window``'s smoothing of ``steps`` misses the configurations beyond noise
    [rad²], less :data:`DISTORTION_SIGNIFICANCE` standard deviations of the noise-only
    statistic: > 0 when it distorts the motion. ``steps`` are the raw forward differences times
    the period (``(T, nv)`` [rad], last row repeated) of encoder noise ``sigma_q`` (``(nv,)``).

    The statistic is ``R(w) - r R(w₀)``: ``R`` sums the squared drift of the integrated
    smoothed velocities from the integrated raw ones (the measured configurations, up to the
    first) [rad²], ``w₀`` is :data:`SHORTEST_WINDOW`, and ``r`` is the ratio of the two sums
    for white noise, so the statistic has mean 0 when the smoothing only removes noise, whatever
    the noise's level (no estimate of it enters but its spread, ``Σσ⁴``). Both are calibrated
    on unit white noise (:func:`_noise_statistic`)."""
    return _distortion(steps, sigma_q, window, _drift(steps, SHORTEST_WINDOW))


def _distortion(steps: np.ndarray, sigma_q: np.ndarray, window: int, reference: float) -> float:
    """:func:`distortion`, given ``reference``, the drift ``R(w₀)`` of ``steps``."""
    ratio, spread = _noise_statistic(window, len(steps))
    excess = _drift(steps, window) - ratio * reference
    return excess - DISTORTION_SIGNIFICANCE * spread * float(np.sqrt(np.sum(sigma_q**4)))


def _drift(steps: np.ndarray, window: int) -> float:
    """``R(window)`` of :func:`distortion` [rad²]: :func:`_drifts` summed over coordinates."""
    return float(np.sum(_drifts(steps, window)))


@functools.lru_cache(maxsize=256)
def _noise_statistic(window: int, samples: int) -> tuple[float, float]:
    """``(r, s)`` for a record of ``samples`` at ``window``: ``r`` the ratio of the mean drifts
    ``R(window) / R(w₀)`` of unit white noise, ``s`` the standard deviation of
    ``R(window) - r R(w₀)`` for one coordinate of unit noise (:func:`distortion`), over
    :data:`CALIBRATION_DRAWS` seeded records."""
    rng = np.random.default_rng(samples * 1000 + window)
    noise = rng.standard_normal((samples, CALIBRATION_DRAWS))
    steps = np.vstack([np.diff(noise, axis=0), np.zeros((1, CALIBRATION_DRAWS))])
    steps[-1] = steps[-2]
    long, short = _drifts(steps, window), _drifts(steps, SHORTEST_WINDOW)
    ratio = float(np.mean(long) / np.mean(short))
    return ratio, float(np.std(long - ratio * short))


def _drifts(steps: np.ndarray, window: int) -> np.ndarray:
    """Per coordinate of ``steps`` (``(T, n)``, last row repeated), the summed squares of the
    integral of their smoothing's error, each column's mean removed (the integral's constant is
    free), shape ``(n,)``."""
    smoothed = savgol_filter(steps, window, SMOOTHING_ORDER, axis=0, mode="interp")
    drift = np.cumsum(smoothed[:-1] - steps[:-1], axis=0)
    drift -= drift.mean(axis=0)
    return np.sum(drift**2, axis=0)


def _choose_window(sigma_q: np.ndarray, energy: float, dt: float, samples: int) -> int:
    """Shortest odd window whose predicted noise energy is under the allowed share."""
    noise_power = float(np.sum(sigma_q**2))
    # The raw differences carry noise_power · 2/Δt²; what is left is the motion's own energy.
    own = max(energy - noise_power * _velocity_noise_gain(1, dt) ** 2, 0.0)
    largest = max(3, min(samples // 4, 201))
    window = 1
    while window <= largest:
        noise = noise_power * _velocity_noise_gain(window, dt) ** 2
        if noise <= NOISE_ENERGY_SHARE * own:
            return window
        window = window + 2 if window > 1 else SHORTEST_WINDOW
    return largest if largest % 2 else largest - 1


#: Fewest samples a decision grid keeps (when the motion has them): enough for the fits.
MIN_DECISION_SAMPLES = 40


def decision_grid(samples: int, dt: float, step: float) -> np.ndarray:
    """Indices of the samples recognition decides on: every ``round(step / dt)``-th of
    ``samples`` taken every ``dt`` seconds, from the first (all of them when ``step <= dt``),
    keeping at least :data:`MIN_DECISION_SAMPLES`."""
    stride = max(1, round(step / dt)) if step > 0 else 1
    stride = max(1, min(stride, samples // MIN_DECISION_SAMPLES))
    return np.arange(0, samples, stride)


def on_grid(velocity: JointVelocity, grid: np.ndarray) -> JointVelocity:
    """``velocity`` at the samples ``grid`` (increasing indices, the first one 0): each grid
    sample stands for the samples up to the next one, so its weight is their summed ``Δt`` and
    energies stay time integrals; the smoothing window is counted in grid samples (odd)."""
    weights = np.add.reduceat(velocity.weights, grid)
    stride = int(grid[1] - grid[0]) if len(grid) > 1 else 1
    window = max(1, round(velocity.window / stride))
    window = window if window % 2 else window + 1
    return JointVelocity(
        velocity.v[grid], velocity.sigma_q, velocity.sigma_v[grid], window, weights, velocity.period
    )
