"""Minimum-jerk fits of a hand movement, and the bounds of what such models can reach.

Each movement's path is fitted by the paper's four-stage jerk model per coordinate
(:class:`taskrec.models.JerkStagesModel`, ``mode="axis"``), by the same model along the
straight line from start to end (``mode="direction"``) and by the Flash–Hogan reach
(:class:`taskrec.models.FlashHoganModel`); each reports R² and the RMS residual [m]. Two bounds
say what a model *can* reach on a path, whatever its parameters: a straight-line model (Flash–
Hogan, direction) at most the share of the path's variance along its principal axis
(:func:`straight_line_bound`), a per-coordinate model at most what a monotone function explains
in each coordinate (:func:`monotone_bound`: the paper's stages keep the velocity's sign).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from taskrec.human.movements import Movement
from taskrec.human.paths import BodyPaths
from taskrec.models.base import Fit, ReachParams, TemporalModel
from taskrec.models.flash_hogan import FlashHoganModel
from taskrec.models.jerk_stages import JerkStagesModel
from taskrec.models.minimum_jerk import MIN_SAMPLES as MIN_FIT_SAMPLES

#: R² a minimum-jerk fit must reach for a movement to count as a minimum-jerk reach.
REACH_R2 = 0.95
#: Keys of the models every movement is fitted with, in reports, and their labels.
MODEL_KEYS = ("jerk_stages", "jerk_stages_direction", "flash_hogan")
MODEL_LABELS = {
    "jerk_stages": "four-stage jerk, per axis (paper)",
    "jerk_stages_direction": "four-stage jerk, along the line",
    "flash_hogan": "Flash–Hogan",
}


def _fit_models() -> dict[str, TemporalModel]:
    """The minimum-jerk models every movement is fitted with, by report key."""
    return {
        "jerk_stages": JerkStagesModel(mode="axis"),
        "jerk_stages_direction": JerkStagesModel(mode="direction"),
        "flash_hogan": FlashHoganModel(),
    }


def _fit_window(movement: Movement, samples: int) -> slice:
    """The samples a movement is fitted on: the movement, widened symmetrically (within the
    record) to the fewest samples a minimum-jerk fit needs."""
    start, stop = movement.start, movement.stop
    while stop - start + 1 < MIN_FIT_SAMPLES and (start > 0 or stop < samples - 1):
        start, stop = max(0, start - 1), min(samples - 1, stop + 1)
    return slice(start, stop + 1)


def straight_line_bound(path: np.ndarray) -> float:
    """Largest R² any straight-line model can reach on ``path`` ``(T, 3)``: the share of its
    variance along its first principal axis."""
    centred = path - path.mean(axis=0)
    values = np.linalg.eigvalsh(centred.T @ centred)
    total = float(values.sum())
    return float(values[-1] / total) if total > 0 else 1.0


def isotonic(y: np.ndarray) -> np.ndarray:
    """The non-decreasing sequence closest to ``y`` ``(T,)`` in least squares (pool adjacent
    violators)."""
    values: list[float] = []
    weights: list[int] = []
    for v in np.asarray(y, dtype=float):
        values.append(float(v))
        weights.append(1)
        while len(values) > 1 and values[-2] > values[-1]:
            w = weights[-2] + weights[-1]
            values[-2] = (values[-2] * weights[-2] + values[-1] * weights[-1]) / w
            weights[-2] = w
            values.pop()
            weights.pop()
    return np.repeat(values, weights)


def monotone_bound(path: np.ndarray) -> float:
    """Largest R² a model whose every coordinate is monotone in time can reach on ``path``
    ``(T, 3)`` (the paper's four-stage profile per axis is): each coordinate's best
    non-decreasing or non-increasing fit."""
    residual = 0.0
    for y in path.T:
        rising = float(np.sum((y - isotonic(y)) ** 2))
        falling = float(np.sum((y + isotonic(-y)) ** 2))
        residual += min(rising, falling)
    variation = float(np.sum((path - path.mean(axis=0)) ** 2))
    return 1.0 - residual / variation if variation > 0 else 1.0


@dataclass
class MovementFits:
    """A movement's minimum-jerk fits and the bounds of what such models can reach.

    Attributes:
        window: The samples fitted.
        fits: Model key (:data:`MODEL_KEYS`) -> fit of the path over ``window``.
        line_bound: :func:`straight_line_bound` of the path over ``window``.
        monotone_bound: :func:`monotone_bound` of the path over ``window``.
    """

    window: slice
    fits: dict[str, Fit]
    line_bound: float
    monotone_bound: float


def fit_movement(paths: BodyPaths, movement: Movement) -> MovementFits:
    """Fit every model of :data:`MODEL_KEYS` to a movement's path."""
    window = _fit_window(movement, len(paths.t))
    t, y = paths.t[window], paths.hands[movement.hand][window]
    fits = {key: model.fit(t, y) for key, model in _fit_models().items()}
    return MovementFits(window, fits, straight_line_bound(y), monotone_bound(y))


def why_below(fits: MovementFits, key: str) -> str | None:
    """Why a model's fit stays below :data:`REACH_R2`, when a bound explains it (None when the
    fit reaches it)."""
    if fits.fits[key].r2 >= REACH_R2:
        return None
    if key != "jerk_stages" and fits.line_bound < REACH_R2:
        return (
            f"the path is not straight: no straight-line model can exceed R² "
            f"{fits.line_bound:.3f} (variance share of its principal axis)"
        )
    if fits.monotone_bound < REACH_R2:
        return (
            f"a coordinate reverses direction: no per-axis monotone model can exceed R² "
            f"{fits.monotone_bound:.3f}"
        )
    return "the speed profile is not a single bell (timing or shape of the stages)"


def reach_timing(fit: Fit, t: np.ndarray) -> dict[str, float]:
    """Onset, end and peak-velocity times [s, same origin as ``t``] of a fit over the samples
    ``t`` ``(T,)``; the peak of a per-axis fit is where its speed is largest (on a 1 ms grid)."""
    if not isinstance(fit.params, ReachParams):
        raise TypeError(f"a {fit.model} fit is not a reach")
    onset, duration = fit.params.span()
    end = onset + duration
    peak = fit.params.peak_velocity_time
    if np.ndim(peak) > 0:
        peak = onset + _axis_peak_time(fit, max(end - onset, 1e-3))
    return {"onset": t[0] + onset, "end": t[0] + end, "peak_velocity_time": t[0] + float(peak)}


def _axis_peak_time(fit: Fit, span: float) -> float:
    """Time from the earliest onset of the largest speed of a per-axis jerk-stages fit [s]."""
    assert isinstance(fit.params, ReachParams)
    onsets = np.atleast_1d(np.asarray(fit.params.t0, dtype=float))
    first = float(onsets.min())
    grid = first + np.linspace(0.0, span, max(int(span / 1e-3), 2))
    velocity = np.column_stack(
        [
            stage.kinematics(grid - t0)[:, 1]
            for stage, t0 in zip(fit.extra["stages"], onsets, strict=True)
        ]
    )
    return float(grid[int(np.argmax(np.linalg.norm(velocity, axis=1)))] - first)
