"""The reference a robot hand follows: the mapped human path, with the recognized reaches.

Every hand whose position is in a recognized stack becomes a hand task of the robot, the hand
that is the task of more episodes first (:func:`mapped_hands`: the punching hand above the other
one). Within a reaching segment of the hand (the hand is its episode's task, and the paper's
model fits it to R² ≥ 0.95: a minimum-jerk reach) the recognized reach replaces the measured
path (:func:`_reach_reference`): the per-axis fit in the pelvis frame, carried into the torso
frame by the torso's measured placement relative to the pelvis, with the fit's residuals at the
segment's two ends blended in (a minimum-jerk blend) so that the reference is continuous.
Between the clip's samples the reference is a cubic spline, preceded by a preparation that
brings the hand from the robot's posture to the clip's first target (:class:`HandReference`).
:func:`plan_imitation` gathers a clip's mapped hands and their commanded references;
:func:`plan_capture_imitation` does the same for a point capture, whose body frame stands for
the torso frame (the fits are in it already).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from taskrec.human.analysis import ClipAnalysis
from taskrec.human.episodes import hand_candidate
from taskrec.human.fits import REACH_R2
from taskrec.human.mapping import (
    TORSO,
    HandMapping,
    Workspace,
    arm_geometry,
    arms_mapping,
    capture_arms,
    hand_mapping,
    robot_workspace,
)
from taskrec.human.paths import HANDS, frame_paths
from taskrec.models.minimum_jerk import minimum_jerk_position
from taskrec.motion import Motion
from taskrec.robot import Robot

if TYPE_CHECKING:
    from scipy.interpolate import CubicSpline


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
    return np.asarray(residual_start + (residual_end - residual_start) * phase)


def _reach_reference(
    analysis: ClipAnalysis,
    hand: str,
    torso_path: np.ndarray,
    pelvis_in_torso: list[pin.SE3] | None,
) -> np.ndarray:
    """The hand's torso-frame path ``(T, 3)`` with its reaching segments that the paper's model
    fits to :data:`~taskrec.human.REACH_R2` replaced by their fits (module doc); the fits are
    carried by ``pelvis_in_torso`` (None: the fits' frame is the torso frame, as for a point
    capture)."""
    reference = torso_path.copy()
    for k in analysis.reaching_segments():
        fits = analysis.fits[k]
        if analysis.segments[k].hand != hand or fits.fits["jerk_stages"].r2 < REACH_R2:
            continue
        window = fits.window
        fitted = fits.fits["jerk_stages"].fitted
        carried = (
            fitted
            if pelvis_in_torso is None
            else np.array([m.act(p) for m, p in zip(pelvis_in_torso[window], fitted, strict=True)])
        )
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
            return np.asarray(self.start + (self.clip(0.0) - self.start) * phase)
        return np.asarray(self.clip(min(time_s - self.preparation, self.end)))


@dataclass(frozen=True)
class ImitationPlan:
    """What the robot is to do with a clip.

    Attributes:
        t: The clip's sample times [s] from 0, ``(K,)``.
        hands: The mapped hands, highest priority first (:func:`mapped_hands`).
        mapping: The human-to-robot hand mapping.
        workspace: The balls the robot's targets are kept in.
        human_torso: Hand -> the human hand path in the human's torso frame, ``(K, 3)`` [m].
        scaled: Hand -> the scaled human path in the robot's torso frame, ``(K, 3)`` [m].
        commanded: Hand -> the commanded reference at the clip's samples, ``(K, 3)`` [m].
    """

    t: np.ndarray
    hands: list[str]
    mapping: HandMapping
    workspace: Workspace
    human_torso: dict[str, np.ndarray]
    scaled: dict[str, np.ndarray]
    commanded: dict[str, np.ndarray]


def _plan(
    analysis: ClipAnalysis,
    human_torso: dict[str, np.ndarray],
    mapping: HandMapping,
    carried: list[pin.SE3] | None,
    reference: str,
    max_extension: float,
) -> ImitationPlan:
    """The plan of :func:`plan_imitation` from the human's hand paths in its torso frame
    (hand -> ``(K, 3)`` [m]), the mapping, and the pelvis in the torso frame at every sample
    (None when the fits are in the torso frame already)."""
    hands = mapped_hands(analysis)
    workspace = robot_workspace(mapping, max_extension)
    scaled, commanded = {}, {}
    for hand in HANDS:
        scaled[hand] = mapping.apply(hand, human_torso[hand])
        source = human_torso[hand]
        if reference == "reach" and hand in hands:
            source = _reach_reference(analysis, hand, human_torso[hand], carried)
        commanded[hand] = workspace.clamp(hand, mapping.apply(hand, source))
    t = analysis.paths.t
    return ImitationPlan(t, hands, mapping, workspace, human_torso, scaled, commanded)


def plan_imitation(
    analysis: ClipAnalysis,
    clip_motion: Motion,
    human_robot: Robot,
    robot: Robot,
    reference: str,
    max_extension: float,
) -> ImitationPlan:
    """Map the clip's hands onto ``robot`` and choose their commanded references: the recognized
    reaches of the mapped hands when ``reference`` is ``"reach"``, the measured paths otherwise;
    targets within ``max_extension`` of each arm's reach (:class:`~taskrec.human.mapping.
    Workspace`)."""
    mapping = hand_mapping(human_robot, robot)
    human_torso = frame_paths(human_robot, clip_motion, HANDS, TORSO)
    carried = _pelvis_to_torso(human_robot, clip_motion)
    return _plan(analysis, human_torso, mapping, carried, reference, max_extension)


def plan_capture_imitation(
    analysis: ClipAnalysis, robot: Robot, reference: str, max_extension: float
) -> ImitationPlan:
    """:func:`plan_imitation` for a point capture: its hands in its body frame, which stands for
    the torso frame (:func:`~taskrec.human.mapping.capture_arms`)."""
    human_arms = capture_arms(analysis.paths, analysis.clip)
    mapping = arms_mapping(human_arms, arm_geometry(robot))
    human_torso = {hand: analysis.paths.hands[hand] for hand in HANDS}
    return _plan(analysis, human_torso, mapping, None, reference, max_extension)


def hand_references(
    robot: Robot, q0: np.ndarray, plan: ImitationPlan, preparation: float
) -> dict[str, HandReference]:
    """Each mapped hand's reference: from its place at ``q0`` ``(nq,)`` (robot torso frame) to
    the commanded path, over a preparation of ``preparation`` [s]."""
    from scipy.interpolate import CubicSpline

    still = Motion(np.zeros(1), q0[None], robot.name, robot.joint_names)
    start = frame_paths(robot, still, HANDS, TORSO)
    t = plan.t
    return {
        hand: HandReference(
            start[hand][0], CubicSpline(t, plan.commanded[hand]), preparation, float(t[-1])
        )
        for hand in plan.hands
    }
