"""Recognition of one episode of a point capture, where no body model gives joint velocities.

The candidates are the capture's mapped points in the body frame (:attr:`BodyPaths.hands` and
the head and feet of :attr:`BodyPaths.points`): the positions of :data:`~taskrec.human.episodes.
HUMAN_CANDIDATES` (the centre of mass needs a body model). Over the episode's window each
candidate ``c`` has the motion energy ``E_c = Σ ‖v‖² Δt`` (central-difference velocity) and the
energy its position noise alone would give it, ``N_c = s_c² T Δt`` (``s_c`` its speed noise,
:func:`~taskrec.human.paths.speed_noise`); with ``E = Σ_c E_c``, the thresholds are those of
the body-model recognition (:class:`~taskrec.recognition.settings.RecognitionSettings`):

* ``c`` *moves* when its RMS variation exceeds ``moving_snr`` times its position noise σ plus
  ``resolution``, and its share is *significant* when ``E_c > κ N_c + ε E``;
* the moving, significant candidates are fitted by the paper's model (the four-stage jerk, per
  axis) and selected in the order of their ``1 - R²``, best first: the paper's rule (the
  candidate its model explains best among those explaining a significant share). The first is
  the episode's task.

The points' energies add (there is no kinematic chain to project through), so a candidate's
share ``E_c / E`` is what it explains, and the motion left after each selection is the share
of the candidates not yet selected.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from taskrec.errors import TaskrecError
from taskrec.human.paths import BodyPaths, speed_noise
from taskrec.models.jerk_stages import JerkStagesModel
from taskrec.recognition.settings import RecognitionSettings
from taskrec.velocity import estimate_noise

#: The capture roles that are candidates (the body-frame positions of the human candidates).
POINT_CANDIDATES = ("right_hand", "left_hand", "head", "right_foot", "left_foot")


@dataclass(frozen=True)
class PointTask:
    """One selected candidate of a point episode.

    Attributes:
        name: The candidate's name (``position:<role>``).
        selected: Its rank in the selection, from 1.
        explained: Its share of the episode's point motion energy ``E_c / E``.
        score: ``1 - R²`` of the paper's model on its path.
        moving: Always True (only moving candidates are selected).
    """

    name: str
    selected: int
    explained: float
    score: float | None
    moving: bool = True


@dataclass
class PointRecognition:
    """The recognition of a point episode (the fields the human report reads of a
    :class:`~taskrec.recognition.result.RecognitionResult`).

    Attributes:
        tasks: The selected candidates, in selection order.
        remaining_motion: Share of ``E`` not yet explained: before any selection (1), then
            after each.
        complete: True when the candidates left are, together, insignificant.
        info: ``seconds`` (the time recognition took), ``energy`` (role -> ``E_c`` [m²/s]).
    """

    tasks: list[PointTask]
    remaining_motion: list[float]
    complete: bool
    info: dict[str, Any] = field(default_factory=dict)


def _energies(t: np.ndarray, path: np.ndarray) -> tuple[float, float, float]:
    """``(E_c, N_c, σ)`` of one path ``(T, 3)`` [m]: motion and noise energies [m²/s] and the
    position noise [m] (root of the coordinates' variances)."""
    dt = float(np.median(np.diff(t)))
    velocity = np.gradient(path, t, axis=0)
    energy = float(np.sum(velocity**2) * dt)
    noise = speed_noise(t, path) ** 2 * len(t) * dt
    return energy, noise, float(np.sqrt(np.sum(estimate_noise(path) ** 2)))


def _moves(path: np.ndarray, sigma: float, settings: RecognitionSettings) -> bool:
    """True when the RMS variation of ``path`` ``(T, 3)`` exceeds ``moving_snr σ + resolution``."""
    variation = float(np.sqrt(np.mean(np.sum((path - path.mean(axis=0)) ** 2, axis=1))))
    return variation > settings.moving_snr * sigma + settings.resolution


def _candidates(paths: BodyPaths, window: slice) -> dict[str, np.ndarray]:
    """Role -> body-frame path ``(W, 3)`` over ``window``, for the mapped candidates."""
    pool = {**paths.hands, **paths.points}
    return {role: pool[role][window] for role in POINT_CANDIDATES if role in pool}


def recognize_points(
    paths: BodyPaths, window: slice, settings: RecognitionSettings | None = None
) -> PointRecognition:
    """Recognize the samples ``window`` of a point capture (module doc)."""
    started = time.perf_counter()
    settings = settings or RecognitionSettings()
    t = paths.t[window]
    candidates = _candidates(paths, window)
    measured = {role: _energies(t, path) for role, path in candidates.items()}
    total = sum(e for e, _, _ in measured.values())
    if total <= 0:
        raise TaskrecError("the episode's points do not move")
    scores = {}
    for role, path in candidates.items():
        energy, noise, sigma = measured[role]
        significant = energy > settings.significance * noise + settings.floor * total
        if significant and _moves(path, sigma, settings):
            scores[role] = JerkStagesModel(mode="axis").fit(t, path).score
    order = sorted(scores, key=lambda role: scores[role])
    tasks, remaining = [], [1.0]
    for rank, role in enumerate(order, start=1):
        share = measured[role][0] / total
        tasks.append(PointTask(f"position:{role}", rank, share, float(scores[role])))
        remaining.append(max(0.0, remaining[-1] - share))
    rest = [measured[r] for r in candidates if r not in scores]
    complete = (
        sum(e for e, _, _ in rest)
        <= sum(settings.significance * n for _, n, _ in rest) + settings.floor * total
    )
    info = {
        "seconds": time.perf_counter() - started,
        "energy": {r: m[0] for r, m in measured.items()},
    }
    return PointRecognition(tasks, remaining, bool(complete), info)
