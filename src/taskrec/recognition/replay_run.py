"""Recognized stacks run forward, with the tasks whose feature is undefined left out there.

A gaze task's error is defined only while its point is in front of the frame
(:meth:`taskrec.tasks.gaze.GazeTask.local_point`). A replay does not stop where it is not: at
every control step the tasks whose error is undefined at the current configuration are left out
of the stack (the others keep their priority order), and each is taken back at the first step
where its error is defined again. What was left out, when and why, is recorded
(:class:`LeftOut`). Recognition keeps its own check: it never fits a gaze where there is none.

A replay is a sequence of phases (:class:`Phase`), each run by one stack built from the
configuration the replay has reached when the phase begins: one phase for a recognized stack,
one per segment for a segmentation (:mod:`taskrec.sequence.segment_replay`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin

from taskrec.control.controller import StackOfTasks
from taskrec.control.simulate import check_gains
from taskrec.errors import TaskrecError, TaskSpecError
from taskrec.robot import Robot
from taskrec.tasks import build_task
from taskrec.tasks.base import Task
from taskrec.tasks.gaze import GazeTask
from taskrec.tasks.spec import MAX_VALUE, task_name


@dataclass
class LeftOut:
    """A task left out of a replayed stack while its error was undefined.

    Attributes:
        task: The task's name.
        intervals: ``(start, end)`` [s] of each stretch where it was out, on the motion's clock:
            from the first control step it was out to the step it came back (or the end).
        reason: Why, the first time (e.g. the gazed point behind the head).
    """

    task: str
    intervals: list[tuple[float, float]]
    reason: str

    @property
    def duration(self) -> float:
        """Total time [s] the task was out of the stack."""
        return float(sum(end - start for start, end in self.intervals))

    def line(self) -> str:
        """One line for a reader: the task, for how long, when (first three stretches), why."""
        spans = ", ".join(f"{a:.2f}-{b:.2f} s" for a, b in self.intervals[:3])
        more = len(self.intervals) - 3
        spans += f" and {more} more" if more > 0 else ""
        return f"{self.task} left out for {self.duration:.2f} s ({spans}): {self.reason}"

    def to_dict(self) -> dict[str, Any]:
        """The JSON form: ``task``, ``intervals`` [s], ``duration`` [s], ``reason``."""
        return {
            "task": self.task,
            "intervals": [list(span) for span in self.intervals],
            "duration": self.duration,
            "reason": self.reason,
        }


@dataclass(frozen=True)
class Phase:
    """A stretch of a replay run by one stack.

    Attributes:
        steps: Number of control steps (``>= 0``).
        build: The stack, from the configuration ``(nq,)`` the replay has reached when the phase
            begins (its gains already at the replay's period).
    """

    steps: int
    build: Callable[[np.ndarray], StackOfTasks]


@dataclass
class Run:
    """The configurations a replay went through and what it left out.

    Attributes:
        q: Configurations, shape ``(steps + 1, nq)``, one per control step and the start.
        stacks: Each phase's stack, as built.
        left_out: Per phase, the tasks left out of its stack (in the order they first were).
    """

    q: np.ndarray
    stacks: list[StackOfTasks] = field(default_factory=list)
    left_out: list[list[LeftOut]] = field(default_factory=list)


def build_replay_task(robot: Robot, entry: Mapping[str, Any], data: pin.Data) -> Task:
    """:func:`taskrec.tasks.build_task`, except that a gaze whose point is not in front of its
    frame at ``data`` (where ``build_task`` refuses it) is built all the same: the run leaves
    it out until its error is defined; and a gaze point beyond the range of a task entry is
    brought within it (:func:`gaze_within_range`). Any other problem of the entry is raised as
    before."""
    entry = gaze_within_range(robot, entry, data)
    try:
        return build_task(robot, entry, data)
    except TaskSpecError:
        gaze = _unchecked_gaze(robot, entry)
        if gaze is None or undefined_reason(robot, gaze, data) is None:
            raise
        return gaze


def gaze_within_range(robot: Robot, entry: Mapping[str, Any], data: pin.Data) -> Mapping[str, Any]:
    """``entry``, with a gaze point that has a coordinate beyond :data:`~taskrec.tasks.spec.
    MAX_VALUE` [m] (a task entry's range) moved along its ray from the frame's position at
    ``data`` to that range. Recognition fits such a point when the gazed direction barely
    changes, a point at the horizon. Seen from a frame displaced by ``δ``, the directions of
    two points on one ray at distances ``D1 < D2`` differ by at most about ``δ / D1``: under
    1 mrad for a head that moves 1 m, at 1000 m. Other entries are returned as they are."""
    point = entry.get("point") if entry.get("kind") == "gaze" else None
    frames = entry.get("frames")
    try:
        frame = frames if isinstance(frames, str) else (frames or [None])[0]
        target = np.asarray(point, dtype=float).reshape(3)
        origin = np.asarray(data.oMf[robot.frame_id(str(frame))].translation)
    except (TaskrecError, TypeError, ValueError, IndexError, KeyError):
        return entry  # not a gaze, or one build_task names what is wrong with
    near = float(np.max(np.abs(origin)))
    if not np.all(np.isfinite(target)) or np.max(np.abs(target)) <= MAX_VALUE or near >= MAX_VALUE:
        return entry
    scale = (MAX_VALUE - near) / float(np.max(np.abs(target - origin)))
    return {**entry, "point": (origin + scale * (target - origin)).tolist()}


def _unchecked_gaze(robot: Robot, entry: Mapping[str, Any]) -> GazeTask | None:
    """The gaze task of ``entry`` without the check of its point at the start (None when the
    entry is not a buildable gaze)."""
    if entry.get("kind") != "gaze":
        return None
    frames = entry.get("frames")
    frame = frames if isinstance(frames, str) else (frames or [None])[0]
    try:
        return GazeTask(robot, str(frame), entry["point"], entry["gain"], task_name(entry))
    except (TaskSpecError, KeyError, TypeError, ValueError):
        return None


def undefined_reason(robot: Robot, task: Task, data: pin.Data) -> str | None:
    """Why ``task``'s error is undefined at the kinematics in ``data``, or None when it is
    defined (its error and Jacobian computed without error)."""
    try:
        task.error(robot, data)
        task.jacobian(robot, data)
    except TaskSpecError as exc:
        return str(exc).removeprefix(f"task '{task.name}': ")
    return None


def _undefined(robot: Robot, tasks: Sequence[Task], data: pin.Data) -> dict[str, str]:
    """The tasks of ``tasks`` whose error is undefined at ``data``: name -> why."""
    reasons = {task.name: undefined_reason(robot, task, data) for task in tasks}
    return {name: reason for name, reason in reasons.items() if reason is not None}


class _Absences:
    """The control steps each task of a phase was out of its stack, turned into
    :class:`LeftOut` records."""

    def __init__(self) -> None:
        self.steps: dict[str, list[int]] = {}
        self.reasons: dict[str, str] = {}

    def add(self, step: int, reasons: Mapping[str, str]) -> None:
        """Record that the tasks of ``reasons`` were out at control step ``step``."""
        for name, reason in reasons.items():
            self.steps.setdefault(name, []).append(step)
            self.reasons.setdefault(name, reason)

    def records(self, times: np.ndarray) -> list[LeftOut]:
        """The records, ``times`` [s] the instants of the control steps and the end,
        shape ``(steps + 1,)``."""
        out = []
        for name, steps in self.steps.items():
            runs: list[list[int]] = []
            for k in steps:
                if runs and k == runs[-1][1] + 1:
                    runs[-1][1] = k
                else:
                    runs.append([k, k])
            spans = [(float(times[a]), float(times[b + 1])) for a, b in runs]
            out.append(LeftOut(name, spans, self.reasons[name]))
        return out


def run_phases(
    robot: Robot, q0: np.ndarray, dt: float, phases: Sequence[Phase], times: np.ndarray
) -> Run:
    """Integrate ``q_{k+1} = integrate(q_k, q̇_k dt)`` from ``q0`` ``(nq,)`` through ``phases``
    in turn, ``q̇_k`` the law of the phase's stack without the tasks undefined at ``q_k``.

    ``times`` [s] are the instants of the steps and of the end, shape ``(Σ steps + 1,)``, for the
    records. A gain the discrete loop cannot run (``gain · dt >= 1``) is refused
    (:func:`taskrec.control.simulate.check_gains`)."""
    data = robot.model.createData()
    total = sum(phase.steps for phase in phases)
    q = np.empty((total + 1, robot.nq))
    q[0] = q0
    run = Run(q)
    start = 0
    for phase in phases:
        stack = phase.build(q[start].copy())
        check_gains(stack, dt)
        absences = _Absences()
        reduced: dict[frozenset[str], StackOfTasks] = {}
        for k in range(start, start + phase.steps):
            robot.compute_kinematics(q[k], data)
            reasons = _undefined(robot, stack.tasks, data)
            law = stack
            if reasons:
                absences.add(k, reasons)
                key = frozenset(reasons)
                if key not in reduced:
                    kept = [t for t in stack.tasks if t.name not in key]
                    reduced[key] = StackOfTasks(robot, kept, stack.settings)
                law = reduced[key]
            q[k + 1] = pin.integrate(robot.model, q[k], law.velocity(q[k], dt, data) * dt)
        start += phase.steps
        run.stacks.append(stack)
        run.left_out.append(absences.records(times))
    return run


def defined_errors(robot: Robot, q: np.ndarray, tasks: Sequence[Task]) -> dict[str, np.ndarray]:
    """Each task's error at each configuration of ``q`` ``(T, nq)``: name -> shape
    ``(T, dim)``, rows of NaN where the error is undefined (a gazed point behind the head)."""
    data = robot.model.createData()
    out = {task.name: np.full((len(q), task.dim), np.nan) for task in tasks}
    for i, config in enumerate(q):
        robot.compute_kinematics(config, data)
        for task in tasks:
            try:
                out[task.name][i] = task.error(robot, data)
            except TaskSpecError:
                continue
    return out


def error_rms(executed: np.ndarray, observed: np.ndarray) -> float:
    """RMS over samples of ``‖executed - observed‖`` (shapes ``(T, dim)``), over the samples
    where both are defined (NaN when there is none)."""
    both = np.all(np.isfinite(executed), axis=1) & np.all(np.isfinite(observed), axis=1)
    if not both.any():
        return float("nan")
    diff = executed[both] - observed[both]
    return float(np.sqrt(np.mean(np.sum(diff**2, axis=1))))
