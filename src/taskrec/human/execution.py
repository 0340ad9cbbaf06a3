"""Execution of the hand references by the robot's stack of tasks.

Our stack of tasks (:class:`taskrec.control.controller.StackOfTasks`, joint limits clamped), from
the robot's default posture: both feet held (:func:`taskrec.control.stackfile.contact_tasks`),
the CoM held over the support (``com[xy]``), the torso's orientation held (so that a target in
world axes is a target in the torso's frame), the hand tasks (``relative_position`` torso →
hand), and a posture task on every joint at the bottom. A task's target is updated every control
step, which is how a robot executes a moving reference: at step ``k`` the target is
``x*_k + (x*_{k+1} - x*_k) / (λ Δt)``, so that ``ė* = -λ e`` gives
``ẋ = (x*_{k+1} - x*_k)/Δt - λ (x - x*_k)``: the reference's own velocity plus the feedback
(without it, a task of gain λ lags a reference moving at ``v`` by ``v/λ``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from taskrec.control.controller import StackOfTasks
from taskrec.control.stackfile import DEFAULT_CONTACT_GAIN, contact_tasks
from taskrec.errors import TaskrecError
from taskrec.human.mapping import TORSO, Workspace
from taskrec.human.reference import HandReference
from taskrec.motion import Motion
from taskrec.robot import Robot
from taskrec.tasks import ComTask, OrientationTask, PostureTask, RelativePositionTask

#: The robot's support feet (aliases), held fixed.
ROBOT_FEET = ("left_foot", "right_foot")
#: The references a robot hand can follow (:attr:`ImitationSettings.reference`).
REFERENCES = ("reach", "path")


@dataclass(frozen=True)
class ImitationSettings:
    """How the robot executes the clip.

    Attributes:
        dt: Control period [s].
        preparation: Time [s] to bring the hands from the posture to the clip's first targets.
        hand_gain: Gain of the hand tasks [1/s].
        contact_gain: Gain of the feet's pose tasks [1/s].
        com_gain: Gain of the CoM hold [1/s].
        torso_gain: Gain of the torso's orientation hold [1/s].
        posture_gain: Gain of the posture task [1/s].
        reference: ``"reach"`` (the recognized minimum-jerk reaches within reaching segments,
            the measured path elsewhere) or ``"path"`` (the measured path throughout).
        max_extension: A hand target stays within this share of the arm's reach from the
            shoulder (:class:`~taskrec.human.mapping.Workspace`): a straight arm is singular.
    """

    dt: float = 0.005
    preparation: float = 1.0
    hand_gain: float = 40.0
    contact_gain: float = DEFAULT_CONTACT_GAIN
    com_gain: float = 10.0
    torso_gain: float = 10.0
    posture_gain: float = 2.0
    reference: str = "reach"
    max_extension: float = 1.0

    def __post_init__(self) -> None:
        if self.reference not in REFERENCES:
            raise TaskrecError(
                f"unknown reference '{self.reference}' (known: {', '.join(REFERENCES)})"
            )
        if not (np.isfinite(self.dt) and self.dt > 0):
            raise TaskrecError(f"dt must be a positive number of seconds, got {self.dt!r}")
        if not (np.isfinite(self.preparation) and self.preparation > 0):
            raise TaskrecError(f"preparation must be positive [s], got {self.preparation!r}")
        if not 0.0 < self.max_extension <= 1.0:
            raise TaskrecError(f"max_extension must lie in (0, 1], got {self.max_extension!r}")
        for name in ("hand_gain", "contact_gain", "com_gain", "torso_gain", "posture_gain"):
            gain = getattr(self, name)
            if not (np.isfinite(gain) and 0 < gain * self.dt < 1):
                raise TaskrecError(f"{name} x dt must lie in (0, 1), got {gain!r} x {self.dt!r}")


def one_dof_joints(robot: Robot) -> list[str]:
    """Names of the robot's joints with one configuration and one velocity entry."""
    model = robot.model
    return [
        model.names[j]
        for j in range(1, model.njoints)
        if model.joints[j].nq == 1 and model.joints[j].nv == 1
    ]


def hand_task_name(hand: str) -> str:
    """Name of the task driving ``hand`` relative to the torso."""
    return f"relative_position:{TORSO}->{hand}"


def imitation_stack(
    robot: Robot, q0: np.ndarray, hands: list[str], settings: ImitationSettings
) -> StackOfTasks:
    """Feet, CoM xy, torso orientation, the hand tasks (in ``hands`` order), posture; targets
    taken at the configuration ``q0`` ``(nq,)``."""
    data = robot.compute_kinematics(q0, robot.model.createData())
    stack = StackOfTasks(robot)
    for task in contact_tasks(robot, data, list(ROBOT_FEET), settings.contact_gain):
        stack.push(task)
    com = np.array(data.com[0])  # a copy: data.com[0] is a view into data, which dies here
    stack.push(ComTask(robot, com[:2], settings.com_gain, dims=[0, 1], name="com[xy]"))
    torso = data.oMf[robot.frame_id(TORSO)]
    stack.push(OrientationTask(robot, TORSO, torso.rotation, settings.torso_gain))
    for hand in hands:
        start = data.oMf[robot.frame_id(hand)].translation - torso.translation
        stack.push(
            RelativePositionTask(
                robot, TORSO, hand, start, settings.hand_gain, name=hand_task_name(hand)
            )
        )
    joints = one_dof_joints(robot)
    posture = PostureTask(
        robot,
        joints,
        [q0[robot.model.joints[robot.joint_id(j)].idx_q] for j in joints],
        settings.posture_gain,
    )
    stack.push(posture)
    return stack


def run_stack(
    robot: Robot,
    q0: np.ndarray,
    stack: StackOfTasks,
    references: dict[str, HandReference],
    duration: float,
    settings: ImitationSettings,
    workspace: Workspace,
) -> Motion:
    """Integrate the stack from ``q0`` ``(nq,)`` for ``duration`` [s], updating each hand task's
    target every step (module doc)."""
    steps = round(duration / settings.dt)
    dt = settings.dt
    torso_axes = (
        robot.compute_kinematics(q0, robot.model.createData())
        .oMf[robot.frame_id(TORSO)]
        .rotation.copy()
    )
    data = robot.model.createData()
    q = q0.copy()
    samples = np.empty((steps + 1, robot.nq))
    samples[0] = q
    lead = 1.0 / (settings.hand_gain * dt)
    for k in range(steps):
        for hand, reference in references.items():
            now, nxt = reference.at(k * dt), reference.at((k + 1) * dt)
            target = workspace.clamp(hand, now + (nxt - now) * lead)
            stack[hand_task_name(hand)].set_target_from_value(torso_axes @ target)
        qdot = stack.velocity(q, dt, data)
        q = pin.integrate(robot.model, q, qdot * dt)
        samples[k + 1] = q
    return Motion(np.arange(steps + 1) * dt, samples, robot.name, robot.joint_names)
