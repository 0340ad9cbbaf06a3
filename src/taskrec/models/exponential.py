"""The exponential-decay model of a robot task (eq. 5–9 of Hak, Mansard & Stasse, 2010).

Under the controller ``ė = -λ e`` an unhindered task's feature follows

.. math:: p(t) = x_1 e^{-x_2 t} + x_3

with one rate ``x2`` [1/s] per task and vectors ``x1`` (initial error) and ``x3`` (the target).

**First guess (eq. 7–9).** Three samples ``p1, p2, p3`` at steps ``k1 < k2 < k3`` satisfy
``(p3 - x3)^(k2-k1) (p1 - x3)^(k3-k2) = (p2 - x3)^(k3-k1)``, a polynomial in ``x3`` whose degree
is ``k3 - k1`` once the exponents are reduced by their common divisor. We take *equally spaced*
samples, ``k2 - k1 = k3 - k2``: the reduced exponents are 1 and 1 and the polynomial is of degree
one (the ``x3²`` terms cancel), so it stays low-order however far apart the samples are, and the
samples can be far apart (``k3`` where the motion has covered about 90 % of its extent), where the
noise matters least. Each "sample" is the mean of a short window of ``w`` samples starting at
``k``: every window mean of an exponential is the same exponential scaled by the same factor, so
eq. 7 holds exactly for window means, and averaging divides the noise by ``√w``. The polynomial is
solved numerically (``numpy.polynomial``) for each component; ``x2`` follows from eq. 8 and
``x1`` from eq. 9 (``t1 = 0``).

**Refinement (eq. 5).** Two least-squares methods are offered:

* ``"least_squares"``: all of ``(x2, x1, x3)`` by SciPy's trust-region least squares with the
  analytic Jacobian, from the first guess;
* ``"varpro"`` (variable projection): given ``x2`` the model is linear in ``(x1, x3)``, which are
  eliminated by a linear least-squares solve; only the scalar ``x2`` is searched (bounded Brent
  search on ``log x2`` around the first guess).

**Controller gain.** A controller sampled at period ``Δt`` multiplies the error by ``(1 - λΔt)``
per step, not by ``exp(-λΔt)``: the fitted rate ``x2`` corresponds to the gain
``λ = (1 - exp(-x2 Δt)) / Δt``, reported as ``gain``.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import gcd

import numpy as np
from numpy.polynomial import polynomial as P
from scipy.optimize import least_squares, minimize_scalar

from taskrec.errors import TaskrecError
from taskrec.models.base import Fit, FitParams, TemporalModel, check_trajectory, fit_quality

#: Fewest samples an exponential fit accepts (three windows of at least two samples).
MIN_SAMPLES = 6
METHODS = ("varpro", "least_squares")


def solve_offset(p1: float, p2: float, p3: float, k1: int, k2: int, k3: int) -> np.ndarray:
    """Real roots ``x3`` of eq. (7) for one component, samples at steps ``k1 < k2 < k3``.

    Solves ``(p3 - x)^a (p1 - x)^b - (p2 - x)^(a+b) = 0`` with ``a = (k2-k1)/g``,
    ``b = (k3-k2)/g`` and ``g`` their greatest common divisor, by the companion-matrix roots of
    the polynomial. Only roots for which ``p1, p2, p3`` decay monotonically towards ``x`` are
    returned (possibly none).
    """
    if not k1 < k2 < k3:
        raise TaskrecError("samples for the first guess must satisfy k1 < k2 < k3")
    g = gcd(k2 - k1, k3 - k2)
    a, b = (k2 - k1) // g, (k3 - k2) // g
    if a == b == 1:  # equally spaced: (p3 - x)(p1 - x) = (p2 - x)², linear in x
        curvature = p1 + p3 - 2.0 * p2
        if abs(curvature) <= 1e-14 * max(1.0, abs(p1), abs(p2), abs(p3)):
            return np.empty(0)
        return _decaying(p1, p2, p3, np.array([(p1 * p3 - p2 * p2) / curvature]))
    poly = P.polysub(
        P.polymul(P.polypow([p3, -1.0], a), P.polypow([p1, -1.0], b)),
        P.polypow([p2, -1.0], a + b),
    )
    poly = P.polytrim(poly, tol=1e-14 * max(1.0, float(np.abs(poly).max())))
    if len(poly) < 2:
        return np.empty(0)
    roots = P.polyroots(poly)
    real = roots[np.abs(roots.imag) <= 1e-9 * max(1.0, float(np.abs(roots).max()))].real
    return _decaying(p1, p2, p3, real)


def _decaying(p1: float, p2: float, p3: float, roots: np.ndarray) -> np.ndarray:
    """The ``roots`` towards which ``p1, p2, p3`` decay monotonically."""
    valid = []
    for x in roots:
        d1, d2, d3 = p1 - x, p2 - x, p3 - x
        if d1 != 0 and 0 < d2 / d1 < 1 and 0 < d3 / d1 < d2 / d1:
            valid.append(x)
    return np.array(valid)


def first_guess(t: np.ndarray, y: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """Analytic first guess ``(x2, x1, x3)`` from three equally spaced windows (see module doc).

    Args:
        t: Times [s] from 0, shape ``(T,)``, uniformly sampled.
        y: Trajectory, shape ``(T, m)``.
    """
    n = len(t)
    window = max(2, n // 50)
    smooth = np.cumsum(np.vstack([np.zeros(y.shape[1]), y]), axis=0)
    means = (smooth[window:] - smooth[:-window]) / window  # means[k] = mean of y[k:k+window]
    extent = np.linalg.norm(means - means[0], axis=1)
    reached = int(np.argmax(extent >= 0.9 * extent.max())) if extent.max() > 0 else len(means) - 1
    stride = max(1, min(reached // 2, (len(means) - 1) // 2))
    k1, k2, k3 = 0, stride, 2 * stride
    p1, p2, p3 = means[k1], means[k2], means[k3]
    span = t[k2] - t[k1]
    rates, weights, offsets = [], [], p3.copy()
    for d in range(y.shape[1]):
        roots = solve_offset(p1[d], p2[d], p3[d], k1, k2, k3)
        if roots.size == 0:
            continue
        x3 = roots[np.argmin(np.abs(roots - p3[d]))]
        offsets[d] = x3
        rates.append(-np.log((p2[d] - x3) / (p1[d] - x3)) / span)
        weights.append(abs(p1[d] - p3[d]))
    if rates:
        rate = float(np.average(rates, weights=weights))
    else:  # nothing decays: a rate that makes the motion end within the record
        rate = 3.0 / max(t[-1], 1e-9)
        offsets = y[-1].copy()
    # Window means carry the factor S = mean(exp(-x2 t)) over a window: x1 = (p1 - x3) / S.
    scale = float(np.mean(np.exp(-rate * t[:window])))
    return rate, (p1 - offsets) / scale, offsets


def _linear_solve(t: np.ndarray, y: np.ndarray, rate: float) -> tuple[np.ndarray, np.ndarray]:
    """Amplitude and offset of the best fit at ``rate``: the 2×2 normal equations of the basis
    ``(exp(-rate t), 1)``, or least squares when they are nearly singular (rate near 0)."""
    decay = np.exp(-rate * t)
    n, s1, s2 = float(len(t)), float(decay.sum()), float(decay @ decay)
    det = s2 * n - s1 * s1
    if det <= 1e-9 * s2 * n:
        basis = np.column_stack([decay, np.ones_like(t)])
        coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
        return coef[0], coef[1]
    dy, sy = decay @ y, y.sum(axis=0)
    return (n * dy - s1 * sy) / det, (s2 * sy - s1 * dy) / det


def _evaluate(t: np.ndarray, rate: float, amplitude: np.ndarray, offset: np.ndarray) -> np.ndarray:
    return np.exp(-rate * t)[:, None] * amplitude[None, :] + offset[None, :]


@dataclass(frozen=True)
class ExponentialParams(FitParams):
    """An exponential decay ``x1 exp(-x2 t) + x3`` and the controller gain it implies.

    Attributes:
        rate: ``x2`` [1/s], the continuous rate.
        amplitude: ``x1``, shape ``(m,)`` (the trajectory's units).
        target: ``x3``, shape ``(m,)``: the value the task converges to.
        gain: The discrete controller gain ``(1 - exp(-x2 dt)) / dt`` [1/s] at period ``dt``.
        dt: The controller's period [s] (by default the median sample spacing).
        first_guess: The analytic first guess of the rate (eq. 7-9) [1/s].
    """

    rate: float
    amplitude: np.ndarray
    target: np.ndarray
    gain: float
    dt: float
    first_guess: float


def discrete_gain(rate: float, period: float) -> float:
    """The gain ``λ = (1 - exp(-x2 Δt)) / Δt`` [1/s] of a discrete controller of period ``Δt``
    [s] whose error decays at the continuous rate ``x2`` [1/s] (``e_(k+1) = (1 - λ Δt) e_k``)."""
    return float((1.0 - np.exp(-rate * period)) / period)


def continuous_rate(gain: float, period: float) -> float | None:
    """The continuous decay rate ``x2 = -ln(1 - λ Δt) / Δt`` [1/s] of a discrete gain ``λ``
    [1/s] at period ``Δt`` [s]; None when ``λ Δt >= 1`` (no decay matches it)."""
    if gain * period >= 1.0:
        return None
    return float(-np.log1p(-gain * period) / period)


def gain_at_period(gain: float, period: float, other: float) -> float:
    """The discrete gain at period ``other`` [s] with the same continuous decay as ``gain``
    [1/s] at ``period`` [s] (``gain`` itself when the periods agree or no decay matches)."""
    if other == period:
        return gain
    rate = continuous_rate(gain, period)
    return gain if rate is None else discrete_gain(rate, other)


class ExponentialModel(TemporalModel):
    """``p(t) = x1 exp(-x2 t) + x3``, fitted by ``method`` (``"varpro"`` or
    ``"least_squares"``) from the analytic first guess.

    The fit's ``params`` are :class:`ExponentialParams`.
    """

    name = "exponential"

    def __init__(self, method: str = "varpro", max_rate: float | None = None) -> None:
        if method not in METHODS:
            raise TaskrecError(f"unknown fitting method '{method}' (known: {', '.join(METHODS)})")
        self.method = method
        self.max_rate = max_rate

    def fit(self, t: np.ndarray, y: np.ndarray, period: float | None = None) -> Fit:
        t, y = check_trajectory(t, y, MIN_SAMPLES)
        spacing = float(np.median(np.diff(t)))
        dt = spacing if period is None else float(period)
        max_rate = self.max_rate if self.max_rate is not None else 1.0 / spacing
        min_rate = 1e-3 / max(t[-1], spacing)
        guess, amplitude0, offset0 = first_guess(t, y)
        guess = float(np.clip(guess, min_rate * 10, max_rate / 10))
        if self.method == "varpro":
            rate, evaluations = self._varpro(t, y, guess, min_rate, max_rate)
            amplitude, offset = _linear_solve(t, y, rate)
        else:
            rate, amplitude, offset, evaluations = self._least_squares(
                t, y, (guess, amplitude0, offset0), max_rate
            )
        fitted = _evaluate(t, rate, amplitude, offset)
        rms, score = fit_quality(y, fitted)
        gain = (1.0 - np.exp(-rate * dt)) / dt
        params = ExponentialParams(rate, amplitude, offset, gain, dt, guess)
        return Fit(self.name, params, fitted, rms, score, evaluations)

    @staticmethod
    def _varpro(
        t: np.ndarray, y: np.ndarray, guess: float, min_rate: float, max_rate: float
    ) -> tuple[float, int]:
        def cost(log_rate: float) -> float:
            rate = np.exp(log_rate)
            amplitude, offset = _linear_solve(t, y, rate)
            return float(np.sum((y - _evaluate(t, rate, amplitude, offset)) ** 2))

        lo = max(np.log(guess) - 2.0, np.log(min_rate))
        hi = min(np.log(guess) + 2.0, np.log(max_rate))
        result = minimize_scalar(cost, bounds=(lo, hi), method="bounded", options={"xatol": 1e-7})
        rate = float(np.exp(result.x))
        return rate, int(result.nfev)

    @staticmethod
    def _least_squares(
        t: np.ndarray,
        y: np.ndarray,
        start: tuple[float, np.ndarray, np.ndarray],
        max_rate: float,
    ) -> tuple[float, np.ndarray, np.ndarray, int]:
        m = y.shape[1]
        guess, amplitude0, offset0 = start

        def unpack(x: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
            return float(np.exp(x[0])), x[1 : 1 + m], x[1 + m :]

        def residual(x: np.ndarray) -> np.ndarray:
            rate, amplitude, offset = unpack(x)
            return (_evaluate(t, rate, amplitude, offset) - y).ravel()

        def jacobian(x: np.ndarray) -> np.ndarray:
            rate, amplitude, _ = unpack(x)
            decay = np.exp(-rate * t)
            jac = np.zeros((len(t), m, 1 + 2 * m))
            jac[:, :, 0] = (-rate * t * decay)[:, None] * amplitude[None, :]
            idx = np.arange(m)
            jac[:, idx, 1 + idx] = decay[:, None]
            jac[:, idx, 1 + m + idx] = 1.0
            return jac.reshape(len(t) * m, 1 + 2 * m)

        x0 = np.concatenate([[np.log(guess)], amplitude0, offset0])
        upper = np.full(x0.shape, np.inf)
        upper[0] = np.log(max_rate)
        x0[0] = min(x0[0], upper[0] - 1e-9)
        result = least_squares(
            residual,
            x0,
            jac=jacobian,
            method="trf",
            bounds=(np.full(x0.shape, -np.inf), upper),
            x_scale="jac",
        )
        rate, amplitude, offset = unpack(result.x)
        return rate, amplitude.copy(), offset.copy(), int(result.nfev)
