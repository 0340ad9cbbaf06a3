"""The emission of a segment in a transition model: where its recognized stack takes the
tracked frames, found by re-executing the stack (:mod:`taskrec.recognition.replay`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from taskrec.control.simulate import simulate
from taskrec.errors import TaskrecError
from taskrec.motion import Motion
from taskrec.recognition.replay import replay_stack
from taskrec.recognition.result import RecognitionResult
from taskrec.robot import Robot, position_limits
from taskrec.sequence.segments import Segment

#: Largest ``gain x dt`` a replayed task gets (:func:`segment_descriptors`).
MAX_GAIN_STEP = 0.5


def segment_descriptors(
    robot: Robot, motion: Motion, segments: Sequence[Segment], frames: Sequence[str]
) -> np.ndarray:
    """Where each segment's recognized stack takes each frame, from the segment's start.

    The segment's recognized stack (contacts, then its tasks in priority order, holds included)
    is re-executed from the segment's first configuration for the segment's duration
    (:func:`taskrec.recognition.replay.replay_stack`, gains capped at ``MAX_GAIN_STEP / dt``);
    a frame's descriptor is its position at the end of that replay minus its position at the
    start [m], world frame. A frame that no recognized
    task moves stays (almost) still, giving ~0. Working from the executed stack rather than from
    one task's target makes the descriptor independent of how the stack expresses a hand's
    motion (its position or pose, or its position relative to the other hand).

    Args:
        robot: The robot.
        motion: The segmented motion.
        segments: Its segments (:attr:`taskrec.sequence.segments.SegmentationResult.segments`).
        frames: Frames to follow, e.g. ``["left_hand", "right_hand"]``.

    Returns:
        Shape ``(len(segments), 3 * len(frames))``: per segment, each frame's (x, y, z)
        displacement in turn.
    """
    if not segments:
        raise TaskrecError("no segments to describe")
    ids = [robot.frame_id(f) for f in frames]
    lower, upper = position_limits(robot.model)
    data = robot.model.createData()
    out = np.zeros((len(segments), 3 * len(ids)))
    for k, seg in enumerate(segments):
        q0 = np.clip(motion.q[seg.first], lower, upper)
        duration = float(motion.t[seg.last] - motion.t[seg.first])
        if not seg.result.found or duration <= 0:
            continue
        stack = replay_stack(robot, _replayable(_found_stack(seg.result), motion.dt), q0, motion.dt)
        replayed = simulate(robot, q0, stack, motion.dt, duration)
        robot.compute_kinematics(replayed.q[0], data)
        before = [data.oMf[i].translation.copy() for i in ids]
        robot.compute_kinematics(replayed.q[-1], data)
        out[k] = np.concatenate(
            [data.oMf[i].translation - b for i, b in zip(ids, before, strict=True)]
        )
    return out


def _found_stack(result: RecognitionResult) -> RecognitionResult:
    """``result`` with the tasks left out without evidence back in their places (by priority):
    a segment's stack is recognized on fewer samples than a whole motion, and the descriptor
    replays every task its motion suggests."""
    if not result.unsupported:
        return result
    tasks = sorted(result.found, key=lambda task: task.priority)
    return replace(result, tasks=tasks, unsupported=[])


def _replayable(result: RecognitionResult, dt: float) -> RecognitionResult:
    """``result`` with every gain at most ``MAX_GAIN_STEP / dt``: a fit on a few noisy samples
    can give a gain the discrete loop cannot run (``gain x dt >= 1``); such a task reaches its
    target within a few steps, as it does at the largest runnable gain."""
    limit = MAX_GAIN_STEP / dt
    if all(t.gain is None or t.gain <= limit for t in result.tasks):
        return result
    tasks = [
        t if t.gain is None or t.gain <= limit else replace(t, gain=limit) for t in result.tasks
    ]
    return replace(result, tasks=tasks)
