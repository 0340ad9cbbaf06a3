"""Candidate switch instants: where the joint velocity breaks its local linear trend.

Between two changes of the stack the controller is a fixed feedback law, so the joint
trajectory is smooth; when a task is pushed, removed or re-targeted the law changes: with an
abrupt switch the joint velocity jumps, with a continuous one (:mod:`taskrec.schedule`) its
slope does. At every sample ``k`` we test, per joint, a change in the linear trend of the
velocity: fit a line to ``v`` over the ``2h`` samples around ``k`` and two lines, left and right
of ``k``; the drop of the residual sum of squares is the generalized likelihood ratio of a
break at ``k`` (a two-sided window detector, Truong, Oudre & Vayatis, *Selective review of
offline change point detection methods*, Signal Processing 2020). Because the design is the same
at every ``k``, the drop is ``‖Qᵀ v[k-h : k+h]‖²`` for a fixed ``2h × 2`` orthonormal ``Q`` (the
split design's columns orthogonal to the single line), i.e. two FIR filters: the whole statistic
costs two convolutions per joint. Summed over joints and divided by the noise variance of the
velocity, it is what :func:`break_statistic` returns.

Candidates are the statistic's peaks (``scipy.signal.find_peaks``) above a threshold that holds
both the noise level (a χ² quantile) and the smooth motion's own departure from a local line
(a multiple of the statistic's median): these are only candidates, which
:mod:`taskrec.segmentation` keeps or discards by whether a recognized task's control law breaks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import find_peaks, oaconvolve
from scipy.stats import chi2

#: Shortest half-window [samples] of the two-sided test.
MIN_HALF_WINDOW = 4


@dataclass(frozen=True)
class BreakStatistic:
    """The break statistic along a motion.

    Attributes:
        value: Statistic at each sample, shape ``(T,)`` (0 within ``half`` samples of the ends).
        half: Half-window ``h`` [samples].
        dof: Degrees of freedom of its noise-only χ² distribution (2 per joint).
    """

    value: np.ndarray
    half: int
    dof: int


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


def break_statistic(v: np.ndarray, sigma_v: np.ndarray, half: int) -> BreakStatistic:
    """The break statistic of velocities ``v`` (``(T, nv)``) whose white-noise σ per coordinate
    is ``sigma_v`` (``(nv,)``, > 0), with half-window ``half`` samples."""
    n_samples = v.shape[0]
    value = np.zeros(n_samples)
    if n_samples < 2 * half + 1:
        return BreakStatistic(value, half, 2 * v.shape[1])
    basis = change_basis(half)
    scaled = v / sigma_v[None, :]
    total = np.zeros(n_samples - 2 * half + 1)
    for column in basis.T:
        # Correlation with the filter: window starting at i covers samples i .. i+2h-1.
        response = oaconvolve(scaled, column[::-1, None], mode="valid", axes=0)
        total += np.sum(response**2, axis=1)
    # A window starting at i tests a break between samples i+h-1 and i+h: sample i+h starts
    # the new trend.
    value[half : half + total.size] = total
    return BreakStatistic(value, half, 2 * v.shape[1])


def candidate_switches(
    stat: BreakStatistic, min_gap: int, false_alarm: float = 1e-6, contrast: float = 10.0
) -> np.ndarray:
    """Sample indices of candidate switches: peaks of the statistic at least ``min_gap`` samples
    apart, above both the ``1 - false_alarm`` χ² quantile and ``contrast`` × its median."""
    inner = stat.value[stat.half : len(stat.value) - stat.half]
    if inner.size == 0:
        return np.zeros(0, dtype=int)
    threshold = max(float(chi2.isf(false_alarm, stat.dof)), contrast * float(np.median(inner)))
    peaks, _ = find_peaks(stat.value, height=threshold, distance=max(1, min_gap))
    return peaks.astype(int)
