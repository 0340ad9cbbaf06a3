"""Candidate switch instants: where the joint velocity breaks its local linear trend.

Between two changes of the stack the controller is a fixed feedback law, so the joint
trajectory is smooth; when a task is pushed, removed or re-targeted the law changes: with an
abrupt switch the joint velocity jumps, with a continuous one (:mod:`taskrec.control.schedule`) its
slope does. At every sample ``k`` we test, per joint, a change in the linear trend of the
velocity: fit a line to ``v`` over the ``2h`` samples around ``k`` and two lines, left and right
of ``k``; the drop of the residual sum of squares is the generalized likelihood ratio of a
break at ``k`` (a two-sided window detector, Truong, Oudre & Vayatis, *Selective review of
offline change point detection methods*, Signal Processing 2020). Because the design is the same
at every ``k``, the drop is ``‖Qᵀ v[k-h : k+h]‖²`` for a fixed ``2h × 2`` orthonormal ``Q`` (the
split design's columns orthogonal to the single line), i.e. two FIR filters: the whole statistic
costs two convolutions per joint. Summed over joints and divided by the noise variance of the
velocity, it is what :func:`break_statistic` returns.

Candidates are the peaks (``scipy.signal.find_peaks``) of the statistic over long windows
(sensitive), placed where the statistic over short windows (precise) peaks nearby, above a
threshold that holds both the noise level (a χ² quantile) and the smooth motion's own departure
from a local line (a multiple of what the statistic's median has above the noise's): these are
only candidates, which :mod:`taskrec.sequence.segmentation` keeps or discards by whether a
recognized task's control law breaks.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

#: Shortest half-window [samples] of the two-sided test.
MIN_HALF_WINDOW = 4


@dataclass(frozen=True)
class BreakStatistic:
    """The break statistic along a motion.

    Attributes:
        value: Statistic at each sample, shape ``(T,)`` (0 within ``half`` samples of the ends).
        half: Half-window ``h`` [samples].
        dof: Degrees of freedom of its noise-only χ² distribution (2 per joint).
        per_coordinate: Each coordinate's share, shape ``(T, nv)`` (χ² with 2 degrees of freedom
            under noise alone).
    """

    value: np.ndarray
    half: int
    dof: int
    per_coordinate: np.ndarray


def change_basis(half: int) -> np.ndarray:
    """``Q``, shape ``(2h, 2)``: orthonormal basis of the two-line design's columns orthogonal
    to one line through the ``2h`` samples (left ``h``, right ``h``)."""
    n = 2 * half
    x = np.arange(n, dtype=float) - (n - 1) / 2
    right = (np.arange(n) >= half).astype(float)
    joint = np.column_stack([np.ones(n), x])
    split = np.column_stack([right, right * x])
    # Remove the single-line part, then orthonormalize what is left.
    q_joint, _ = np.linalg.qr(joint)
    rest = split - q_joint @ (q_joint.T @ split)
    q_rest, _ = np.linalg.qr(rest)
    return q_rest


@functools.lru_cache(maxsize=64)
def _filters(half: int, lag_one: float) -> tuple[np.ndarray, np.ndarray]:
    """The change basis of half-window ``half`` (:func:`change_basis`, ``(2h, 2)``) and its two
    columns' noise variance gains ``(2,)`` under lag-one noise correlation ``lag_one``; cached,
    hence read-only."""
    basis = change_basis(half)
    gains = 1.0 + 2.0 * lag_one * np.sum(basis[1:] * basis[:-1], axis=0)
    basis.flags.writeable = False
    gains.flags.writeable = False
    return basis, gains


def break_statistic(
    v: np.ndarray, sigma_v: np.ndarray, half: int, lag_one: float = -0.5
) -> BreakStatistic:
    """The break statistic of velocities ``v`` (``(T, nv)``) whose noise σ per coordinate is
    ``sigma_v`` (``(nv,)``, > 0) and whose lag-one noise correlation is ``lag_one`` (-1/2 for
    forward differences of white encoder noise), with half-window ``half`` samples. Each
    filter's response is divided by its noise σ, so that under noise alone the statistic is
    χ² with 2 degrees of freedom per coordinate."""
    n_samples, coordinates = v.shape
    per = np.zeros((n_samples, coordinates))
    if n_samples < 2 * half + 1:
        return BreakStatistic(per.sum(axis=1), half, 2 * coordinates, per)
    basis, gains = _filters(half, lag_one)
    scaled = v / sigma_v[None, :]
    # The window starting at i covers samples i .. i+2h-1; the two filters' outputs on each
    # window of each coordinate: (T - 2h + 1, nv, 2).
    response = np.lib.stride_tricks.sliding_window_view(scaled, 2 * half, axis=0) @ basis
    # A window starting at i tests a break between samples i+h-1 and i+h: sample i+h starts
    # the new trend. Its share is the two filters' normalized energies, added in place.
    inner = per[half : half + len(response)]
    np.add(response[..., 0] ** 2 / gains[0], response[..., 1] ** 2 / gains[1], out=inner)
    return BreakStatistic(per.sum(axis=1), half, 2 * coordinates, per)


@functools.lru_cache(maxsize=256)
def _noise_quantiles(dof: int, false_alarm: float) -> tuple[float, float]:
    """The χ² median and ``1 - false_alarm`` quantile for ``dof`` degrees of freedom."""
    from scipy.stats import chi2  # scipy is imported where it is used (start-up time)

    return float(chi2.median(dof)), float(chi2.isf(false_alarm, dof))


def _level(values: np.ndarray, dof: int, false_alarm: float, contrast: float) -> float:
    """The ``1 - false_alarm`` χ² quantile of noise alone, plus ``contrast`` times what the
    median of ``values`` has above the noise's (the smooth motion's own departure from a line)."""
    median = float(np.median(values)) if values.size else 0.0
    noise_median, quantile = _noise_quantiles(dof, false_alarm)
    return quantile + contrast * max(median - noise_median, 0.0)


def threshold(stat: BreakStatistic, false_alarm: float = 1e-6, contrast: float = 10.0) -> float:
    """The level the summed statistic must exceed (:func:`_level` over its inner samples)."""
    inner = stat.value[stat.half : len(stat.value) - stat.half]
    return _level(inner, stat.dof, false_alarm, contrast)


def exceedance(
    stat: BreakStatistic, false_alarm: float = 1e-6, contrast: float = 10.0
) -> np.ndarray:
    """At each sample, the largest ratio of a statistic to its level: the sum over coordinates
    (a change spread over many joints) or any single coordinate (a change in a few: the neck
    for a gaze), whose level takes the false-alarm rate shared among the coordinates
    (Bonferroni). Above 1 is a detection; shape ``(T,)``."""
    inner = slice(stat.half, len(stat.value) - stat.half)
    ratio = stat.value / threshold(stat, false_alarm, contrast)
    columns = stat.per_coordinate
    if columns[inner].size == 0:
        return ratio
    medians = np.median(columns[inner], axis=0)
    noise_median, quantile = _noise_quantiles(2, false_alarm / columns.shape[1])
    levels = quantile + contrast * np.maximum(medians - noise_median, 0.0)
    return np.maximum(ratio, np.max(columns / levels[None, :], axis=1))


def candidate_switches(
    coarse: BreakStatistic,
    fine: BreakStatistic,
    min_gap: int,
    false_alarm: float = 1e-6,
    contrast: float = 10.0,
) -> np.ndarray:
    """Sample indices of candidate switches: peaks of the ``coarse`` statistic's
    :func:`exceedance` (long windows: sensitive) above 1 and at least ``min_gap`` samples
    apart (:func:`exceedance_peaks`), each placed at the ``fine`` exceedance's (short windows:
    precise) largest value within the coarse half-window, when that value is above 1
    (:func:`place_peaks`)."""
    if coarse.value.size == 0:
        return np.zeros(0, dtype=int)
    peaks = exceedance_peaks(exceedance(coarse, false_alarm, contrast), min_gap)
    return place_peaks(peaks, exceedance(fine, false_alarm, contrast), coarse.half)


def exceedance_peaks(ratio: np.ndarray, min_gap: int) -> np.ndarray:
    """Sample indices of the peaks of an :func:`exceedance` ``ratio`` (``(T,)``) above 1, at
    least ``min_gap`` samples apart (``scipy.signal.find_peaks``), in increasing order."""
    from scipy.signal import find_peaks

    if ratio.size == 0:
        return np.zeros(0, dtype=int)
    peaks, _ = find_peaks(ratio, height=1.0, distance=max(1, min_gap))
    return np.asarray(peaks, dtype=int)


def place_peaks(peaks: np.ndarray, fine_ratio: np.ndarray, half: int) -> np.ndarray:
    """Each of the coarse statistic's ``peaks`` (sample indices; ``half``: its half-window)
    moved to the largest value of the fine statistic's :func:`exceedance` ``fine_ratio``
    (``(T,)``) within ``half`` samples of it, when that value is above 1; so a peak moves by
    at most ``half`` samples."""
    placed = []
    for peak in peaks:
        lo, hi = max(0, peak - half), min(len(fine_ratio), peak + half + 1)
        best = lo + int(np.argmax(fine_ratio[lo:hi]))
        placed.append(best if fine_ratio[best] > 1.0 else peak)
    return np.array(placed, dtype=int)
