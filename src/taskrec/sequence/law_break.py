"""Does a task's control law break at an instant? A Chow test on ``ṡ = a + b s``.

While a task is in the stack with a fixed target and gain, its feature follows the controller's
law ``ṡ = -λ (s - s*)``: per axis, the feature velocity is an affine function of the feature
with one slope ``b = -λ`` shared by the axes and an intercept ``a = λ s*`` per axis. Pushing,
removing, re-targeting or re-tuning the task changes ``(a, b)``; another task's switch does not
(if the task stays feasible). So a switch at sample ``c`` is real when, for some recognized
task, one law on both sides of ``c`` explains ``ṡ`` significantly worse than one law per side:
the Chow test for a structural break in a linear regression (Chow, *Econometrica* 1960),

    F = ((RSS_both - RSS_left - RSS_right) / p) / ((RSS_left + RSS_right) / (N - 2p)),

with ``p = m + 1`` parameters for an ``m``-dimensional feature. Two corrections make it honest
on our data: residuals are correlated in time (smoothed velocities, slowly varying model
errors), so ``N`` is the effective number of samples ``n (1 - ρ)/(1 + ρ)`` from the residuals'
lag-one autocorrelation ``ρ`` (a slowly varying misfit has ``ρ ≈ 1`` and gives no evidence);
and the residual variance is floored at ``(precision · RMS ṡ)²``, what kinematics computed in
floating point and a discrete controller reproduce, so a noise-free motion does not make a
numerical ripple significant.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Relative precision to which a feature velocity follows its law in noise-free data.
LAW_PRECISION = 1e-3
#: Largest share of a side's feature-velocity variation the law may leave unexplained (beyond
#: the noise) for the task to count as following a law there: a dragged feature does not, and
#: its smooth misfit is no evidence of a switch.
LAW_FIT = 0.05
#: Residual energy a law may leave per unit of expected noise energy (a fit of pure noise leaves
#: about 1; twice it is a 5-σ margin for the windows we test).
NOISE_FACTOR = 2.0
#: A side whose variation is within this many times its noise does not move.
STILL_FACTOR = 3.0


@dataclass(frozen=True)
class LawFit:
    """Sufficient result of fitting ``ṡ = a + b s`` on a window.

    Attributes:
        rss: Residual sum of squares (over samples and axes) [feature units²/s²].
        residuals: Residuals, shape ``(n, m)``.
        slope: The fitted ``b`` [1/s] (``-λ`` for a task of gain ``λ``).
    """

    rss: float
    residuals: np.ndarray
    slope: float


@dataclass(frozen=True)
class BreakTest:
    """Outcome of the Chow test of one task at one instant.

    Attributes:
        statistic: ``F``.
        p_value: Probability of a statistic at least this large without a break.
        effective_samples: Effective number of samples per axis used for the denominator.
    """

    statistic: float
    p_value: float
    effective_samples: float


def _fit_law(s: np.ndarray, sdot: np.ndarray) -> LawFit:
    """Least-squares fit of ``ṡ = a + b s`` with ``a`` per axis and ``b`` shared; ``s``, ``sdot``
    of shape ``(n, m)``."""
    s_c = s - s.mean(axis=0)
    d_c = sdot - sdot.mean(axis=0)
    spread = float(np.sum(s_c**2))
    slope = float(np.sum(s_c * d_c)) / spread if spread > 0 else 0.0
    residuals = d_c - slope * s_c
    return LawFit(float(np.sum(residuals**2)), residuals, slope)


def _lag_one_correlation(residuals: list[np.ndarray]) -> float:
    """Pooled lag-one autocorrelation of residual series (each ``(n, m)``), in ``[0, 1)``."""
    num = sum(float(np.sum(r[1:] * r[:-1])) for r in residuals if len(r) > 1)
    den = sum(float(np.sum(r**2)) for r in residuals)
    if den <= 0:
        return 0.0
    return float(np.clip(num / den, 0.0, 0.999))


def _follows_law(fit: LawFit, sdot: np.ndarray, noise: float) -> bool:
    """True when the feature is driven by a law on a side: its rate ``sdot`` (``(n, m)``)
    varies by more than :data:`STILL_FACTOR` times the expected noise energy ``noise``, and
    ``fit`` explains all but :data:`LAW_FIT` of that variation beyond the noise. A feature
    that barely moves gives no evidence of which law, if any, it follows."""
    variation = float(np.sum((sdot - sdot.mean(axis=0)) ** 2))
    if variation <= STILL_FACTOR * noise:
        return False
    return fit.rss <= LAW_FIT * variation + NOISE_FACTOR * noise


def chow_test(
    s: np.ndarray,
    sdot: np.ndarray,
    split: int,
    skip: int = 0,
    precision: float = LAW_PRECISION,
    noise: np.ndarray | None = None,
    guard: int = 0,
    lead: int = 0,
) -> BreakTest:
    """Chow test of a break of ``ṡ = a + b s`` at row ``split`` of ``s``, ``sdot`` (``(n, m)``);
    the ``skip`` rows after ``split`` (the switch's transition) belong to neither side, nor do
    the ``guard`` rows at each end and before ``split`` (where a smoothing filter of half-width
    ``guard`` mixes the two sides), nor the ``lead`` first rows (the transition of the switch
    that starts the left side). With ``noise``, the predicted noise variance of ``sdot``
    (``(n, m)``), a task that follows a law on neither side (``_follows_law``), or whose
    sides' misfit beyond the noise exceeds what the break costs, gives no evidence (p = 1)."""
    n_rows = len(s)
    start = max(guard, lead)
    left_rows = slice(start, max(start, split - guard))
    right_rows = slice(split + max(skip, guard), max(split + max(skip, guard), n_rows - guard))
    left_s, left_d = s[left_rows], sdot[left_rows]
    right_s, right_d = s[right_rows], sdot[right_rows]
    m = s.shape[1]
    p = m + 1
    if len(left_s) < 2 * p or len(right_s) < 2 * p:
        return BreakTest(0.0, 1.0, 0.0)
    left, right = _fit_law(left_s, left_d), _fit_law(right_s, right_d)
    if noise is not None:
        left_noise = float(np.sum(noise[left_rows]))
        right_noise = float(np.sum(noise[right_rows]))
        # A task pushed or removed follows its law on one side only; the other may be still.
        driven = _follows_law(left, left_d, left_noise) or _follows_law(right, right_d, right_noise)
        if not driven:
            return BreakTest(0.0, 1.0, 0.0)
    both = _fit_law(np.vstack([left_s, right_s]), np.vstack([left_d, right_d]))
    n = len(left_s) + len(right_s)
    if noise is not None:
        # What the sides leave beyond the noise is the law's own misfit (a dragged feature's);
        # a break must cost the joint fit more than that, or it is the misfit splitting.
        misfit = max(left.rss + right.rss - left_noise - right_noise, 0.0)
        if both.rss - left.rss - right.rss <= misfit:
            return BreakTest(0.0, 1.0, 0.0)
    rho = _lag_one_correlation([left.residuals, right.residuals])
    effective = max(n * (1.0 - rho) / (1.0 + rho), 2.0 * p + 1.0)
    dof = m * effective - 2 * p
    scale = float(np.mean(np.vstack([left_d, right_d]) ** 2))
    variance = max((left.rss + right.rss) / (m * n), precision**2 * scale, 1e-300)
    gain = max(both.rss - left.rss - right.rss, 0.0) / (m * n)
    # Correlated residuals: the χ² of the gain is inflated by N / N_eff; undo it.
    statistic = gain / variance * (m * effective) / p
    from scipy.stats import f as fisher  # scipy is imported where it is used (start-up time)

    return BreakTest(float(statistic), float(fisher.sf(statistic, p, dof)), float(effective))
