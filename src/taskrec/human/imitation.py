"""Imitation, human to robot: a robot executes the hand tasks recognized in a human clip.

**What is imitated.** The clip is analysed by :func:`taskrec.human.analyze_clip`: its hand
movements are segmented, fitted by the paper's minimum-jerk model and recognized episode by
episode. Every hand whose position is in a recognized stack becomes a hand task of the robot,
the hand that is the task of more episodes first (the punching hand above the other one).

**The mapping.** A hand's path is taken in the human's torso frame, ``r(t)``; its shoulder (the
point the upper arm turns about, :func:`shoulder_joint`) sits at a fixed ``c_h`` in that frame.
With ``s`` the ratio of the robot's arm reach to the human's (shoulder to hand, neutral
posture, averaged over both arms) and ``c_r`` the robot's shoulder in its torso frame, the
robot's target in its torso frame is

.. math:: x^*(t) = c_r + s\\,A\\,(r(t) - c_h),

``A`` turning the human torso's axes into the robot torso's (both x forward, z up in their
neutral postures). Within a reaching segment of the hand (the hand is its episode's task, and
the paper's model fits it to R² ≥ 0.95: a minimum-jerk reach) the recognized reach replaces the
measured path: the per-axis fit in the pelvis frame, carried into the torso frame by the torso's
measured placement relative to the pelvis, with the fit's residuals at the segment's two ends
blended in (a minimum-jerk blend) so that the reference is continuous. ``reference="path"``
copies the measured path instead. Between the clip's samples the reference is a cubic spline.

**Execution.** Our stack of tasks (:class:`taskrec.controller.StackOfTasks`, joint limits
clamped), from the robot's default posture: both feet held (:func:`taskrec.stackfile.
contact_tasks`), the CoM held over the support (``com[xy]``), the torso's orientation held (so
that a target in world axes is a target in the torso's frame), the hand tasks
(``relative_position`` torso → hand), and a posture task on every joint at the bottom. The clip
is preceded by a preparation that brings the hands from the posture to the clip's first targets
(a Flash–Hogan reach). A task's target is updated every control step, which is how a robot
executes a moving reference: at step ``k`` the target is ``x*_k + (x*_{k+1} - x*_k) / (λ Δt)``,
so that ``ė* = -λ e`` gives ``ẋ = (x*_{k+1} - x*_k)/Δt - λ (x - x*_k)``: the reference's own
velocity plus the feedback (without it, a task of gain λ lags a reference moving at ``v`` by
``v/λ``).

**What is reported.** Per hand, the RMS and largest distance between the robot's hand path in
its torso frame and the scaled human path ``c_r + s A (r - c_h)`` at the clip's samples (and the
RMS against the commanded reference, the tracking alone); per reaching segment, the onset and
peak-velocity times of both speed profiles and their differences; the feet's largest drift, the
CoM's largest horizontal drift, whether every sample is within the joint limits, and the largest
joint speed as a share of the model's velocity limit (the clip is executed in real time, a human
punch is fast).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pinocchio as pin
from scipy.interpolate import CubicSpline

from taskrec.control.controller import StackOfTasks
from taskrec.control.stackfile import DEFAULT_CONTACT_GAIN, contact_tasks
from taskrec.errors import TaskrecError
from taskrec.human.analysis import (
    HANDS,
    REACH_R2,
    ClipAnalysis,
    analyze_clip,
    clip_name,
    frame_paths,
    hand_candidate,
)
from taskrec.models.minimum_jerk import minimum_jerk_position
from taskrec.motion import Motion, save_motion
from taskrec.outputs import check_output, figure_png, write_file
from taskrec.robot import Robot, position_limits
from taskrec.robots import load_robot
from taskrec.tasks import ComTask, OrientationTask, PostureTask, RelativePositionTask

#: The robot's support feet (aliases), held fixed.
FEET = ("left_foot", "right_foot")
#: Frame the hand targets are expressed in, on both bodies.
TORSO = "torso"
REFERENCES = ("reach", "path")
DPI = 110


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
            shoulder (:class:`Workspace`): a straight arm is singular.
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


# --- the mapping --------------------------------------------------------------------------------


def arm_chain(robot: Robot, hand: str, torso: str = TORSO) -> list[int]:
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


#: Distance [m] under which two joint origins count as one point (intersecting axes).
SAME_POINT = 1e-3


def shoulder_joint(robot: Robot, hand: str, data: pin.Data) -> int:
    """The shoulder: the first joint of the arm's chain that turns about a point, a spherical
    joint or the first of two successive joints whose origins coincide (intersecting axes, as
    a robot's shoulder roll and yaw); the chain's first joint when there is none. ``data`` holds
    the kinematics of a posture."""
    model = robot.model
    chain = arm_chain(robot, hand)
    for joint, following in zip(chain, [*chain[1:], None], strict=True):
        if model.joints[joint].shortname() == "JointModelSpherical":
            return joint
        if following is not None:
            gap = data.oMi[following].translation - data.oMi[joint].translation
            if np.linalg.norm(gap) <= SAME_POINT:
                return joint
    return chain[0]


def in_torso(data: pin.Data, torso_id: int, point: np.ndarray) -> np.ndarray:
    """A world point [m] in the torso frame of the kinematics in ``data``."""
    base = data.oMf[torso_id]
    return base.rotation.T @ (point - base.translation)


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
        return self.robot.shoulders[hand] + self.scale * relative


def hand_mapping(human: Robot, robot: Robot) -> HandMapping:
    """The mapping from the human's torso frame to the robot's."""
    human_arms, robot_arms = arm_geometry(human), arm_geometry(robot)
    axes = robot_arms.torso_axes.T @ human_arms.torso_axes
    return HandMapping(robot_arms.reach / human_arms.reach, axes, human_arms, robot_arms)


@dataclass(frozen=True)
class Workspace:
    """Balls the robot's hand targets are kept in: around each shoulder (torso frame), of radius
    ``max_extension`` times the arm's reach. At full extension the arm is singular: the
    controller's joint speeds grow as the target's speed over the vanishing singular value, and
    a fast human reach that ends with a straight arm (a punch) would make them diverge."""

    centres: dict[str, np.ndarray]
    radii: dict[str, float]

    def clamp(self, hand: str, points: np.ndarray) -> np.ndarray:
        """``points`` (``(3,)`` or ``(T, 3)``, torso frame [m]) moved radially into the ball."""
        offset = np.asarray(points, dtype=float) - self.centres[hand]
        distance = np.linalg.norm(offset, axis=-1, keepdims=True)
        factor = np.minimum(1.0, self.radii[hand] / np.maximum(distance, 1e-12))
        return self.centres[hand] + offset * factor


def robot_workspace(mapping: HandMapping, max_extension: float) -> Workspace:
    """The robot's target balls (see :class:`Workspace`)."""
    arms = mapping.robot
    return Workspace(
        {h: arms.shoulders[h].copy() for h in HANDS},
        {h: max_extension * arms.reaches[h] for h in HANDS},
    )


# --- the reference ------------------------------------------------------------------------------


def mapped_hands(analysis: ClipAnalysis) -> list[str]:
    """Hands in a recognized stack, the task of more episodes first (both hands, in
    :data:`~taskrec.human.HANDS` order, when the clip has no recognized hand)."""

    def rank(hand: str) -> tuple[int, int]:
        name = hand_candidate(hand)
        leads = sum(e.task == name for e in analysis.episodes)
        orders = [
            t.selected
            for e in analysis.episodes
            if e.result is not None
            for t in e.result.tasks
            if t.name == name
        ]
        return -leads, min(orders, default=len(HANDS) + 99)

    present = {t.name for e in analysis.episodes if e.result is not None for t in e.result.tasks}
    hands = [h for h in HANDS if hand_candidate(h) in present]
    return sorted(hands, key=rank) if hands else list(HANDS)


def _pelvis_to_torso(human: Robot, motion: Motion) -> list[pin.SE3]:
    """The pelvis frame in the torso frame at every sample (torso⁻¹ · pelvis)."""
    data = human.model.createData()
    torso, pelvis = human.frame_id(TORSO), human.frame_id("pelvis")
    out = []
    for q in motion.q:
        human.compute_kinematics(q, data)
        out.append(data.oMf[torso].inverse() * data.oMf[pelvis])
    return out


def blend_residuals(
    t: np.ndarray, residual_start: np.ndarray, residual_end: np.ndarray
) -> np.ndarray:
    """``(T, 3)`` going from ``residual_start`` at ``t[0]`` to ``residual_end`` at ``t[-1]``
    along the minimum-jerk profile."""
    phase = minimum_jerk_position((t - t[0]) / max(t[-1] - t[0], 1e-12))[:, None]
    return residual_start + (residual_end - residual_start) * phase


def reach_reference(
    analysis: ClipAnalysis, hand: str, torso_path: np.ndarray, pelvis_in_torso: list[pin.SE3]
) -> np.ndarray:
    """The hand's torso-frame path ``(T, 3)`` with its reaching segments that the paper's model
    fits to :data:`~taskrec.human.REACH_R2` replaced by their fits (module doc)."""
    reference = torso_path.copy()
    for k in analysis.reaching_segments():
        fits = analysis.fits[k]
        if analysis.segments[k].hand != hand or fits.fits["jerk_stages"].r2 < REACH_R2:
            continue
        window = fits.window
        fitted = fits.fits["jerk_stages"].fitted
        carried = np.array([m.act(p) for m, p in zip(pelvis_in_torso[window], fitted, strict=True)])
        measured = torso_path[window]
        bridge = blend_residuals(
            analysis.paths.t[window], measured[0] - carried[0], measured[-1] - carried[-1]
        )
        reference[window] = carried + bridge
    return reference


@dataclass
class HandReference:
    """A hand's target over the robot motion's time (preparation, then the clip).

    Attributes:
        start: The hand in the robot's torso frame at the initial posture [m], ``(3,)``.
        clip: Spline of the commanded reference over the clip's times [s] (0 at the clip's
            start), robot torso frame [m].
        preparation: Duration of the preparation [s].
        end: The clip's last time [s].
    """

    start: np.ndarray
    clip: CubicSpline
    preparation: float
    end: float

    def at(self, time_s: float) -> np.ndarray:
        """The target [m, robot torso frame] at a time of the robot motion [s]."""
        if time_s < self.preparation:
            phase = float(minimum_jerk_position(np.array(time_s / self.preparation)))
            return self.start + (self.clip(0.0) - self.start) * phase
        return np.asarray(self.clip(min(time_s - self.preparation, self.end)))


# --- execution ----------------------------------------------------------------------------------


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
    """Feet, CoM xy, torso orientation, the hand tasks (in ``hands`` order), posture."""
    data = robot.compute_kinematics(q0, robot.model.createData())
    stack = StackOfTasks(robot)
    for task in contact_tasks(robot, data, list(FEET), settings.contact_gain):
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
    """Integrate the stack, updating each hand task's target every step (module doc)."""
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


# --- evaluation ---------------------------------------------------------------------------------


def torso_hand_paths(
    robot: Robot, motion: Motion, hands: tuple[str, ...] = HANDS
) -> dict[str, np.ndarray]:
    """The hands in the robot's torso frame along ``motion``, each ``(T, 3)`` [m]."""
    return frame_paths(robot, motion, hands, TORSO)


def interpolate_path(t: np.ndarray, path: np.ndarray, at: np.ndarray) -> np.ndarray:
    """Linear interpolation of a path ``(T, 3)`` sampled at ``t`` to the times ``at``."""
    return np.column_stack([np.interp(at, t, path[:, d]) for d in range(path.shape[1])])


def speed_events(t: np.ndarray, speed: np.ndarray, rest_share: float) -> tuple[float, float]:
    """Onset and peak-velocity times [s] of one movement's speed profile: the peak is the
    largest speed, the onset the last time before it where the speed is at ``rest_share`` of
    the peak (linear interpolation between samples; the first time when it never is)."""
    peak = int(np.argmax(speed))
    level = rest_share * float(speed[peak])
    below = np.flatnonzero(speed[: peak + 1] <= level)
    if below.size == 0:
        return float(t[0]), float(t[peak])
    k = int(below[-1])
    if k == peak:
        return float(t[k]), float(t[peak])
    fraction = (level - speed[k]) / max(float(speed[k + 1] - speed[k]), 1e-12)
    return float(t[k] + fraction * (t[k + 1] - t[k])), float(t[peak])


def frame_drift(robot: Robot, motion: Motion, frame: str) -> float:
    """Largest distance [m] of a frame's origin from its initial position along ``motion``."""
    path = frame_paths(robot, motion, (frame,), None)[frame]
    return float(np.max(np.linalg.norm(path - path[0], axis=1)))


def com_drift(robot: Robot, motion: Motion) -> float:
    """Largest horizontal distance [m] of the CoM from its initial position."""
    data = robot.model.createData()
    com = np.array([pin.centerOfMass(robot.model, data, q, False)[:2].copy() for q in motion.q])
    return float(np.max(np.linalg.norm(com - com[0], axis=1)))


def velocity_limit_share(robot: Robot, motion: Motion) -> float:
    """Largest joint speed as a share of its velocity limit (one-dof joints with a limit)."""
    model = robot.model
    worst = 0.0
    for name in one_dof_joints(robot):
        joint = model.joints[robot.joint_id(name)]
        limit = float(model.velocityLimit[joint.idx_v])
        if not (np.isfinite(limit) and limit > 0):
            continue
        speed = np.abs(np.diff(motion.q[:, joint.idx_q]) / np.diff(motion.t))
        worst = max(worst, float(speed.max()) / limit)
    return worst


def within_limits(robot: Robot, motion: Motion, tol: float = 1e-9) -> bool:
    """True when every sample is within the joint position limits (± ``tol``)."""
    lo, hi = position_limits(robot.model)
    return bool(np.all(motion.q >= lo - tol) and np.all(motion.q <= hi + tol))


@dataclass
class ImitationResult:
    """A robot's execution of a human clip and how closely it follows it.

    Attributes:
        motion: The robot's motion (preparation, then the clip), from its default posture.
        clip_start: Time of the motion [s] at which the clip starts (the preparation's length).
        t: The clip's sample times [s] from 0, ``(K,)``.
        hands: The mapped hands, highest priority first.
        scale: Robot arm reach over human arm reach.
        scaled_human: Hand -> the scaled human path in the robot's torso frame, ``(K, 3)`` [m].
        commanded: Hand -> the commanded reference at the clip's samples, ``(K, 3)`` [m].
        executed: Hand -> the robot's hand path in its torso frame at the clip's samples,
            ``(K, 3)`` [m].
        rms: Hand -> RMS of ``‖executed - scaled_human‖`` [m].
        max_error: Hand -> largest ``‖executed - scaled_human‖`` [m].
        tracking_rms: Hand -> RMS of ``‖executed - commanded‖`` [m].
        timing: Per reaching segment of a mapped hand: hand, segment, onset and peak times of
            both profiles [s, clip time] and the robot's delays [s].
        feet_drift: Largest displacement of a foot [m].
        com_drift: Largest horizontal displacement of the CoM [m].
        within_limits: Every sample within the joint position limits.
        velocity_limit_share: Largest joint speed over its velocity limit.
        analysis: The human clip's analysis.
        seconds: Time the imitation took [s] (analysis included).
    """

    motion: Motion
    clip_start: float
    t: np.ndarray
    hands: list[str]
    scale: float
    scaled_human: dict[str, np.ndarray]
    commanded: dict[str, np.ndarray]
    executed: dict[str, np.ndarray]
    rms: dict[str, float]
    max_error: dict[str, float]
    tracking_rms: dict[str, float]
    timing: list[dict[str, Any]]
    feet_drift: float
    com_drift: float
    within_limits: bool
    velocity_limit_share: float
    analysis: ClipAnalysis
    seconds: float = 0.0
    extra: dict[str, Any] = field(default_factory=dict)

    def summary(self) -> dict[str, Any]:
        """The numbers of the result, JSON-ready."""
        return {
            "clip": self.analysis.clip,
            "robot": self.motion.robot,
            "hands": list(self.hands),
            "scale": self.scale,
            "clip_start_s": self.clip_start,
            "duration_s": self.motion.duration,
            "steps": len(self.motion) - 1,
            "dt_s": self.motion.dt,
            "rms_m": dict(self.rms),
            "max_error_m": dict(self.max_error),
            "tracking_rms_m": dict(self.tracking_rms),
            "timing": [dict(x) for x in self.timing],
            "feet_drift_m": self.feet_drift,
            "com_drift_m": self.com_drift,
            "within_limits": self.within_limits,
            "velocity_limit_share": self.velocity_limit_share,
            "reference": self.extra.get("reference"),
            "runtime_s": self.seconds,
        }


def reach_timing(
    result_t: np.ndarray,
    robot_path: np.ndarray,
    human_spline: CubicSpline,
    window: tuple[float, float],
    rest_share: float,
) -> dict[str, float]:
    """Onset and peak-velocity times of the human (spline) and robot speed profiles over a
    window [s, clip time], at the robot's samples ``result_t`` (clip time)."""
    inside = (result_t >= window[0]) & (result_t <= window[1])
    t = result_t[inside]
    human_speed = np.linalg.norm(human_spline(t, 1), axis=1)
    robot_speed = np.linalg.norm(np.gradient(robot_path[inside], t, axis=0), axis=1)
    human_onset, human_peak = speed_events(t, human_speed, rest_share)
    robot_onset, robot_peak = speed_events(t, robot_speed, rest_share)
    return {
        "human_onset_s": human_onset,
        "robot_onset_s": robot_onset,
        "onset_delay_s": robot_onset - human_onset,
        "human_peak_s": human_peak,
        "robot_peak_s": robot_peak,
        "peak_delay_s": robot_peak - human_peak,
        "human_peak_speed": float(human_speed.max()),
        "robot_peak_speed": float(robot_speed.max()),
    }


def imitate(
    clip_motion: Motion,
    human_robot: Robot,
    robot: Robot,
    analysis: ClipAnalysis | None = None,
    settings: ImitationSettings | None = None,
    clip: str = "clip",
) -> ImitationResult:
    """Execute a human clip's recognized hand tasks on ``robot`` (see the module doc).

    Args:
        clip_motion: The human clip (a motion of ``human_robot``).
        human_robot: The human model (frames ``torso``, ``pelvis``, both hands).
        robot: The robot (frames ``torso``, both hands and feet; a free flyer).
        analysis: The clip's analysis (:func:`taskrec.human.analyze_clip`); computed when None.
        settings: Control settings (:class:`ImitationSettings`).
        clip: The clip's name, for the analysis.
    """
    started = time.perf_counter()
    settings = settings or ImitationSettings()
    clip_motion = clip_motion.check_robot(human_robot)
    if not robot.has_free_flyer:
        raise TaskrecError(f"robot '{robot.name}' has no free flyer: it cannot stand on its feet")
    analysis = analysis or analyze_clip(human_robot, clip_motion, clip)
    hands = mapped_hands(analysis)
    mapping = hand_mapping(human_robot, robot)
    workspace = robot_workspace(mapping, settings.max_extension)
    t = clip_motion.t - clip_motion.t[0]
    human_torso = frame_paths(human_robot, clip_motion, HANDS, TORSO)
    carried = _pelvis_to_torso(human_robot, clip_motion)
    q0 = robot.posture()
    start_paths = torso_hand_paths(
        robot, Motion(np.zeros(1), q0[None], robot.name, robot.joint_names)
    )
    scaled, commanded, references = {}, {}, {}
    for hand in HANDS:
        scaled[hand] = mapping.apply(hand, human_torso[hand])
        source = human_torso[hand]
        if settings.reference == "reach" and hand in hands:
            source = reach_reference(analysis, hand, human_torso[hand], carried)
        commanded[hand] = workspace.clamp(hand, mapping.apply(hand, source))
    for hand in hands:
        references[hand] = HandReference(
            start_paths[hand][0],
            CubicSpline(t, commanded[hand]),
            settings.preparation,
            float(t[-1]),
        )
    stack = imitation_stack(robot, q0, hands, settings)
    duration = settings.preparation + float(t[-1])
    motion = run_stack(robot, q0, stack, references, duration, settings, workspace)
    robot_paths = torso_hand_paths(robot, motion)
    clip_time = motion.t - settings.preparation
    executed = {h: interpolate_path(clip_time, robot_paths[h], t) for h in HANDS}
    errors = {h: np.linalg.norm(executed[h] - scaled[h], axis=1) for h in HANDS}
    timing = _timing(analysis, hands, clip_time, robot_paths, scaled, t)
    result = ImitationResult(
        motion=motion,
        clip_start=settings.preparation,
        t=t,
        hands=hands,
        scale=mapping.scale,
        scaled_human=scaled,
        commanded=commanded,
        executed=executed,
        rms={h: float(np.sqrt(np.mean(e**2))) for h, e in errors.items()},
        max_error={h: float(e.max()) for h, e in errors.items()},
        tracking_rms={
            h: float(np.sqrt(np.mean(np.sum((executed[h] - commanded[h]) ** 2, axis=1))))
            for h in HANDS
        },
        timing=timing,
        feet_drift=max(frame_drift(robot, motion, foot) for foot in FEET),
        com_drift=com_drift(robot, motion),
        within_limits=within_limits(robot, motion),
        velocity_limit_share=velocity_limit_share(robot, motion),
        analysis=analysis,
    )
    result.extra["robot_paths"] = robot_paths
    result.extra["reference"] = settings.reference
    result.extra["human_torso"] = human_torso
    result.seconds = time.perf_counter() - started
    return result


def _timing(
    analysis: ClipAnalysis,
    hands: list[str],
    clip_time: np.ndarray,
    robot_paths: dict[str, np.ndarray],
    scaled: dict[str, np.ndarray],
    t: np.ndarray,
) -> list[dict[str, Any]]:
    """Timing of every reaching segment of a mapped hand (see :func:`reach_timing`)."""
    rest_share = float(analysis.segmentation["settings"]["rest_share"])
    out = []
    for k in analysis.reaching_segments():
        seg = analysis.segments[k]
        if seg.hand not in hands:
            continue
        window = (float(t[seg.start]), float(t[seg.stop]))
        spline = CubicSpline(t, scaled[seg.hand])
        entry = {"segment": k, "hand": seg.hand}
        entry.update(reach_timing(clip_time, robot_paths[seg.hand], spline, window, rest_share))
        out.append(entry)
    return out


# --- the figure ---------------------------------------------------------------------------------


def skeleton_segments(robot: Robot, q: np.ndarray, frames: tuple[str, ...]) -> list[np.ndarray]:
    """Lines ``(2, 3)`` of a stick figure in the torso frame: every joint to its parent, and
    each of ``frames`` to its joint."""
    data = robot.compute_kinematics(q, robot.model.createData())
    torso = robot.frame_id(TORSO)
    model = robot.model
    lines = []
    for j in range(2, model.njoints):
        parent = model.parents[j]
        ends = [data.oMi[parent].translation, data.oMi[j].translation]
        lines.append(np.array([in_torso(data, torso, p) for p in ends]))
    for name in frames:
        frame = model.frames[robot.frame_id(name)]
        ends = [data.oMi[frame.parentJoint].translation, data.oMf[robot.frame_id(name)].translation]
        lines.append(np.array([in_torso(data, torso, p) for p in ends]))
    return lines


def key_instant(result: ImitationResult) -> int:
    """Clip sample shown by the stick figures: the end of the first reaching segment of the
    highest-priority hand, else the sample where that hand is farthest from its start."""
    hand = result.hands[0]
    for k in result.analysis.reaching_segments():
        if result.analysis.segments[k].hand == hand:
            return result.analysis.segments[k].stop
    path = result.scaled_human[hand]
    return int(np.argmax(np.linalg.norm(path - path[0], axis=1)))


def plot_imitation(result: ImitationResult, human_robot: Robot, robot: Robot, path: Path) -> Path:
    """Human and robot side by side: stick figures at the key instant with the hand paths (front
    view, torso frames: y left, z up), and each hand's coordinates against time."""
    fig = plt.figure(figsize=(13, 9))
    grid = fig.add_gridspec(2, 2, height_ratios=[1.25, 1.0])
    k = key_instant(result)
    human_ax, robot_ax = fig.add_subplot(grid[0, 0]), fig.add_subplot(grid[0, 1])
    human_q = result.analysis.motion.q[k]
    motion_k = int(np.argmin(np.abs(result.motion.t - (result.clip_start + result.t[k]))))
    _stick(human_ax, skeleton_segments(human_robot, human_q, (*HANDS, "head")), "0.4")
    _stick(robot_ax, skeleton_segments(robot, result.motion.q[motion_k], HANDS), "0.4")
    colors = {"right_hand": "tab:red", "left_hand": "tab:blue"}
    for hand in HANDS:
        human_path = result.extra["human_torso"][hand]
        human_ax.plot(human_path[:, 1], human_path[:, 2], color=colors[hand], label=hand)
        robot_ax.plot(
            result.scaled_human[hand][:, 1],
            result.scaled_human[hand][:, 2],
            "--",
            color=colors[hand],
            label=f"{hand}: scaled human",
        )
        robot_ax.plot(
            result.executed[hand][:, 1],
            result.executed[hand][:, 2],
            color=colors[hand],
            label=f"{hand}: {robot.name} (RMS {result.rms[hand] * 100:.1f} cm)",
        )
    human_ax.set_title(
        f"human ({result.analysis.clip}) at t = {result.t[k]:.2f} s, torso frame", fontsize=10
    )
    robot_ax.set_title(
        f"{robot.name} at t = {result.t[k]:.2f} s, torso frame (scale {result.scale:.2f})",
        fontsize=10,
    )
    for ax in (human_ax, robot_ax):
        ax.set_aspect("equal", adjustable="datalim")
        ax.invert_xaxis()  # front view: the body's left (+y) on the right of the picture
        ax.set_xlabel("y [m] (left)")
        ax.set_ylabel("z [m] (up)")
        ax.legend(fontsize=7, loc="lower left")
    for col, hand in enumerate(HANDS):
        ax = fig.add_subplot(grid[1, col])
        for d, name in enumerate("xyz"):
            color = f"C{d}"
            ax.plot(
                result.t,
                result.scaled_human[hand][:, d],
                "o",
                markersize=2.5,
                color=color,
                label=f"{name} scaled human",
            )
            ax.plot(
                result.t,
                result.executed[hand][:, d],
                "-",
                color=color,
                label=f"{name} {robot.name}",
            )
        mapped = "mapped" if hand in result.hands else "not mapped"
        ax.set_title(
            f"{hand} ({mapped}): RMS {result.rms[hand] * 100:.2f} cm, "
            f"max {result.max_error[hand] * 100:.2f} cm",
            fontsize=10,
        )
        ax.set_xlabel("clip time [s]")
        ax.set_ylabel("position in torso frame [m]")
        ax.legend(fontsize=7, ncol=3)
    fig.suptitle(
        f"{result.analysis.clip} → {robot.name}: feet drift {result.feet_drift * 1e3:.3f} mm, "
        f"CoM drift {result.com_drift * 1e3:.1f} mm, joint limits "
        f"{'respected' if result.within_limits else 'VIOLATED'}",
        fontsize=11,
    )
    fig.tight_layout()
    return write_file(path, figure_png(fig, DPI), overwrite=True)  # the caller checked the path


def _stick(ax: plt.Axes, lines: list[np.ndarray], color: str) -> None:
    for line in lines:
        ax.plot(line[:, 1], line[:, 2], "-", color=color, linewidth=1.5)
        ax.plot(line[:, 1], line[:, 2], ".", color=color, markersize=3)


# --- the command's entry point ------------------------------------------------------------------


def imitate_clip(
    clip: str,
    robot_name: str,
    out: Path,
    plot: Path | None,
    overwrite: bool,
    reference: str = "reach",
) -> dict[str, Any]:
    """Imitate a DeepMimic clip (name or path) on a robot; write its motion (``.npz`` or
    ``.csv``) and, when ``plot`` is given, the side-by-side PNG. ``reference`` is
    :attr:`ImitationSettings.reference`. Returns the summary (:meth:`ImitationResult.summary`
    plus the files written); existing files are kept unless ``overwrite``
    (:class:`TaskrecError`)."""
    from taskrec.mocap.deepmimic import load_clip
    from taskrec.mocap.humanoid import load_humanoid

    out = Path(out)
    check_output(out, (".npz", ".csv"), overwrite)
    if plot is not None:
        plot = Path(plot)
        check_output(plot, (".png",), overwrite)
    settings = ImitationSettings(reference=reference)
    robot = load_robot(robot_name)
    human = load_humanoid()
    motion = load_clip(clip)
    result = imitate(motion, human, robot, settings=settings, clip=clip_name(clip))
    save_motion(result.motion, out, robot=robot, overwrite=overwrite)
    files = [str(out)]
    if plot is not None:
        plot_imitation(result, human, robot, plot)
        files.append(str(plot))
    summary = result.summary()
    summary["files"] = files
    return summary


def format_imitation_summary(summary: dict[str, Any]) -> list[str]:
    """The summary as lines for the terminal."""
    lines = [
        f"imitated {summary['clip']} on {summary['robot']}: hands {', '.join(summary['hands'])} "
        f"(scale {summary['scale']:.3f}); {summary['steps']} steps of {summary['dt_s'] * 1e3:g} ms "
        f"({summary['clip_start_s']:g} s preparation) in {summary['runtime_s']:.1f} s"
    ]
    for hand, rms in summary["rms_m"].items():
        largest = summary["max_error_m"][hand] * 100
        tracking = summary["tracking_rms_m"][hand] * 100
        lines.append(
            f"  {hand:<11} RMS {rms * 100:6.2f} cm, max {largest:6.2f} cm from the scaled human "
            f"path (tracking RMS {tracking:.2f} cm)"
        )
    for entry in summary["timing"]:
        lines.append(
            f"  segment {entry['segment']} ({entry['hand']}): onset delay "
            f"{entry['onset_delay_s'] * 1e3:+.0f} ms, peak-velocity delay "
            f"{entry['peak_delay_s'] * 1e3:+.0f} ms"
        )
    lines.append(
        f"  feet drift {summary['feet_drift_m'] * 1e3:.3f} mm, CoM drift "
        f"{summary['com_drift_m'] * 1e3:.1f} mm, joint limits "
        f"{'respected' if summary['within_limits'] else 'VIOLATED'}, largest joint speed "
        f"{summary['velocity_limit_share']:.2f} x its limit"
    )
    lines.append("wrote " + " and ".join(summary.get("files", [])))
    return lines
