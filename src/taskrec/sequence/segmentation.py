"""Sequential recognition: a long motion as a sequence of stacks (section V.B of the paper).

:func:`segment` finds the instants where the stack that explains the motion changes and
recognizes the stack of each segment, in three steps:

1. **Candidate switches** (:mod:`taskrec.sequence.switches`): peaks of a two-sided break
   statistic of the joint velocity's local linear trend. A change of the stack changes the
   control law, which breaks the velocity (abrupt switch) or its slope (continuous switch);
   the statistic is the likelihood ratio of such a break, so it is cheap, local and calibrated
   by the noise.
2. **Recognition** of each piece between candidates (:func:`taskrec.recognize`), the first
   ``settle`` seconds after a switch left out: a continuous switch blends the old law into the
   new one there, and no single exponential describes it.
3. **Keep or drop**, by backward elimination (weakest candidate first, each tested between
   its neighbours still standing): a candidate is a switch when, for one of the tasks
   recognized on either side, one control law ``ṡ = -λ(s - s*)`` on both sides fits
   significantly worse than one per side (:mod:`taskrec.sequence.law_break`, a Chow test with
   the noise and the residuals' correlation accounted for). A push, a removal, a new target or
   a new gain changes some task's law; a peak that only reflects how the motion curves changes
   none, and is dropped. Each final segment is then recognized as a whole.

This is a greedy, penalized search: each step is a likelihood-ratio decision, the thresholds
are significance levels (not durations), and the only durations are the shortest segment and
the settling time of a switch, both properties of the controller, not of a scenario.

The machinery of a run is :class:`~taskrec.sequence.segmenter.Segmenter`; the result types are
in :mod:`taskrec.sequence.segments` and the settings in :mod:`taskrec.sequence.settings`.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from taskrec.arguments import require, require_names, require_number, require_optional
from taskrec.errors import MotionError, SettingsError
from taskrec.models.base import TemporalModel
from taskrec.motion import Motion
from taskrec.recognition.candidates import check_candidates
from taskrec.recognition.pipeline import MIN_SAMPLES, check_arguments, checked_settings
from taskrec.recognition.result import RecognitionResult
from taskrec.recognition.settings import RecognitionSettings, settings_to_dict
from taskrec.robot import Robot
from taskrec.sequence.phase_contacts import phase_contacts
from taskrec.sequence.segmenter import Segmenter
from taskrec.sequence.segments import (
    Segment,
    SegmentationResult,
    SwitchDecision,
)
from taskrec.sequence.settings import SegmentationSettings
from taskrec.tasks import build_task
from taskrec.velocity import joint_velocities

if TYPE_CHECKING:
    from taskrec.recognition.candidates import CandidateLike

__all__ = [
    "remaining_speed",
    "segment",
]


def segment(
    robot: Robot,
    motion: Motion,
    contacts: Sequence[str] | None = None,
    candidates: Sequence[CandidateLike] | None = None,
    model: TemporalModel | None = None,
    settings: SegmentationSettings | None = None,
) -> SegmentationResult:
    """Cut ``motion`` where the stack of tasks changes and recognize each segment's stack.

    Args:
        robot: The robot the motion is of.
        motion: The observed motion.
        contacts: Frames held fixed (as for :func:`taskrec.recognize`); detected when None.
        candidates: Candidates (:class:`~taskrec.recognition.candidates.Candidate` or their
            mappings); the robot's default library when None.
        model: Temporal model of a task's trajectory (exponential decay by default).
        settings: :class:`SegmentationSettings`.

    Returns:
        Contiguous segments covering the motion, in time order, each with its stack.
    """
    motion = check_arguments(robot, motion, contacts, candidates, model)
    settings = _checked_settings(robot, settings, candidates)
    if len(motion) < MIN_SAMPLES:
        raise MotionError(f"too few samples to segment: {len(motion)} (at least {MIN_SAMPLES})")
    frames = settings.contact_frames
    phases = phase_contacts(robot, motion, frames) if contacts is None else None
    run = Segmenter(robot, motion, contacts, candidates, model, settings, phases=phases)
    peaks, stat = run.statistic()
    cache: dict[tuple[int, int], RecognitionResult] = {}

    def stack(a: int, b: int) -> RecognitionResult:
        if (a, b) not in cache:
            cache[(a, b)] = run.recognize(a, b)
        return cache[(a, b)]

    gap = max(MIN_SAMPLES, round(settings.min_segment / motion.dt))
    cuts = phases.cuts(gap, len(motion)) if phases is not None else []
    tested = [int(c) for c in peaks if all(abs(int(c) - k) >= gap for k in cuts)]
    alive, decisions = _eliminate(run, tested, stat, stack, cuts)
    segments = [_segment(motion, a, b, stack(a, b)) for a, b in itertools.pairwise(alive)]
    info = {
        "samples": len(motion),
        "dt": motion.dt,
        "candidates": len(peaks),
        "switches": len(segments) - 1,
        "contact_changes": len(cuts),
        "settings": _settings_json(settings),
    }
    timeline = phases.timeline if phases is not None else None
    return SegmentationResult(robot.name, segments, decisions, info, stat, timeline)


#: The fields of :class:`SegmentationSettings` that are durations [s], with whether 0 is allowed.
_DURATIONS = {"min_segment": True, "settle": True, "window": False, "law_window": False}
#: Its fields that are probabilities, in ``(0, 1)``.
_PROBABILITIES = ("false_alarm", "significance")
#: Its other fields that are positive numbers.
_POSITIVE = ("contrast", "precision")


def _checked_settings(
    robot: Robot,
    settings: SegmentationSettings | None,
    candidates: Sequence[CandidateLike] | None,
) -> SegmentationSettings:
    """The settings of :func:`segment` (the default ones when None), every field checked:
    ``TypeError`` for a wrong Python type, :class:`~taskrec.errors.SettingsError` for a value
    out of range (a negative duration, a probability outside ``(0, 1)``); the candidates too
    (:func:`~taskrec.recognition.candidates.check_candidates`), before any work is done."""
    hint = "a taskrec SegmentationSettings"
    require_optional(settings, SegmentationSettings, "settings", hint)
    settings = settings or SegmentationSettings()
    for name, zero in _DURATIONS.items():
        value = require_number(getattr(settings, name), f"settings.{name}", "a number of seconds")
        if not (math.isfinite(value) and (value > 0 or (zero and value == 0))):
            low = ">= 0" if zero else "> 0"
            raise SettingsError(f"settings: '{name}' must be finite and {low} s, not {value!r}")
    for name in (*_PROBABILITIES, *_POSITIVE):
        value = require_number(getattr(settings, name), f"settings.{name}")
        high = 1.0 if name in _PROBABILITIES else math.inf
        if not (math.isfinite(value) and 0 < value < high):
            bounds = "in (0, 1)" if name in _PROBABILITIES else "finite and > 0"
            raise SettingsError(f"settings: '{name}' must be {bounds}, not {value!r}")
    if settings.contact_frames is not None:
        for frame in require_names(settings.contact_frames, "settings.contact_frames", "frame"):
            robot.frame_name(frame)
    require(
        settings.recognition, RecognitionSettings, "settings.recognition", "a RecognitionSettings"
    )
    recognition = checked_settings(settings.recognition)
    if candidates is not None:
        check_candidates(robot, candidates)
    if recognition is settings.recognition:
        return settings
    return replace(settings, recognition=recognition)


def _eliminate(
    run: Segmenter,
    peaks: list[int],
    stat: np.ndarray,
    stack: Callable[[int, int], RecognitionResult],
    cuts: Sequence[int] = (),
) -> tuple[list[int], list[SwitchDecision]]:
    """Backward elimination of the candidate switches ``peaks`` (sample indices; ``stat``: the
    break statistic's exceedance at every sample), around the contact changes ``cuts`` (kept
    without a test): the segment bounds that stand (first and last sample included) and every
    decision, in time order.

    Weakest candidate first, each tested between its neighbours still standing: spurious
    candidates are weak and go first, so a real switch is tested against real neighbours (not
    against a whole motion that holds other switches of the same task)."""
    t = run.motion.t
    alive = sorted({0, *peaks, *cuts, len(run.motion) - 1})
    decisions = [SwitchDecision(float(t[k]), float(stat[k]), True, "contacts", 0.0) for k in cuts]
    for split in sorted(peaks, key=lambda c: stat[c]):
        index = alive.index(split)
        test = run.judge_switch(alive[index - 1], split, alive[index + 1], stack)
        decisions.append(
            SwitchDecision(float(t[split]), float(stat[split]), test.kept, test.task, test.p_value)
        )
        if not test.kept:
            alive.remove(split)
    decisions.sort(key=lambda d: d.time)
    return alive, decisions


def remaining_speed(robot: Robot, motion: Motion, result: SegmentationResult) -> np.ndarray:
    """``‖P q̇‖`` at every sample [rad/s, tangent-space norm], ``P`` the null-space projector of
    the segment's contacts and recognized tasks (holds included): what each segment's stack
    leaves unexplained. Shape ``(T,)``."""
    motion = motion.check_robot(robot)
    v = joint_velocities(robot, motion).v
    out = np.zeros(len(motion))
    data = robot.model.createData()
    for seg in result.segments:
        robot.compute_kinematics(motion.q[seg.first], data)
        tasks = [build_task(robot, t.stack_entry(), data) for t in seg.result.tasks]
        frames = [robot.frame_id(c) for c in seg.result.contacts]
        for k in range(seg.first, seg.last + 1):
            robot.compute_kinematics(motion.q[k], data)
            rows = [pin.getFrameJacobian(robot.model, data, f, pin.LOCAL) for f in frames]
            rows += [task.jacobian(robot, data) for task in tasks]
            if not rows:
                out[k] = float(np.linalg.norm(v[k]))
                continue
            jac = np.vstack(rows)
            _, sing, vt = np.linalg.svd(jac, full_matrices=True)
            rank = int(np.count_nonzero(sing > 1e-6 * max(float(sing[0]), 1e-12)))
            out[k] = float(np.linalg.norm(vt[rank:] @ v[k]))
    return out


def _settings_json(settings: SegmentationSettings) -> dict[str, Any]:
    """The settings as the segmentation JSON records them: every field, the recognition
    settings as a nested mapping (:func:`taskrec.recognition.settings.settings_to_dict`)."""
    out: dict[str, Any] = {k: v for k, v in vars(replace(settings)).items() if k != "recognition"}
    out["recognition"] = settings_to_dict(settings.recognition)
    return out


def _segment(motion: Motion, first: int, last: int, result: RecognitionResult) -> Segment:
    return Segment(float(motion.t[first]), float(motion.t[last]), result, first, last)
