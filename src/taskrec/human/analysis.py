"""Human task recognition on motion-capture clips (section V.A of Hak, Mansard & Stasse, 2010).

A clip is several movements of a whole body that walks, turns and leans, so the pipeline first
looks at the hands *relative to the body* (:mod:`taskrec.human.paths`), cuts the clip into hand
movements (:mod:`taskrec.human.movements`), fits the paper's minimum-jerk model to each
(:mod:`taskrec.human.fits`), and recognizes the tasks of each movement, or of two simultaneous
ones, separately (:mod:`taskrec.human.episodes`). A movement is a *reaching segment* when its
hand is the task of its episode. :func:`analyze_clip` takes a motion of the human model,
:func:`analyze_paths` the paths of a point capture (:func:`taskrec.human.capture.capture_paths`).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from taskrec.human.episodes import (
    Episode,
    MovementGroup,
    group_movements,
    hand_candidate,
    recognize_episode,
    recognize_point_episode,
)
from taskrec.human.fits import MovementFits, fit_movements
from taskrec.human.movements import Movement, MovementSettings, MovementThresholds, segment_hands
from taskrec.human.paths import BodyPaths, body_paths
from taskrec.motion import Motion
from taskrec.recognition.settings import RecognitionSettings
from taskrec.robot import Robot


@dataclass
class ClipAnalysis:
    """Everything the pipeline finds in one clip.

    Attributes:
        clip: The clip's name.
        motion: The clip (times from 0); None for a point capture (no body model).
        paths: Hand paths in the body frame, foot paths in the world.
        segments: The hand movements, by start.
        fits: The fits of each movement (same order).
        episodes: The episodes (one or two simultaneous movements) and their recognition.
        segmentation: Thresholds of the segmentation (see :func:`segment_hands`).
        seconds: Time the analysis took [s].
        episode_of: Movement index -> index of its episode.
    """

    clip: str
    motion: Motion | None
    paths: BodyPaths
    segments: list[Movement]
    fits: list[MovementFits]
    episodes: list[Episode]
    segmentation: MovementThresholds
    seconds: float = 0.0
    episode_of: dict[int, int] = field(default_factory=dict)

    @property
    def samples(self) -> int:
        """Number of samples of the clip."""
        return len(self.paths.t)

    @property
    def dt(self) -> float:
        """Median sample period [s] (NaN for a single sample)."""
        t = self.paths.t
        return float(np.median(np.diff(t))) if len(t) > 1 else float("nan")

    @property
    def duration(self) -> float:
        """Time from the first to the last sample [s]."""
        return float(self.paths.t[-1] - self.paths.t[0])

    def is_reaching(self, index: int) -> bool:
        """True when movement ``index``'s hand is the task of its episode."""
        episode = self.episodes[self.episode_of[index]]
        return episode.task == hand_candidate(self.segments[index].hand)

    def reaching_segments(self) -> list[int]:
        """Indices of the movements whose hand is their episode's task."""
        return [k for k in range(len(self.segments)) if self.is_reaching(k)]


def _analyze(
    clip: str,
    motion: Motion | None,
    paths: BodyPaths,
    segmentation: MovementSettings | None,
    recognize_group: Callable[[MovementGroup], Episode],
) -> ClipAnalysis:
    """Segment ``paths``' hand movements, fit them and recognize each episode by
    ``recognize_group``."""
    started = time.perf_counter()
    movements, thresholds = segment_hands(paths, segmentation)
    fits = fit_movements(paths, movements)
    episodes, episode_of = [], {}
    for e, group in enumerate(group_movements(movements)):
        episodes.append(recognize_group(group))
        episode_of.update({k: e for k in group[2]})
    analysis = ClipAnalysis(clip, motion, paths, movements, fits, episodes, thresholds)
    analysis.episode_of = episode_of
    analysis.seconds = time.perf_counter() - started
    return analysis


def analyze_clip(
    robot: Robot,
    motion: Motion,
    clip: str,
    segmentation: MovementSettings | None = None,
    recognition: RecognitionSettings | None = None,
) -> ClipAnalysis:
    """Segment a clip's hand movements, fit them and recognize each episode's tasks."""
    started = time.perf_counter()
    motion = motion.check_robot(robot)
    paths = body_paths(robot, motion)

    def recognize_group(group: MovementGroup) -> Episode:
        return recognize_episode(robot, motion, paths, group, recognition)

    analysis = _analyze(clip, motion, paths, segmentation, recognize_group)
    analysis.seconds = time.perf_counter() - started
    return analysis


def analyze_paths(
    paths: BodyPaths,
    clip: str,
    segmentation: MovementSettings | None = None,
    recognition: RecognitionSettings | None = None,
) -> ClipAnalysis:
    """Segment a point capture's hand movements (in its body frame, :attr:`BodyPaths.frame`),
    fit them and recognize each episode over its points."""

    def recognize_group(group: MovementGroup) -> Episode:
        return recognize_point_episode(paths, group, recognition)

    return _analyze(clip, None, paths, segmentation, recognize_group)
