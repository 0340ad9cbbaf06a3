"""The machinery of one segmentation run over one motion: its velocities and noise, the
candidate switches, each piece's stack, and the test that keeps or drops a switch.

:func:`taskrec.sequence.segmentation.segment` runs it once over a whole motion; the stream
(:mod:`taskrec.sequence.stream`) runs it over its buffer each time it looks at new samples.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from taskrec.errors import StillMotionError, TaskSpecError
from taskrec.models.base import TemporalModel
from taskrec.motion import Motion
from taskrec.recognition.pipeline import MIN_SAMPLES, recognize
from taskrec.recognition.result import POSE_KINDS, RecognitionResult, RecognizedTask
from taskrec.robot import Robot
from taskrec.sequence.instances import same_stack, union_tasks
from taskrec.sequence.law_break import chow_test
from taskrec.sequence.phase_contacts import PhaseContacts
from taskrec.sequence.settings import SegmentationSettings
from taskrec.sequence.switches import (
    MIN_HALF_WINDOW,
    break_statistic,
    exceedance,
    exceedance_peaks,
    place_peaks,
)
from taskrec.tasks import build_task
from taskrec.velocity import differences_noise, forward_differences, smoothing_window

if TYPE_CHECKING:
    import pinocchio as pin

    from taskrec.recognition.candidates import CandidateLike
    from taskrec.tasks.base import Task

#: Encoder noise σ assumed at least [rad]: finer than any encoder (20-bit: 6e-6 rad), so that a
#: noise-free motion still has a finite noise level.
SIGMA_FLOOR = 1e-6


@dataclass(frozen=True)
class SwitchTest:
    """The test of one candidate switch between two neighbours.

    Attributes:
        kept: True when the switch separates two segments: some task's law breaks there
            (p-value below the significance) and the stacks on either side differ.
        task: The task whose law breaks most there ('' when no task is tested).
        p_value: That task's Chow-test p-value.
        current: The stack recognized before the switch.
        following: The stack recognized after it.
    """

    kept: bool
    task: str
    p_value: float
    current: RecognitionResult
    following: RecognitionResult


class Segmenter:
    """The state of one segmentation run over ``motion`` (see the module doc).

    Attributes:
        dt: The motion's median sample period [s].
        settle: Settling time after a switch [samples].
        half: Half-width of the break statistic's long windows [samples].
        raw: Forward-difference joint velocities, shape ``(T, nv)`` (last row repeated).
        sigma_raw: Their noise σ per joint [rad/s], shape ``(nv,)``.
        law_window: Averaging window of the law-break test [samples] (computed when first
            read: the stream's scans need it only to test a candidate).
    """

    def __init__(
        self,
        robot: Robot,
        motion: Motion,
        contacts: Sequence[str] | None,
        candidates: Sequence[CandidateLike] | None,
        model: TemporalModel | None,
        settings: SegmentationSettings,
        raw: np.ndarray | None = None,
        phases: PhaseContacts | None = None,
    ) -> None:
        """``raw``: the motion's forward-difference velocities when already known (last row
        repeated, as :func:`taskrec.velocity.forward_differences` gives them); ``phases``: the
        contact phases whose contacts each piece is recognized with (instead of ``contacts``)."""
        self.robot = robot
        self.phases = phases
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
        self._sigma_q = differences_noise(motion.t, self.raw)  # encoder noise σ [rad]
        # forward difference of white noise
        self.sigma_raw = np.sqrt(2.0) * np.maximum(self._sigma_q, SIGMA_FLOOR) / self.dt

    @functools.cached_property
    def law_window(self) -> int:
        """Averaging window of the law-break test [samples]: the recognition's smoothing
        window (noise-adapted when not set), at most the settings' ``law_window``."""
        settings = self.settings
        smoothing = settings.recognition.window or smoothing_window(
            self.raw, self._sigma_q, self.dt
        )
        return max(1, min(smoothing, round(settings.law_window / self.dt)))

    def statistic(self, tail: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Candidate switch indices and the break statistic at every sample; candidates are
        at least ``min_segment`` from the start and ``tail`` samples from the end (also
        ``min_segment`` when None): the peaks of the long windows' statistic, placed by the
        short windows' one (:func:`taskrec.sequence.switches.candidate_switches`)."""
        raw, sigma_v = self.raw[:-1], self.sigma_raw
        false_alarm, contrast = self.settings.false_alarm, self.settings.contrast
        stat = exceedance(break_statistic(raw, sigma_v, self.half), false_alarm, contrast)
        gap = max(MIN_SAMPLES, round(self.settings.min_segment / self.dt))
        first, last = gap, len(self.motion) - 1 - (gap if tail is None else tail)
        peaks = exceedance_peaks(stat, gap)
        # Placing moves a peak by at most ``half`` samples: the short windows' statistic is
        # computed only when some peak may land within ``first .. last``.
        peaks = peaks[(peaks >= first - self.half) & (peaks <= last + self.half)]
        if peaks.size:
            fine = break_statistic(raw, sigma_v, MIN_HALF_WINDOW)
            peaks = place_peaks(peaks, exceedance(fine, false_alarm, contrast), self.half)
        peaks = peaks[(peaks >= first) & (peaks <= last)]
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
        contacts, settings = self.contacts, self.settings.recognition
        if self.phases is not None:
            contacts, slip = self.phases.for_piece(start, last)
            settings = replace(settings, contact_slip=max(settings.contact_slip, slip))
        try:
            return recognize(self.robot, piece, contacts, self.candidates, self.model, settings)
        except StillMotionError:
            contacts = list(contacts or [])
            return RecognitionResult(self.robot.name, contacts, [], [], {"criterion": "still"})

    def _task_series(
        self, tasks: list[RecognizedTask], first: int, last: int
    ) -> list[tuple[np.ndarray, np.ndarray, np.ndarray] | None]:
        """Per task, over samples ``first .. last`` (shapes ``(n, m)``; the tasks built from
        their recognized entries; None for a task whose error is undefined on some of them, a
        gazed point behind the head): the error averaged over the ``W`` samples before each sample,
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
        built = [_built(robot, t, data) for t in tasks]
        n = last - first + 1
        values = [np.empty((n, task.dim if task else 0)) for task in built]
        noises = [np.empty((n, task.dim if task else 0)) for task in built]
        variance = (self.sigma_raw * self.dt) ** 2 / 2.0  # encoder noise σ_q²
        undefined = {i for i, task in enumerate(built) if task is None}
        for k in range(n):
            robot.compute_kinematics(self.motion.q[first + k], data)
            for i, task in enumerate(built):
                if task is None or i in undefined:
                    continue
                try:
                    jacobian = task.jacobian(robot, data)
                    values[i][k] = task.error(robot, data)
                except TaskSpecError:  # a gazed point behind the head: no law to test there
                    undefined.add(i)
                    continue
                noises[i][k] = jacobian**2 @ variance
        w = max(1, min(self.law_window, (n - 1) // 4))
        out: list[tuple[np.ndarray, np.ndarray, np.ndarray] | None] = []
        for i, (e, noise) in enumerate(zip(values, noises, strict=True)):
            if i in undefined:
                out.append(None)
                continue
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
        series = self._task_series(tasks, first, last)
        best, best_p, best_f = "", 1.0, -1.0
        for task, found in zip(tasks, series, strict=True):
            if found is None:
                continue
            s, sdot, noise = found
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

    def judge_switch(
        self,
        first: int,
        split: int,
        last: int,
        stack: Callable[[int, int], RecognitionResult] | None = None,
    ) -> SwitchTest:
        """Test the candidate switch at sample ``split`` between samples ``first`` and
        ``last``: the stacks on either side (``stack``: how a piece's stack is recognized,
        :meth:`recognize` by default) and the law break of their tasks."""
        stack = stack or self.recognize
        current, following = stack(first, split), stack(split, last)
        tasks = union_tasks(current.found, following.found)
        name, p_value = self.law_break(tasks, first, split, last)
        kept = p_value < self.settings.significance and not same_stack(current, following)
        return SwitchTest(kept, name, p_value, current, following)


def _built(robot: Robot, task: RecognizedTask, data: pin.Data) -> Task | None:
    """The task of a recognized entry at the configuration of ``data``, or None when its error
    is undefined there (a gazed point behind the head)."""
    try:
        return build_task(robot, task.stack_entry(), data)
    except TaskSpecError:
        return None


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
        if task.kind not in POSE_KINDS or task.target is None:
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
