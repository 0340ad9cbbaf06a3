"""Replay: re-execute a recognized stack and compare it with the motion it came from.

The recognized tasks (in priority order, below the contacts) are run through our stack-of-tasks
controller (:mod:`taskrec.controller`) from the motion's first configuration, at the motion's own
period and for its duration. Recognized well means re-executed well: the replay's joint
trajectory and every task's error trajectory should match the observed ones.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from taskrec.control.controller import StackOfTasks
from taskrec.control.simulate import simulate, task_errors
from taskrec.control.stackfile import DEFAULT_CONTACT_GAIN, contact_tasks
from taskrec.errors import TaskrecError
from taskrec.models.exponential import gain_at_period
from taskrec.motion import Motion
from taskrec.recognition.result import RecognitionResult
from taskrec.robot import Robot, position_limits
from taskrec.tasks import build_task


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
            in the task's units.
    """

    motion: Motion
    joint_rms: float
    joint_max: float
    base_rms: float
    task_rms: dict[str, float]

    def to_dict(self) -> dict[str, object]:
        """The measures (not the motion) as a JSON-ready dictionary."""
        return {
            "joint_rms": self.joint_rms,
            "joint_max": self.joint_max,
            "base_rms": self.base_rms,
            "task_rms": dict(self.task_rms),
        }


def replay_stack(
    robot: Robot, result: RecognitionResult, q0: np.ndarray, dt: float
) -> StackOfTasks:
    """The controller that re-executes ``result`` from ``q0`` at period ``dt`` [s]; gains that
    the result gives at another control period (``settings.control_period``) are converted to
    ``dt`` with the same continuous rate."""
    if result.robot != robot.name:
        raise TaskrecError(
            f"the result is for robot '{result.robot}', not '{robot.name}'; load that robot"
        )
    data0 = robot.compute_kinematics(q0, robot.model.createData())
    gain = min(DEFAULT_CONTACT_GAIN, 0.5 / dt)
    stack = StackOfTasks(robot, contact_tasks(robot, data0, list(result.contacts), gain))
    period = result.settings.control_period if result.settings is not None else None
    for entry in result.stack_entries():
        if period is not None and entry.get("gain") is not None:
            entry["gain"] = gain_at_period(float(entry["gain"]), period, dt)
        stack.push(build_task(robot, entry, data0))
    return stack


def replay(robot: Robot, result: RecognitionResult, motion: Motion) -> ReplayReport:
    """Re-execute ``result`` from the first sample of ``motion`` and compare (module doc).

    The start is clipped into the joint limits, which encoder noise may have crossed."""
    motion = motion.check_robot(robot)
    lower, upper = position_limits(robot.model)
    q0 = np.clip(motion.q[0], lower, upper)
    dt = motion.dt
    stack = replay_stack(robot, result, q0, dt)
    replayed = simulate(robot, q0, stack, dt, motion.t[-1] - motion.t[0])
    count = min(len(replayed), len(motion))
    replayed = Motion(
        motion.t[:count].copy(), replayed.q[:count], motion.robot, list(replayed.joint_names)
    )
    diff = np.array(
        [
            pin.difference(robot.model, a, b)
            for a, b in zip(motion.q[:count], replayed.q, strict=True)
        ]
    )
    start = 6 if robot.has_free_flyer else 0
    joints = diff[:, start:]
    observed = task_errors(
        robot,
        Motion(motion.t[:count], motion.q[:count], motion.robot, list(motion.joint_names)),
        stack,
    )
    executed = task_errors(robot, replayed, stack)
    task_rms = {
        task.name: float(
            np.sqrt(np.mean(np.sum((executed[task.name] - observed[task.name]) ** 2, axis=1)))
        )
        for task in stack.tasks
        if not task.name.startswith("contact:")
    }
    return ReplayReport(
        motion=replayed,
        joint_rms=float(np.sqrt(np.mean(joints**2))) if joints.size else 0.0,
        joint_max=float(np.abs(joints).max()) if joints.size else 0.0,
        base_rms=float(np.sqrt(np.mean(np.sum(diff[:, :3] ** 2, axis=1)))) if start else 0.0,
        task_rms=task_rms,
    )
