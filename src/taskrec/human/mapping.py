r"""The mapping of a human's hand paths onto a robot's arms.

A hand's path is taken in the human's torso frame, ``r(t)``; its shoulder (the point the upper
arm turns about, :func:`shoulder_joint`) sits at a fixed ``c_h`` in that frame. With ``s`` the
ratio of the robot's arm reach to the human's (shoulder to hand, neutral posture, averaged over
both arms) and ``c_r`` the robot's shoulder in its torso frame, the robot's target in its torso
frame is

.. math:: x^*(t) = c_r + s\,A\,(r(t) - c_h),

``A`` turning the human torso's axes into the robot torso's (both x forward, z up in their
neutral postures). The targets are kept in balls around the robot's shoulders
(:class:`Workspace`): a straight arm is singular.

A point capture has no torso frame nor neutral posture (:func:`capture_arms`): its hands are
taken in its body frame (:attr:`~taskrec.human.paths.BodyPaths.frame`, the pelvis's heading
frame when the pelvis is mapped: x forward, z up), its shoulders where their mapped points sit
on median in that frame, and an arm's reach is the 98th percentile of its shoulder-to-hand
distance over the capture (the arm's length when it straightens at some time; a capture whose
arms never straighten gives a shorter reach and a larger scale).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from taskrec.errors import TaskrecError
from taskrec.human.paths import HANDS, BodyPaths
from taskrec.robot import Robot

#: Frame the hand targets are expressed in, on both bodies.
TORSO = "torso"
#: Distance [m] under which two joint origins count as one point (intersecting axes).
_SAME_POINT = 1e-3


def _arm_chain(robot: Robot, hand: str, torso: str = TORSO) -> list[int]:
    """The joints on the kinematic path from the torso's joint (excluded) to the hand's joint
    (included), torso side first."""
    model = robot.model
    stop = model.frames[robot.frame_id(torso)].parentJoint
    joint = model.frames[robot.frame_id(hand)].parentJoint
    chain: list[int] = []
    while joint > 0 and joint != stop:
        chain.append(joint)
        joint = model.parents[joint]
    if joint != stop or not chain:
        raise TaskrecError(f"robot '{robot.name}': {hand} is not carried by the {torso}")
    return chain[::-1]


def shoulder_joint(robot: Robot, hand: str, data: pin.Data) -> int:
    """The shoulder: the first joint of the arm's chain that turns about a point, a spherical
    joint or the first of two successive joints whose origins coincide (intersecting axes, as
    a robot's shoulder roll and yaw); the chain's first joint when there is none. ``data`` holds
    the kinematics of a posture."""
    model = robot.model
    chain = _arm_chain(robot, hand)
    for joint, following in zip(chain, [*chain[1:], None], strict=True):
        if model.joints[joint].shortname() == "JointModelSpherical":
            return joint
        if following is not None:
            gap = data.oMi[following].translation - data.oMi[joint].translation
            if np.linalg.norm(gap) <= _SAME_POINT:
                return joint
    return chain[0]


def in_torso(data: pin.Data, torso_id: int, point: np.ndarray) -> np.ndarray:
    """A world point [m] ``(3,)`` in the torso frame of the kinematics in ``data``."""
    base = data.oMf[torso_id]
    return np.asarray(base.rotation.T @ (point - base.translation))


@dataclass(frozen=True)
class ArmGeometry:
    """One body's arms in its neutral posture.

    Attributes:
        shoulders: Hand alias -> shoulder (joint origin) in the torso frame [m], ``(3,)``.
        reaches: Hand alias -> shoulder-to-hand distance [m].
        torso_axes: The torso frame's rotation in the world, ``(3, 3)``.
    """

    shoulders: dict[str, np.ndarray]
    reaches: dict[str, float]
    torso_axes: np.ndarray

    @property
    def reach(self) -> float:
        """Mean arm reach [m]."""
        return float(np.mean(list(self.reaches.values())))


def arm_geometry(robot: Robot, posture: str = "neutral") -> ArmGeometry:
    """Shoulders and reaches of both arms in ``posture`` (the default posture when the robot has
    no such posture)."""
    q = robot.posture(posture if posture in robot.postures else None)
    data = robot.compute_kinematics(q, robot.model.createData())
    torso = robot.frame_id(TORSO)
    shoulders, reaches = {}, {}
    for hand in HANDS:
        shoulder = data.oMi[shoulder_joint(robot, hand, data)].translation
        tip = data.oMf[robot.frame_id(hand)].translation
        shoulders[hand] = in_torso(data, torso, shoulder)
        reaches[hand] = float(np.linalg.norm(tip - shoulder))
    return ArmGeometry(shoulders, reaches, data.oMf[torso].rotation.copy())


@dataclass(frozen=True)
class HandMapping:
    """``x* = c_r + s A (r - c_h)`` (module doc) for each hand.

    Attributes:
        scale: ``s``, robot reach over human reach.
        axes: ``A``, human torso axes to robot torso axes, ``(3, 3)``.
        human: The human's arms.
        robot: The robot's arms.
    """

    scale: float
    axes: np.ndarray
    human: ArmGeometry
    robot: ArmGeometry

    def apply(self, hand: str, path: np.ndarray) -> np.ndarray:
        """A human hand path ``(T, 3)`` in the human torso frame, in the robot torso frame."""
        relative = (path - self.human.shoulders[hand]) @ self.axes.T
        return np.asarray(self.robot.shoulders[hand] + self.scale * relative)


def arms_mapping(human_arms: ArmGeometry, robot_arms: ArmGeometry) -> HandMapping:
    """The mapping from the human's arms (torso frame) to the robot's."""
    axes = robot_arms.torso_axes.T @ human_arms.torso_axes
    return HandMapping(robot_arms.reach / human_arms.reach, axes, human_arms, robot_arms)


def hand_mapping(human: Robot, robot: Robot) -> HandMapping:
    """The mapping from the human's torso frame to the robot's."""
    return arms_mapping(arm_geometry(human), arm_geometry(robot))


#: Percentile of the shoulder-to-hand distance taken as a captured arm's reach.
REACH_PERCENTILE = 98.0


def capture_arms(paths: BodyPaths, name: str = "capture") -> ArmGeometry:
    """The arms of a point capture, in its body frame (module doc); both hands and both
    shoulders must be mapped (:class:`TaskrecError` naming the missing role)."""
    shoulders, reaches = {}, {}
    for hand in HANDS:
        side = hand.split("_")[0]
        shoulder = paths.points.get(f"{side}_shoulder")
        if hand not in paths.hands or shoulder is None:
            missing = hand if hand not in paths.hands else f"{side}_shoulder"
            raise TaskrecError(
                f"{name}: imitation needs both hands and both shoulders; map '{missing}' "
                "(a mapping file, --mapping)"
            )
        distance = np.linalg.norm(paths.hands[hand] - shoulder, axis=1)
        shoulders[hand] = np.median(shoulder, axis=0)
        reaches[hand] = float(np.percentile(distance, REACH_PERCENTILE))
    return ArmGeometry(shoulders, reaches, np.eye(3))


@dataclass(frozen=True)
class Workspace:
    """Balls the robot's hand targets are kept in: around each shoulder (torso frame), of radius
    ``max_extension`` times the arm's reach. At full extension the arm is singular: the
    controller's joint speeds grow as the target's speed over the vanishing singular value, and
    a fast human reach that ends with a straight arm (a punch) would make them diverge.

    Attributes:
        centres: Hand alias -> centre of its ball in the torso frame [m], ``(3,)``.
        radii: Hand alias -> radius of its ball [m].
    """

    centres: dict[str, np.ndarray]
    radii: dict[str, float]

    def clamp(self, hand: str, points: np.ndarray) -> np.ndarray:
        """``points`` (``(3,)`` or ``(T, 3)``, torso frame [m]) moved radially into the ball."""
        offset = np.asarray(points, dtype=float) - self.centres[hand]
        distance = np.linalg.norm(offset, axis=-1, keepdims=True)
        factor = np.minimum(1.0, self.radii[hand] / np.maximum(distance, 1e-12))
        return np.asarray(self.centres[hand] + offset * factor)


def robot_workspace(mapping: HandMapping, max_extension: float) -> Workspace:
    """The robot's target balls (see :class:`Workspace`)."""
    arms = mapping.robot
    return Workspace(
        {h: arms.shoulders[h].copy() for h in HANDS},
        {h: max_extension * arms.reaches[h] for h in HANDS},
    )
