"""How closely a robot's execution follows the human: hand paths, speed-profile timing, drift
of the feet and the CoM, joint limits and joint speeds.

Per hand, the RMS and largest distance between the robot's hand path in its torso frame and the
scaled human path ``c_r + s A (r - c_h)`` at the clip's samples (and the RMS against the
commanded reference, the tracking alone); per reaching segment, the onset and peak-velocity
times of both speed profiles and their differences (:func:`reach_delays`); the feet's largest
drift, the CoM's largest horizontal drift, whether every sample is within the joint limits, and
the largest joint speed as a share of the model's velocity limit (the clip is executed in real
time, a human punch is fast).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from taskrec.human.execution import one_dof_joints
from taskrec.human.mapping import TORSO
from taskrec.human.paths import HANDS, frame_paths
from taskrec.motion import Motion
from taskrec.robot import Robot, position_limits

if TYPE_CHECKING:
    from scipy.interpolate import CubicSpline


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


@dataclass(frozen=True)
class SpeedDelays:
    """Onset and peak-velocity times of the human's and the robot's speed profiles over one
    movement [s, clip time], the robot's delays [s] and both peak speeds [m/s]."""

    human_onset_s: float
    robot_onset_s: float
    onset_delay_s: float
    human_peak_s: float
    robot_peak_s: float
    peak_delay_s: float
    human_peak_speed: float
    robot_peak_speed: float


@dataclass(frozen=True)
class ReachTiming:
    """The timing of one reaching segment of a mapped hand.

    Attributes:
        segment: Index of the movement in the clip's analysis.
        hand: The hand's alias.
        delays: Both speed profiles' events over the movement.
    """

    segment: int
    hand: str
    delays: SpeedDelays

    def to_dict(self) -> dict[str, int | str | float]:
        """The timing as one flat JSON-ready dict (``segment``, ``hand``, then the delays)."""
        return {"segment": self.segment, "hand": self.hand, **asdict(self.delays)}


def reach_delays(
    result_t: np.ndarray,
    robot_path: np.ndarray,
    human_spline: CubicSpline,
    window: tuple[float, float],
    rest_share: float,
) -> SpeedDelays:
    """Onset and peak-velocity times of the human (spline) and robot speed profiles over a
    window [s, clip time], at the robot's samples ``result_t`` (clip time), and the robot's
    delays; ``robot_path`` ``(T, 3)`` [m] is sampled at ``result_t``."""
    inside = (result_t >= window[0]) & (result_t <= window[1])
    t = result_t[inside]
    human_speed = np.linalg.norm(human_spline(t, 1), axis=1)
    robot_speed = np.linalg.norm(np.gradient(robot_path[inside], t, axis=0), axis=1)
    human_onset, human_peak = speed_events(t, human_speed, rest_share)
    robot_onset, robot_peak = speed_events(t, robot_speed, rest_share)
    return SpeedDelays(
        human_onset_s=human_onset,
        robot_onset_s=robot_onset,
        onset_delay_s=robot_onset - human_onset,
        human_peak_s=human_peak,
        robot_peak_s=robot_peak,
        peak_delay_s=robot_peak - human_peak,
        human_peak_speed=float(human_speed.max()),
        robot_peak_speed=float(robot_speed.max()),
    )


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
