"""The result of an imitation: the robot's motion and how closely it follows the human."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from taskrec.human.analysis import ClipAnalysis
from taskrec.human.evaluation import ReachTiming
from taskrec.motion import Motion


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
        human_torso: Hand -> the human hand path in the human's torso frame, ``(K, 3)`` [m].
        robot_paths: Hand -> the robot's hand path in its torso frame at every sample of
            ``motion``, ``(N, 3)`` [m].
        reference: The reference followed (:attr:`ImitationSettings.reference
            <taskrec.human.execution.ImitationSettings.reference>`).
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
    timing: list[ReachTiming]
    feet_drift: float
    com_drift: float
    within_limits: bool
    velocity_limit_share: float
    analysis: ClipAnalysis
    human_torso: dict[str, np.ndarray]
    robot_paths: dict[str, np.ndarray]
    reference: str
    seconds: float = 0.0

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
            "timing": [x.to_dict() for x in self.timing],
            "feet_drift_m": self.feet_drift,
            "com_drift_m": self.com_drift,
            "within_limits": self.within_limits,
            "velocity_limit_share": self.velocity_limit_share,
            "reference": self.reference,
            "runtime_s": self.seconds,
        }
