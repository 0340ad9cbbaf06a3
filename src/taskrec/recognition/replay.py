"""Replay: re-execute a recognized stack and compare it with the motion it came from.

The recognized tasks (in priority order, below the contacts) are run through our stack-of-tasks
controller (:mod:`taskrec.controller`) from the motion's first configuration, at the motion's own
period and for its duration. Recognized well means re-executed well: the replay's joint
trajectory and every task's error trajectory should match the observed ones, and the replay
should come far closer to the motion than never moving (holding the first configuration).
A task whose error is undefined on part of the way (a gazed point behind the head) is left out
of the stack there (:mod:`taskrec.recognition.replay_run`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from taskrec.arguments import require, require_items, require_names
from taskrec.control.controller import StackOfTasks
from taskrec.control.stackfile import DEFAULT_CONTACT_GAIN, contact_tasks
from taskrec.errors import MotionError, TaskrecError
from taskrec.models.exponential import gain_at_period
from taskrec.motion import Motion
from taskrec.recognition.replay_run import (
    LeftOut,
    Phase,
    build_replay_task,
    defined_errors,
    error_rms,
    run_phases,
)
from taskrec.recognition.result import RecognitionResult, RecognizedTask
from taskrec.robot import Robot, position_limits
from taskrec.tasks import build_task
from taskrec.tasks.base import Task


@dataclass
class ReplayReport:
    """A replayed motion and how far it is from the observed one.

    Attributes:
        motion: The replayed motion (same times as the observed one).
        joint_rms: RMS over samples and joints of the joint-angle difference [rad]
            (free-flyer coordinates excluded).
        joint_max: Largest joint-angle difference [rad].
        base_rms: RMS of the free flyer's translation difference [m] (0 without one).
        task_rms: Per recognized task, RMS over samples of ``‖e_replayed - e_observed‖``
            in the task's units (over the samples where its error is defined in both; NaN
            when there is none).
        still_rms: The "never moving" baseline: the joint RMS [rad] of holding the first
            configuration for the whole motion, to which ``joint_rms`` compares.
        left_out: The tasks left out of the stack where their error was undefined.
    """

    motion: Motion
    joint_rms: float
    joint_max: float
    base_rms: float
    task_rms: dict[str, float]
    still_rms: float = float("nan")
    left_out: list[LeftOut] = field(default_factory=list)

    def to_dict(self) -> dict[str, object]:
        """The measures (not the motion) as a JSON-ready dictionary (NaN as None)."""
        return {
            "joint_rms": self.joint_rms,
            "joint_max": self.joint_max,
            "base_rms": self.base_rms,
            "task_rms": {k: _finite(v) for k, v in self.task_rms.items()},
            "still_rms": _finite(self.still_rms),
            "left_out": [item.to_dict() for item in self.left_out],
        }


def _finite(value: float) -> float | None:
    """``value``, or None when it is NaN (JSON has no NaN)."""
    return None if np.isnan(value) else value


def replay_stack(
    robot: Robot,
    result: RecognitionResult,
    q0: np.ndarray,
    dt: float,
    undefined_ok: bool = False,
) -> StackOfTasks:
    """The controller that re-executes ``result`` from ``q0`` at period ``dt`` [s]; gains that
    the result gives at another control period (``settings.control_period``) are converted to
    ``dt`` with the same continuous rate. With ``undefined_ok``, a gaze whose point is not in
    front of its frame at ``q0`` is built all the same
    (:func:`taskrec.recognition.replay_run.build_replay_task`)."""
    if result.robot != robot.name:
        raise TaskrecError(
            f"the result is for robot '{result.robot}', not '{robot.name}'; load that robot"
        )
    data0 = robot.compute_kinematics(q0, robot.model.createData())
    gain = min(DEFAULT_CONTACT_GAIN, 0.5 / dt)
    stack = StackOfTasks(robot, contact_tasks(robot, data0, list(result.contacts), gain))
    period = result.settings.control_period if result.settings is not None else None
    build = build_replay_task if undefined_ok else build_task
    for entry in result.stack_entries():
        if period is not None and entry.get("gain") is not None:
            entry["gain"] = gain_at_period(float(entry["gain"]), period, dt)
        stack.push(build(robot, entry, data0))
    return stack


def replay(robot: Robot, result: RecognitionResult, motion: Motion) -> ReplayReport:
    """Re-execute ``result`` from the first sample of ``motion`` and compare (module doc).

    The start is clipped into the joint limits, which encoder noise may have crossed. A task
    whose error is undefined at a step (a gazed point behind the head) is left out of the stack
    there and taken back when it is defined again (:mod:`taskrec.recognition.replay_run`); the
    report's ``left_out`` says which and for how long."""
    motion = _checked(robot, result, motion)
    q0 = start_configuration(robot, motion)
    dt = motion.dt
    steps = max(1, round((motion.t[-1] - motion.t[0]) / dt))
    count = min(steps + 1, len(motion))
    times = motion.t[0] + dt * np.arange(steps + 1)
    times[:count] = motion.t[:count]
    phase = Phase(steps, lambda q: replay_stack(robot, result, q, dt, undefined_ok=True))
    run = run_phases(robot, q0, dt, [phase], times)
    replayed = Motion(motion.t[:count].copy(), run.q[:count], motion.robot, list(robot.joint_names))
    joints = joint_measures(robot, motion.q[:count], replayed.q, q0)
    tasks = [t for t in run.stacks[0].tasks if not t.name.startswith("contact:")]
    return ReplayReport(
        motion=replayed,
        joint_rms=joints.rms,
        joint_max=joints.max,
        base_rms=joints.base_rms,
        task_rms=task_rms(robot, motion.q[:count], replayed.q, tasks),
        still_rms=joints.still_rms,
        left_out=run.left_out[0],
    )


def _checked(robot: Robot, result: RecognitionResult, motion: Motion) -> Motion:
    """The arguments of :func:`replay` checked: ``TypeError`` for a wrong Python type (of the
    result's robot, contacts and tasks too), :class:`~taskrec.errors.MotionError` for a motion
    that does not fit ``robot`` or has no period (one sample); the motion in the model's
    joint order."""
    require(robot, Robot, "robot", "a taskrec Robot (taskrec.load_robot)")
    require(
        result, RecognitionResult, "result", "a taskrec RecognitionResult (taskrec.load_result)"
    )
    require(motion, Motion, "motion", "a taskrec Motion (taskrec.Motion, taskrec.load_motion)")
    require(result.robot, str, "result.robot", "a robot name (str)")
    require_names(result.contacts, "result.contacts", "frame name")
    require_items(result.tasks, RecognizedTask, "result.tasks", "a list", "a RecognizedTask")
    motion = Motion(motion.t, motion.q, motion.robot, motion.joint_names).check_robot(robot)
    if len(motion) < 2:
        raise MotionError(
            "a motion of one sample has no period to replay it at (2 samples or more)"
        )
    return motion


def start_configuration(robot: Robot, motion: Motion) -> np.ndarray:
    """The first sample of ``motion`` clipped into the joint limits, shape ``(nq,)``."""
    lower, upper = position_limits(robot.model)
    return np.clip(motion.q[0], lower, upper)


@dataclass(frozen=True)
class JointMeasures:
    """How far replayed configurations are from observed ones.

    Attributes:
        rms: RMS over samples and joints of the joint-angle difference [rad] (free flyer out).
        max: Largest joint-angle difference [rad].
        base_rms: RMS of the free flyer's translation difference [m] (0 without one).
        still_rms: The joint RMS [rad] of holding the start configuration instead: what a
            replay that never moves scores.
    """

    rms: float
    max: float
    base_rms: float
    still_rms: float


def joint_measures(
    robot: Robot, observed: np.ndarray, replayed: np.ndarray, start: np.ndarray
) -> JointMeasures:
    """The measures of ``replayed`` against ``observed`` (both ``(T, nq)``, same times), and of
    holding ``start`` ``(nq,)`` for the whole motion."""
    first = 6 if robot.has_free_flyer else 0
    diff = _differences(robot, observed, replayed)
    still = _differences(robot, observed, np.broadcast_to(start, observed.shape))[:, first:]
    joints = diff[:, first:]
    return JointMeasures(
        rms=_rms(joints),
        max=float(np.abs(joints).max()) if joints.size else 0.0,
        base_rms=float(np.sqrt(np.mean(np.sum(diff[:, :3] ** 2, axis=1)))) if first else 0.0,
        still_rms=_rms(still),
    )


def _differences(robot: Robot, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``b ⊖ a`` sample by sample (``pin.difference``), shape ``(T, nv)``."""
    return np.array([pin.difference(robot.model, x, y) for x, y in zip(a, b, strict=True)])


def _rms(values: np.ndarray) -> float:
    """RMS of every entry (0 for no entry)."""
    return float(np.sqrt(np.mean(values**2))) if values.size else 0.0


def task_rms(
    robot: Robot, observed: np.ndarray, replayed: np.ndarray, tasks: list[Task]
) -> dict[str, float]:
    """Per task, RMS over samples of ``‖e_replayed - e_observed‖`` in its units, configurations
    ``(T, nq)`` both; over the samples where its error is defined in both (NaN: none)."""
    seen = defined_errors(robot, observed, tasks)
    done = defined_errors(robot, replayed, tasks)
    return {t.name: error_rms(done[t.name], seen[t.name]) for t in tasks}
