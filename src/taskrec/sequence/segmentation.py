"""Sequential recognition: a long motion as a sequence of stacks (section V.B of the paper).

:func:`segment` finds the instants where the stack that explains the motion changes and
recognizes the stack of each segment, in three steps:

1. **Candidate switches** (:mod:`taskrec.switches`): peaks of a two-sided break statistic of the
   joint velocity's local linear trend. A change of the stack changes the control law, which
   breaks the velocity (abrupt switch) or its slope (continuous switch); the statistic is the
   likelihood ratio of such a break, so it is cheap, local and calibrated by the noise.
2. **Recognition** of each piece between candidates (:func:`taskrec.recognize`), the first
   ``settle`` seconds after a switch left out: a continuous switch blends the old law into the
   new one there, and no single exponential describes it.
3. **Keep or drop**, by backward elimination (weakest candidate first, each tested between
   its neighbours still standing): a candidate is a switch when, for one of the tasks
   recognized on either side, one control law ``ṡ = -λ(s - s*)`` on both sides fits
   significantly worse than one per side (:mod:`taskrec.law_break`, a Chow test with the noise
   and the residuals' correlation accounted for). A push, a removal, a new target or a new gain
   changes some task's law; a peak that only reflects how the motion curves changes none, and
   is dropped. Each final segment is then recognized as a whole.

This is a greedy, penalized search: each step is a likelihood-ratio decision, the thresholds
are significance levels (not durations), and the only durations are the shortest segment and
the settling time of a switch, both properties of the controller, not of a scenario.
"""

from __future__ import annotations

import itertools
import json
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from taskrec.errors import MotionError, StillMotionError, TaskrecError
from taskrec.models.base import TemporalModel
from taskrec.motion import Motion
from taskrec.outputs import write_file
from taskrec.recognition.pipeline import MIN_SAMPLES, recognize
from taskrec.recognition.result import RecognitionResult, RecognizedTask
from taskrec.recognition.settings import RecognitionSettings
from taskrec.robot import Robot
from taskrec.sequence.law_break import LAW_PRECISION, chow_test
from taskrec.sequence.switches import (
    MIN_HALF_WINDOW,
    break_statistic,
    candidate_switches,
    exceedance,
)
from taskrec.tasks import build_task
from taskrec.velocity import (
    differences_noise,
    forward_differences,
    joint_velocities,
    smoothing_window,
)

#: Encoder noise σ assumed at least [rad]: finer than any encoder (20-bit: 6e-6 rad), so that a
#: noise-free motion still has a finite noise level.
SIGMA_FLOOR = 1e-6


@dataclass(frozen=True)
class SegmentationSettings:
    """Settings of :func:`segment`.

    Attributes:
        min_segment: Shortest segment [s]; candidate switches are at least this far apart.
        settle: Time after a switch left out of fits [s] (7 time constants of the default
            continuous switch, 0.02 s: what remains of the old law is 0.1 %; 0 for abrupt
            switches).
        window: Half-width of the break statistic's long windows [s] (the short ones are 4
            samples).
        false_alarm: Per-sample false-alarm probability of a candidate under noise alone.
        contrast: A candidate's statistic must exceed this multiple of the statistic's median.
        significance: p-value below which a task's law break keeps a switch.
        law_window: Longest averaging window of the law-break test [s] (the window is the
            velocity smoothing's, which the noise sets, up to this; at σ = 1e-3 rad a hand's
            rate over 0.05 s varies less than three times its noise, over 0.1 s it does not).
        precision: Relative precision of the control law in noise-free data.
        recognition: Settings of each segment's recognition.
    """

    min_segment: float = 0.3
    settle: float = 0.15
    window: float = 0.06
    false_alarm: float = 1e-6
    contrast: float = 10.0
    significance: float = 1e-6
    law_window: float = 0.1
    precision: float = LAW_PRECISION
    recognition: RecognitionSettings = field(default_factory=RecognitionSettings)


@dataclass
class Segment:
    """One segment of a motion and its recognized stack.

    Attributes:
        start: Start time [s] (the motion's own clock).
        end: End time [s]; the next segment starts there.
        result: The stack recognized on the segment (no tasks when it does not move).
        first: Index of the segment's first sample in the motion.
        last: Index of its last sample (shared with the next segment).
    """

    start: float
    end: float
    result: RecognitionResult
    first: int
    last: int

    def to_dict(self) -> dict[str, Any]:
        """The segment as in the segmentation JSON."""
        content = self.result.to_dict()
        return {
            "start": self.start,
            "end": self.end,
            "tasks": content["tasks"],
            "contacts": content["contacts"],
            "remaining_motion": content["remaining_motion"],
            "complete": content["complete"],
        }

    @property
    def task_names(self) -> list[str]:
        """Names of the segment's moving tasks."""
        return [t.name for t in self.result.moving]


@dataclass(frozen=True)
class SwitchDecision:
    """What became of one candidate switch.

    Attributes:
        time: Instant [s].
        statistic: Exceedance of the joint-velocity break statistic there (above 1: detected).
        kept: True when it separates two segments.
        task: The task whose law breaks most there ('' when none is significant).
        p_value: That task's Chow-test p-value.
    """

    time: float
    statistic: float
    kept: bool
    task: str
    p_value: float


@dataclass
class SegmentationResult:
    """A motion cut into segments, each with its stack.

    Attributes:
        robot: Name of the robot.
        segments: Contiguous segments in time order.
        switches: Every candidate switch and its fate.
        info: Run details.
        statistic: Exceedance of the joint-velocity break statistic at every sample (above 1:
            a candidate), shape ``(T,)`` (not in
            the JSON).
    """

    robot: str
    segments: list[Segment]
    switches: list[SwitchDecision]
    info: dict[str, Any] = field(default_factory=dict)
    statistic: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)

    @property
    def switch_times(self) -> list[float]:
        """Instants [s] where one segment ends and the next starts."""
        return [s.start for s in self.segments[1:]]

    def to_dict(self) -> dict[str, Any]:
        """The JSON-ready dictionary: ``robot``, ``segments``, ``switches``, ``info``."""
        return {
            "robot": self.robot,
            "segments": [s.to_dict() for s in self.segments],
            "switches": [vars(s).copy() for s in self.switches],
            "info": dict(self.info),
        }

    def to_json(self, indent: int | None = 2) -> str:
        """The result as JSON text."""
        return json.dumps(self.to_dict(), indent=indent)


def save_segmentation(
    result: SegmentationResult, path: str | Path, overwrite: bool = False
) -> Path:
    """Write a segmentation as JSON, atomically; refuses to replace a file unless ``overwrite``."""
    return write_file(Path(path), result.to_json().encode("utf-8"), overwrite)


def load_segments(path: str | Path) -> list[dict[str, Any]]:
    """The segments of a segmentation JSON file (``start``, ``end``, ``tasks`` each)."""
    path = Path(path)
    try:
        content = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise TaskrecError(f"{path}: not a readable segmentation file ({exc})") from None
    segments = content.get("segments") if isinstance(content, dict) else None
    if not isinstance(segments, list):
        raise TaskrecError(f"{path}: not a segmentation file (needs 'segments')")
    return segments


class Segmenter:
    """The state of one segmentation run (see the module doc)."""

    def __init__(
        self,
        robot: Robot,
        motion: Motion,
        contacts: Sequence[str] | None,
        candidates: Sequence[dict[str, Any]] | None,
        model: TemporalModel | None,
        settings: SegmentationSettings,
        raw: np.ndarray | None = None,
    ) -> None:
        """``raw``: the motion's forward-difference velocities when already known (last row
        repeated, as :func:`taskrec.velocity.forward_differences` gives them)."""
        self.robot = robot
        self.motion = motion
        self.contacts = contacts
        self.candidates = candidates
        self.model = model
        self.settings = settings
        self.dt = motion.dt
        self.settle = round(settings.settle / self.dt)
        self.half = max(MIN_HALF_WINDOW, round(settings.window / self.dt))
        # Raw forward differences: exact for a discrete controller, and unbiased (a smoothing
        # filter would bend each task's law by an amount that depends on its rate).
        if raw is None:
            self.raw = forward_differences(robot, motion.t, motion.q)
        else:
            self.raw = raw
        sigma_q = differences_noise(motion.t, self.raw)
        # forward difference of white noise
        self.sigma_raw = np.sqrt(2.0) * np.maximum(sigma_q, SIGMA_FLOOR) / self.dt
        smoothing = settings.recognition.window or smoothing_window(self.raw, sigma_q, self.dt)
        self.law_window = max(1, min(smoothing, round(settings.law_window / self.dt)))

    def statistic(self, tail: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Candidate switch indices and the break statistic at every sample; candidates are
        at least ``min_segment`` from the start and ``tail`` samples from the end (also
        ``min_segment`` when None)."""
        motion = self.motion
        raw, sigma_v = self.raw[:-1], self.sigma_raw
        coarse = break_statistic(raw, sigma_v, self.half)
        fine = break_statistic(raw, sigma_v, MIN_HALF_WINDOW)
        gap = max(MIN_SAMPLES, round(self.settings.min_segment / self.dt))
        peaks = candidate_switches(
            coarse, fine, gap, self.settings.false_alarm, self.settings.contrast
        )
        stat = exceedance(coarse, self.settings.false_alarm, self.settings.contrast)
        last = len(motion) - 1
        peaks = peaks[(peaks >= gap) & (peaks <= last - (gap if tail is None else tail))]
        return peaks, np.append(stat, 0.0)  # one value per sample

    def recognize(self, first: int, last: int) -> RecognitionResult:
        """The stack of samples ``first .. last``, without the settling time after a switch."""
        start = first + self.settle if first > 0 else first
        if last - start + 1 < MIN_SAMPLES:
            start = first
        piece = Motion(
            self.motion.t[start : last + 1],
            self.motion.q[start : last + 1],
            self.motion.robot,
            list(self.motion.joint_names),
        )
        try:
            return recognize(
                self.robot,
                piece,
                self.contacts,
                self.candidates,
                self.model,
                self.settings.recognition,
            )
        except StillMotionError:
            contacts = list(self.contacts or [])
            return RecognitionResult(self.robot.name, contacts, [], [], {"criterion": "still"})

    def task_series(
        self, tasks: list[RecognizedTask], first: int, last: int
    ) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """Per task, over samples ``first .. last`` (shapes ``(n, m)``; the tasks built from
        their recognized entries): the error averaged over the ``W`` samples before each sample,
        ``s̄_k = mean(e_{k-W} .. e_{k-1})``; the rate over the ``W`` samples after it,
        ``ṡ_k = (e_{k+W} - e_k) / (W Δt)``; and that rate's predicted noise variance.

        Under a task's discrete law ``e_{k+1} - e* = (1 - λΔt)(e_k - e*)`` both are affine in
        the same decaying term, so ``ṡ = a + b s̄`` holds exactly; the two windows share no
        sample, so the rate's noise is not correlated with the regressor's (which would bias
        the slope towards -1/Δt); and ``W`` (the noise-adapted smoothing window) averages the
        noise down. Rows within ``W`` of the ends repeat the nearest valid row."""
        robot = self.robot
        data = robot.model.createData()
        robot.compute_kinematics(self.motion.q[first], data)
        built = [build_task(robot, t.stack_entry(), data) for t in tasks]
        n = last - first + 1
        values = [np.empty((n, task.dim)) for task in built]
        noises = [np.empty((n, task.dim)) for task in built]
        variance = (self.sigma_raw * self.dt) ** 2 / 2.0  # encoder noise σ_q²
        for k in range(n):
            robot.compute_kinematics(self.motion.q[first + k], data)
            for i, task in enumerate(built):
                jacobian = task.jacobian(robot, data)
                values[i][k] = task.error(robot, data)
                noises[i][k] = jacobian**2 @ variance
        w = max(1, min(self.law_window, (n - 1) // 4))
        out = []
        for e, noise in zip(values, noises, strict=True):
            cumulative = np.vstack([np.zeros((1, e.shape[1])), np.cumsum(e, axis=0)])
            rows = np.clip(np.arange(n), w, n - 1 - w)
            before = (cumulative[rows] - cumulative[rows - w]) / w
            rate = (e[rows + w] - e[rows]) / (w * self.dt)
            rate_noise = (noise[rows + w] + noise[rows]) / (w * self.dt) ** 2
            out.append((before, rate, rate_noise))
        return out

    def law_break(
        self, tasks: list[RecognizedTask], first: int, split: int, last: int
    ) -> tuple[str, float]:
        """The task whose law breaks most at ``split`` over ``first .. last``, and its p-value."""
        if not tasks:
            return "", 1.0
        tasks = _without_combined(_with_parts(tasks))
        series = self.task_series(tasks, first, last)
        best, best_p, best_f = "", 1.0, -1.0
        for task, (s, sdot, noise) in zip(tasks, series, strict=True):
            lead = self.settle if first > 0 else 0
            # The windows reach ``W`` samples on each side; and the candidate's place is known
            # to its own window (``half``).
            reach = self.law_window + self.half
            test = chow_test(
                s,
                sdot,
                split - first,
                max(self.settle, reach),
                self.settings.precision,
                noise,
                reach,
                max(lead, self.law_window),
            )
            if test.p_value < best_p or (test.p_value == best_p and test.statistic > best_f):
                best, best_p, best_f = task.name, test.p_value, test.statistic
        return best, best_p


def segment(
    robot: Robot,
    motion: Motion,
    contacts: Sequence[str] | None = None,
    candidates: Sequence[dict[str, Any]] | None = None,
    model: TemporalModel | None = None,
    settings: SegmentationSettings | None = None,
) -> SegmentationResult:
    """Cut ``motion`` where the stack of tasks changes and recognize each segment's stack.

    Args:
        robot: The robot the motion is of.
        motion: The observed motion.
        contacts: Frames held fixed (as for :func:`taskrec.recognize`); detected when None.
        candidates: Candidate entries; the robot's default library when None.
        model: Temporal model of a task's trajectory (exponential decay by default).
        settings: :class:`SegmentationSettings`.

    Returns:
        Contiguous segments covering the motion, in time order, each with its stack.
    """
    settings = settings or SegmentationSettings()
    motion = motion.check_robot(robot)
    if len(motion) < MIN_SAMPLES:
        raise MotionError(f"too few samples to segment: {len(motion)} (at least {MIN_SAMPLES})")
    run = Segmenter(robot, motion, contacts, candidates, model, settings)
    peaks, stat = run.statistic()
    last = len(motion) - 1
    alive = [0, *peaks.tolist(), last]
    decisions: list[SwitchDecision] = []
    cache: dict[tuple[int, int], RecognitionResult] = {}

    def stack(a: int, b: int) -> RecognitionResult:
        if (a, b) not in cache:
            cache[(a, b)] = run.recognize(a, b)
        return cache[(a, b)]

    # Backward elimination, weakest candidate first, each tested between its neighbours still
    # standing: spurious candidates are weak and go first, so a real switch is tested against
    # real neighbours (not against a whole motion that holds other switches of the same task).
    for split in sorted(peaks.tolist(), key=lambda c: stat[c]):
        index = alive.index(split)
        before, after = alive[index - 1], alive[index + 1]
        current, following = stack(before, split), stack(split, after)
        tasks = union_tasks(current.tasks, following.tasks)
        name, p_value = run.law_break(tasks, before, split, after)
        kept = p_value < settings.significance and not same_stack(current, following)
        decisions.append(
            SwitchDecision(float(motion.t[split]), float(stat[split]), kept, name, p_value)
        )
        if not kept:
            alive.remove(split)
    decisions.sort(key=lambda d: d.time)
    segments = [_segment(motion, a, b, stack(a, b)) for a, b in itertools.pairwise(alive)]
    info = {
        "samples": len(motion),
        "dt": motion.dt,
        "candidates": len(peaks),
        "switches": len(segments) - 1,
        "settings": {k: v for k, v in vars(replace(settings)).items() if k != "recognition"},
    }
    return SegmentationResult(robot.name, segments, decisions, info, stat)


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


#: Two recognized moving tasks of the same name are the same instance when their gains agree
#: within this share and their targets within these distances [m, rad, m for a gaze point].
SAME_GAIN = 0.1
SAME_TARGET = {
    "position": 0.01,
    "com": 0.01,
    "relative_position": 0.01,
    "pose": 0.01,
    "orientation": 0.05,
    "posture": 0.05,
    "gaze": 0.05,
}


def same_stack(a: RecognitionResult, b: RecognitionResult) -> bool:
    """True when two recognized stacks have the same moving tasks with the same gains and
    targets (to :data:`SAME_GAIN` and :data:`SAME_TARGET`): the same stack instance, so that a
    law break between them is not a switch of the stack."""
    moving_a = {t.name: t for t in a.moving}
    moving_b = {t.name: t for t in b.moving}
    if set(moving_a) != set(moving_b):
        return False
    return all(same_instance(ta, moving_b[name]) for name, ta in moving_a.items())


def same_instance(a: RecognizedTask, b: RecognizedTask) -> bool:
    """True when two recognized moving tasks of the same kind have gains within
    :data:`SAME_GAIN` and targets within :data:`SAME_TARGET` (a task without a gain estimate
    is no known instance)."""
    if a.gain is None or b.gain is None:
        return False
    if abs(a.gain - b.gain) > SAME_GAIN * max(a.gain, b.gain):
        return False
    return target_distance(a, b) <= SAME_TARGET.get(a.kind, 0.01)


def target_distance(a: RecognizedTask, b: RecognizedTask) -> float:
    """Distance between the targets of two recognized tasks of the same kind [m or rad]: points
    and vectors by Euclidean norm, rotations by angle, poses by their translations."""
    if a.kind == "gaze":
        return float(np.linalg.norm(np.subtract(a.point or [], b.point or [])))
    if a.kind == "orientation":
        relative = np.asarray(a.target).T @ np.asarray(b.target)
        return float(np.linalg.norm(pin.log3(relative)))
    if a.kind == "pose":
        return float(np.linalg.norm(np.subtract(a.target["translation"], b.target["translation"])))
    return float(np.linalg.norm(np.subtract(a.target, b.target)))


def _without_combined(tasks: list[RecognizedTask]) -> list[RecognizedTask]:
    """``tasks`` without the relative positions of two frames whose positions are both among
    them: the hands' relative position of a stack on one side of a switch, with the two hands
    on the other, is the same motion named twice; it follows no law of its own (the hands'
    gains differ), so its misfit is no evidence of a switch, and the hands are tested."""
    names = {t.name for t in tasks}

    def covered(task: RecognizedTask) -> bool:
        return task.kind == "relative_position" and all(
            f"position:{frame}" in names for frame in task.frames
        )

    return [t for t in tasks if not covered(t)]


def _with_parts(tasks: list[RecognizedTask]) -> list[RecognizedTask]:
    """``tasks`` and, for each pose, its position and orientation parts: when only one part is
    driven (a pose recognized for a position task whose frame's rotation is dragged along), the
    whole pose follows no law but that part does."""
    out = list(tasks)
    names = {t.name for t in tasks}
    for task in tasks:
        if task.kind != "pose" or task.target is None:
            continue
        frame = task.frames[0]
        parts = [
            replace(
                task,
                name=f"position:{frame}",
                kind="position",
                dims=[0, 1, 2],
                target=list(task.target["translation"]),
            ),
            replace(
                task,
                name=f"orientation:{frame}",
                kind="orientation",
                dims=[],
                target=task.target["rotation"],
            ),
        ]
        out += [p for p in parts if p.name not in names]
    return out


def union_tasks(a: list[RecognizedTask], b: list[RecognizedTask]) -> list[RecognizedTask]:
    """Tasks of ``a`` then those of ``b`` not named in ``a``."""
    names = {t.name for t in a}
    return [*a, *(t for t in b if t.name not in names)]


def _segment(motion: Motion, first: int, last: int, result: RecognitionResult) -> Segment:
    return Segment(float(motion.t[first]), float(motion.t[last]), result, first, last)
