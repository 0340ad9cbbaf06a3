"""Minimum-jerk fits of a hand movement, and the bounds of what such models can reach.

Each movement's path, over the movement and a margin of the rest around it (:func:`fit_window`),
is fitted by the paper's four-stage jerk model per coordinate
(:class:`taskrec.models.JerkStagesModel`, ``mode="axis"``), by the same model along the
straight line from start to end (``mode="direction"``) and by the Flash–Hogan reach
(:class:`taskrec.models.FlashHoganModel`); each reports R² and the RMS residual [m]. Two bounds
say what a model *can* reach on a path, whatever its parameters: a straight-line model (Flash–
Hogan, direction) at most the share of the path's variance along its principal axis
(:func:`straight_line_bound`), a per-coordinate model at most what a monotone function explains
in each coordinate (:func:`monotone_bound`: the paper's stages keep the velocity's sign).

The exponential decay and the PD response are fitted too, and the five models compete by BIC
(:mod:`taskrec.human.model_choice`), which charges each for its parameters: R² alone would always
choose the 18-parameter per-axis model.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from taskrec.errors import TaskrecError
from taskrec.human.model_choice import ModelChoice, choose_model
from taskrec.human.movements import Movement
from taskrec.human.paths import BodyPaths
from taskrec.models.base import Fit, ReachParams, TemporalModel
from taskrec.models.exponential import ExponentialModel
from taskrec.models.flash_hogan import FlashHoganModel
from taskrec.models.jerk_stages import JerkStagesModel
from taskrec.models.minimum_jerk import MIN_SAMPLES as MIN_FIT_SAMPLES
from taskrec.models.pd import PDModel

#: R² a minimum-jerk fit must reach for a movement to count as a minimum-jerk reach.
REACH_R2 = 0.95
#: Share of a movement's length its fit window extends on each side (:func:`fit_window`).
FIT_MARGIN = 0.25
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


def _other_models() -> dict[str, TemporalModel]:
    """The models of the contest besides the minimum-jerk ones (a fit they cannot make leaves
    them out of the contest)."""
    return {"exponential": ExponentialModel(), "pd": PDModel()}


def fit_window(movement: Movement, samples: int, bounds: tuple[int, int] | None = None) -> slice:
    """The samples a movement is fitted on: the movement widened on each side by
    :data:`FIT_MARGIN` of its length (the rest around it: a reach cut where its speed is 10 % of
    its peak has not started from rest, and a model of a reach from rest cannot fit it), within
    ``bounds`` (first and last sample allowed: the neighbouring movements of the same hand; the
    record by default), then symmetrically (within the record) to the fewest samples a
    minimum-jerk fit needs."""
    low, high = bounds if bounds is not None else (0, samples - 1)
    margin = round(FIT_MARGIN * (movement.stop - movement.start))
    start = max(min(low, movement.start), movement.start - margin)
    stop = min(max(high, movement.stop), movement.stop + margin)
    while stop - start + 1 < MIN_FIT_SAMPLES and (start > 0 or stop < samples - 1):
        start, stop = max(0, start - 1), min(samples - 1, stop + 1)
    return slice(start, stop + 1)


def neighbour_bounds(movements: list[Movement], samples: int) -> list[tuple[int, int]]:
    """For each movement, the first and last sample its fit may take: the end of the same hand's
    previous movement and the start of its next one (the record's ends when there is none)."""
    bounds = []
    for movement in movements:
        same = [m for m in movements if m.hand == movement.hand and m is not movement]
        low = max((m.stop for m in same if m.stop <= movement.start), default=0)
        high = min((m.start for m in same if m.start >= movement.stop), default=samples - 1)
        bounds.append((low, high))
    return bounds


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
        fits: Model key (:data:`MODEL_KEYS`, and the exponential and PD models of
            :data:`~taskrec.human.model_choice.CONTEST_KEYS` when they fit) -> fit of the path
            over ``window``.
        line_bound: :func:`straight_line_bound` of the path over ``window``.
        monotone_bound: :func:`monotone_bound` of the path over ``window``.
        choice: The models' BIC contest (:func:`~taskrec.human.model_choice.choose_model`).
    """

    window: slice
    fits: dict[str, Fit]
    line_bound: float
    monotone_bound: float
    choice: ModelChoice


def fit_path(t: np.ndarray, y: np.ndarray) -> dict[str, Fit]:
    """Every model of the contest fitted to a path ``y`` ``(T, 3)`` [m] at ``t`` ``(T,)`` [s]:
    the minimum-jerk ones always, the exponential and PD ones when their fit succeeds."""
    fits = {key: model.fit(t, y) for key, model in _fit_models().items()}
    for key, model in _other_models().items():
        try:
            fits[key] = model.fit(t, y)
        except TaskrecError:
            continue
    return fits


def fit_movement(
    paths: BodyPaths, movement: Movement, bounds: tuple[int, int] | None = None
) -> MovementFits:
    """Fit every model of the contest to a movement's path over its :func:`fit_window` (within
    ``bounds``) and choose one by BIC."""
    window = fit_window(movement, len(paths.t), bounds)
    t, y = paths.t[window], paths.hands[movement.hand][window]
    fits = fit_path(t, y)
    return MovementFits(window, fits, straight_line_bound(y), monotone_bound(y), choose_model(fits))


def fit_movements(paths: BodyPaths, movements: list[Movement]) -> list[MovementFits]:
    """:func:`fit_movement` of each movement, its window kept off the same hand's neighbouring
    movements (:func:`neighbour_bounds`)."""
    bounds = neighbour_bounds(movements, len(paths.t))
    return [fit_movement(paths, m, b) for m, b in zip(movements, bounds, strict=True)]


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
