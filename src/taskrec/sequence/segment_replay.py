"""Replay of a segmentation: each segment's recognized stack run in turn, switched at the cuts.

The replay starts from the motion's first observed configuration (clipped into the joint
limits) and is continuous, as the robot would run it: at each cut the next segment's stack is
built from the configuration the replay has reached there (not from the observed one, so what
one segment misses carries over into the next), and runs from the next control step on (an
abrupt switch). A segment's stack is its contacts, held where they are at the cut, then its
recognized tasks in priority order (holds included), with their recognized gains and absolute
targets: what a segmentation file records. Asked (``unsupported=True``), every task its
recognition pushed is replayed instead
(:attr:`~taskrec.recognition.result.RecognitionResult.found`: the tasks left out without
evidence or support too, at their priority; a short segment may leave a true task out, but the
tasks without evidence of a segment that no stack explains are mostly made up).
A gain the discrete loop cannot run (``gain · dt >= 1``, from a fit on a few samples) is capped
at ``MAX_GAIN_STEP / dt`` and listed; a task whose error is undefined at a step (a gazed point
behind the head) is left out there (:mod:`taskrec.recognition.replay_run`).

The report (:class:`SegmentationReplay`): the joint RMS overall and per segment, each segment's
task RMS, and the "never moving" baseline beside them (holding the first configuration for the
whole motion), which a replay that explains the motion beats by far.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from taskrec.control.controller import StackOfTasks
from taskrec.errors import TaskrecError
from taskrec.motion import Motion
from taskrec.recognition.replay import (
    joint_measures,
    replay_stack,
    start_configuration,
    task_rms,
)
from taskrec.recognition.replay_run import LeftOut, Phase, run_phases
from taskrec.recognition.result import RecognitionResult
from taskrec.robot import Robot
from taskrec.sequence.descriptors import MAX_GAIN_STEP
from taskrec.sequence.segments import SegmentationResult


@dataclass
class SegmentReplay:
    """One segment of a replayed segmentation.

    Attributes:
        start: Start time [s] (the motion's clock).
        end: End time [s].
        first: Index of its first sample in the motion.
        last: Index of its last sample (shared with the next segment).
        tasks: Names of the tasks its stack ran, in priority order (contacts not included).
        joint_rms: Joint RMS [rad] of the replay against the motion over its samples.
        still_rms: Joint RMS [rad] of holding the motion's first configuration, over them.
        task_rms: Per task of its stack, RMS of ``‖e_replayed - e_observed‖`` over its samples
            (task units; NaN where the error is nowhere defined).
        left_out: Tasks left out of its stack where their error was undefined.
        capped: Tasks whose gain was capped at ``MAX_GAIN_STEP / dt``.
    """

    start: float
    end: float
    first: int
    last: int
    tasks: list[str]
    joint_rms: float
    still_rms: float
    task_rms: dict[str, float]
    left_out: list[LeftOut] = field(default_factory=list)
    capped: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        """The measures as a JSON-ready dictionary (NaN as None)."""
        return {
            "start": self.start,
            "end": self.end,
            "tasks": list(self.tasks),
            "joint_rms": self.joint_rms,
            "still_rms": self.still_rms,
            "task_rms": {k: None if np.isnan(v) else v for k, v in self.task_rms.items()},
            "left_out": [item.to_dict() for item in self.left_out],
            "capped": list(self.capped),
        }


@dataclass
class SegmentationReplay:
    """A replayed segmentation and how far it is from the observed motion.

    Attributes:
        motion: The replayed motion (the observed one's times).
        joint_rms: RMS over samples and joints of the joint-angle difference [rad].
        joint_max: Largest joint-angle difference [rad].
        base_rms: RMS of the free flyer's translation difference [m] (0 without one).
        still_rms: The "never moving" baseline: joint RMS [rad] of holding the first
            configuration for the whole motion.
        segments: Per segment, in time order.
    """

    motion: Motion
    joint_rms: float
    joint_max: float
    base_rms: float
    still_rms: float
    segments: list[SegmentReplay]

    @property
    def left_out(self) -> list[tuple[int, LeftOut]]:
        """Every task left out, with the index of its segment."""
        return [(i, item) for i, seg in enumerate(self.segments) for item in seg.left_out]

    def to_dict(self) -> dict[str, Any]:
        """The measures (not the motion) as a JSON-ready dictionary."""
        return {
            "joint_rms": self.joint_rms,
            "joint_max": self.joint_max,
            "base_rms": self.base_rms,
            "still_rms": self.still_rms,
            "segments": [seg.to_dict() for seg in self.segments],
        }


def replay_segmentation(
    robot: Robot, segmentation: SegmentationResult, motion: Motion, unsupported: bool = False
) -> SegmentationReplay:
    """Replay ``segmentation`` of ``motion`` stack after stack and compare (module doc);
    with ``unsupported``, each segment's tasks left out without evidence or support too.

    The segments are located on ``motion`` by their times: they must cover it, contiguous,
    each bound a sample time (within half a period), as :func:`taskrec.segment` makes them."""
    if segmentation.robot != robot.name:
        raise TaskrecError(
            f"the segmentation is for robot '{segmentation.robot}', not '{robot.name}'"
        )
    motion = motion.check_robot(robot)
    bounds = segment_bounds(segmentation, motion)
    dt = motion.dt
    capped: list[list[str]] = [[] for _ in bounds]
    phases = [
        Phase(b - a, _builder(robot, seg.result, dt, capped[i], unsupported))
        for i, ((a, b), seg) in enumerate(zip(bounds, segmentation.segments, strict=True))
    ]
    q0 = start_configuration(robot, motion)
    run = run_phases(robot, q0, dt, phases, motion.t)
    replayed = Motion(motion.t.copy(), run.q, motion.robot, list(robot.joint_names))
    total = joint_measures(robot, motion.q, run.q, q0)
    segments = [
        _segment_report(robot, motion, run.q, q0, bounds[i], run.stacks[i])
        for i in range(len(bounds))
    ]
    for seg, left_out, names in zip(segments, run.left_out, capped, strict=True):
        seg.left_out, seg.capped = left_out, names
    return SegmentationReplay(
        replayed, total.rms, total.max, total.base_rms, total.still_rms, segments
    )


def _segment_report(
    robot: Robot,
    motion: Motion,
    replayed: np.ndarray,
    start: np.ndarray,
    bounds: tuple[int, int],
    stack: StackOfTasks,
) -> SegmentReplay:
    """The measures of one segment, samples ``bounds`` (first and last included) of the
    observed ``motion`` and of the ``replayed`` configurations ``(T, nq)``; ``start`` ``(nq,)``
    the configuration the never-moving baseline holds."""
    a, b = bounds
    part = slice(a, b + 1)
    joints = joint_measures(robot, motion.q[part], replayed[part], start)
    tasks = [t for t in stack.tasks if not t.name.startswith("contact:")]
    return SegmentReplay(
        start=float(motion.t[a]),
        end=float(motion.t[b]),
        first=a,
        last=b,
        tasks=[t.name for t in tasks],
        joint_rms=joints.rms,
        still_rms=joints.still_rms,
        task_rms=task_rms(robot, motion.q[part], replayed[part], tasks),
    )


def segment_bounds(segmentation: SegmentationResult, motion: Motion) -> list[tuple[int, int]]:
    """The first and last sample index of each segment on ``motion``, found from the segments'
    times; refuses segments that do not cover the motion contiguously at its sample times."""
    t = motion.t
    tolerance = motion.dt / 2

    def index(time: float, what: str) -> int:
        k = int(np.argmin(np.abs(t - time)))
        if abs(t[k] - time) > tolerance:
            raise TaskrecError(
                f"{what} = {time:g} s is no sample time of the motion "
                f"({t[0]:g}-{t[-1]:g} s every {motion.dt:g} s): not the motion segmented"
            )
        return k

    segments = segmentation.segments
    if not segments:
        raise TaskrecError("the segmentation has no segments to replay")
    bounds = [
        (index(s.start, f"segments[{i}].start"), index(s.end, f"segments[{i}].end"))
        for i, s in enumerate(segments)
    ]
    if bounds[0][0] != 0 or bounds[-1][1] != len(t) - 1:
        raise TaskrecError(
            f"the segments cover {segments[0].start:g}-{segments[-1].end:g} s, the motion "
            f"{t[0]:g}-{t[-1]:g} s: not the motion segmented"
        )
    for i in range(1, len(bounds)):
        if bounds[i][0] != bounds[i - 1][1] or bounds[i][1] <= bounds[i][0]:
            raise TaskrecError(
                f"segments[{i}] starts at {segments[i].start:g} s, not where segments[{i - 1}] "
                f"ends ({segments[i - 1].end:g} s), or ends before it starts"
            )
    return bounds


def _builder(
    robot: Robot, result: RecognitionResult, dt: float, capped: list[str], unsupported: bool
) -> Callable[[np.ndarray], StackOfTasks]:
    """How a segment's stack is built at the configuration ``(nq,)`` the replay reaches at its
    start (module doc; ``unsupported``: with the tasks left out without evidence or support);
    the names of the tasks whose gain it caps are appended to ``capped``."""
    stacked = result
    if unsupported:
        found = sorted(result.found, key=lambda task: task.priority)
        stacked = replace(result, tasks=found, unsupported=[])
    limit = MAX_GAIN_STEP / dt

    def build(q: np.ndarray) -> StackOfTasks:
        stack = replay_stack(robot, stacked, q, dt, undefined_ok=True)
        for task in stack.tasks:
            if task.gain * dt >= 1.0 and not task.name.startswith("contact:"):
                task.gain = limit
                capped.append(task.name)
        return stack

    return build
