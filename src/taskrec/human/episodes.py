"""Recognition per episode: the tasks of one hand movement, or of two simultaneous ones.

A movement, or two simultaneous movements of the two hands (each one's speed peak within the
other: a punch and the other hand's counter-swing), form an *episode*. Its samples are
recognized with the paper's model over the human candidates (:data:`HUMAN_CANDIDATES`: both
hands' positions, the head, both feet and the centre of mass) in the body's frame: the free
flyer is held at its first value over the episode (:func:`body_frame_motion`), so the world is
the pelvis frame at the episode's start, and the pelvis is passed as the contact (its six rows
are exactly the free flyer's, which no longer move). The feet that stay within
:data:`SUPPORT_TOLERANCE` in the world are reported as the support. A human is not a stack of
six position tasks, so the stack is never complete; the *task* of the episode is the first
candidate selected (the one the model explains best among those explaining a significant share,
the paper's rule). A point capture has no body model: its episodes are recognized over its
mapped points instead (:func:`recognize_point_episode`, :mod:`taskrec.human.point_episodes`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from taskrec.errors import TaskrecError
from taskrec.human.movements import Movement
from taskrec.human.paths import REFERENCE_FRAME, BodyPaths
from taskrec.human.point_episodes import PointRecognition, PointTask, recognize_points
from taskrec.models.jerk_stages import JerkStagesModel
from taskrec.motion import Motion
from taskrec.recognition.pipeline import MIN_SAMPLES as MIN_RECOGNITION_SAMPLES
from taskrec.recognition.pipeline import recognize
from taskrec.recognition.result import RecognitionResult, RecognizedTask
from taskrec.recognition.settings import RecognitionSettings
from taskrec.robot import Robot

#: The human model's candidate tasks: wrists (hand positions), head, feet, centre of mass.
HUMAN_CANDIDATES: tuple[dict[str, Any], ...] = (
    {"kind": "position", "frames": ["right_hand"]},
    {"kind": "position", "frames": ["left_hand"]},
    {"kind": "position", "frames": ["head"]},
    {"kind": "position", "frames": ["right_foot"]},
    {"kind": "position", "frames": ["left_foot"]},
    {"kind": "com", "dims": [0, 1, 2]},
)
#: Largest displacement [m] of a foot in the world over an episode for it to count as support.
SUPPORT_TOLERANCE = 0.03

#: An episode before recognition: ``(start, stop, movement indices)`` (:func:`group_movements`).
MovementGroup = tuple[int, int, list[int]]


def hand_candidate(hand: str) -> str:
    """Name of a hand's position candidate."""
    return f"position:{hand}"


def body_frame_motion(motion: Motion, samples: slice) -> Motion:
    """The samples of ``motion`` with the free flyer held at its first value: the body seen
    from its pelvis (the world is the pelvis frame at the first sample)."""
    q = motion.q[samples].copy()
    q[:, :7] = q[0, :7]
    return Motion(motion.t[samples], q, motion.robot, list(motion.joint_names))


def _recognition_window(start: int, stop: int, samples: int) -> slice:
    """Samples ``start..stop`` widened symmetrically (within the record) to the fewest samples
    recognition accepts."""
    while stop - start + 1 < MIN_RECOGNITION_SAMPLES and (start > 0 or stop < samples - 1):
        start, stop = max(0, start - 1), min(samples - 1, stop + 1)
    return slice(start, stop + 1)


def _foot_motion(paths: BodyPaths, samples: slice) -> dict[str, float]:
    """Each foot's largest displacement in the world over ``samples`` [m]."""
    return {
        foot: float(np.max(np.linalg.norm(path[samples] - path[samples][0], axis=1)))
        for foot, path in paths.feet.items()
    }


@dataclass
class Episode:
    """One hand movement, or two simultaneous ones, recognized together.

    Attributes:
        start: First sample.
        stop: Last sample (inclusive).
        segments: Indices of its movements in the clip's movement list.
        window: The samples recognized (``start..stop`` widened to recognition's minimum).
        result: Recognition on the body-frame motion of ``window`` (of a point capture: over
            its points, :class:`~taskrec.human.point_episodes.PointRecognition`); None when
            recognition refused it (``error`` says why).
        foot_motion: Foot alias -> largest displacement in the world over ``window`` [m].
        error: Recognition's one-line refusal, or None.
    """

    start: int
    stop: int
    segments: list[int]
    window: slice
    result: RecognitionResult | PointRecognition | None
    foot_motion: dict[str, float]
    error: str | None = None

    @property
    def task(self) -> str | None:
        """Name of the task selected first (the episode's task), None when none is."""
        if self.result is None:
            return None
        first = [t for t in self.result.tasks if t.selected == 1]
        return first[0].name if first else None

    def selection(self) -> list[RecognizedTask | PointTask]:
        """The recognized tasks in selection order (empty when recognition refused)."""
        if self.result is None:
            return []
        tasks: list[RecognizedTask | PointTask] = list(self.result.tasks)
        return sorted(tasks, key=lambda task: task.selected)

    @property
    def support(self) -> list[str]:
        """The feet that stay within :data:`SUPPORT_TOLERANCE` in the world."""
        return [foot for foot, d in self.foot_motion.items() if d <= SUPPORT_TOLERANCE]


def _simultaneous(a: Movement, b: Movement) -> bool:
    """True for two movements of different hands whose speed peaks each fall within the other."""
    return a.hand != b.hand and a.start <= b.peak <= a.stop and b.start <= a.peak <= b.stop


def group_movements(movements: list[Movement]) -> list[MovementGroup]:
    """Episodes: each movement alone, or with the other hand's simultaneous one (speed peaks
    each within the other); ``(start, stop, indices)`` per episode, by start. A hand's
    movements do not overlap, so a movement has at most one simultaneous partner."""
    groups: list[MovementGroup] = []
    taken: set[int] = set()
    for k, seg in enumerate(movements):
        if k in taken:
            continue
        partners = [
            j
            for j in range(k + 1, len(movements))
            if j not in taken and _simultaneous(seg, movements[j])
        ]
        members = [k, *partners[:1]]
        taken.update(members)
        start = min(movements[j].start for j in members)
        stop = max(movements[j].stop for j in members)
        groups.append((start, stop, members))
    return groups


def recognize_episode(
    robot: Robot,
    motion: Motion,
    paths: BodyPaths,
    group: MovementGroup,
    settings: RecognitionSettings | None = None,
) -> Episode:
    """Recognize one episode's tasks (see the module doc) with the paper's model; an episode
    recognition refuses (too short, or not moving beyond its estimated noise) keeps the
    refusal's message instead of a result."""
    start, stop, members = group
    window = _recognition_window(start, stop, len(motion))
    feet = _foot_motion(paths, window)
    try:
        result = recognize(
            robot,
            body_frame_motion(motion, window),
            contacts=[REFERENCE_FRAME],
            candidates=[dict(c) for c in HUMAN_CANDIDATES],
            model=JerkStagesModel(mode="axis"),
            settings=settings,
        )
    except TaskrecError as exc:
        return Episode(start, stop, members, window, None, feet, str(exc))
    return Episode(start, stop, members, window, result, feet)


def recognize_point_episode(
    paths: BodyPaths, group: MovementGroup, settings: RecognitionSettings | None = None
) -> Episode:
    """Recognize one episode of a point capture over its mapped points
    (:func:`~taskrec.human.point_episodes.recognize_points`); a refusal is kept as for
    :func:`recognize_episode`."""
    start, stop, members = group
    window = _recognition_window(start, stop, len(paths.t))
    feet = _foot_motion(paths, window)
    try:
        result = recognize_points(paths, window, settings)
    except TaskrecError as exc:
        return Episode(start, stop, members, window, None, feet, str(exc))
    return Episode(start, stop, members, window, result, feet)
