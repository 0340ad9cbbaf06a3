"""Imitation, human to robot: a robot executes the hand tasks recognized in a human clip.

The clip is analysed by :func:`taskrec.human.analyze_clip`: its hand movements are segmented,
fitted by the paper's minimum-jerk model and recognized episode by episode. Every hand whose
position is in a recognized stack becomes a hand task of the robot
(:func:`~taskrec.human.reference.mapped_hands`). The steps, each in its module:

* :mod:`taskrec.human.mapping`: the human's hand paths, in its torso frame, scaled onto the
  robot's arms, ``x* = c_r + s A (r - c_h)``, and kept out of the arms' singular full extension;
* :mod:`taskrec.human.reference`: within a reaching segment the recognized minimum-jerk reach
  replaces the measured path (``reference="reach"``; ``reference="path"`` copies the measured
  path), after a preparation from the robot's posture;
* :mod:`taskrec.human.execution`: our stack of tasks executes the references, feet, CoM and torso
  held, the hand targets updated every control step;
* :mod:`taskrec.human.evaluation`: how closely the robot follows the scaled human path, when it
  moves, and whether it stays on its feet, within its limits.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np

from taskrec.errors import TaskrecError
from taskrec.human.analysis import ClipAnalysis, analyze_clip
from taskrec.human.evaluation import (
    ReachTiming,
    com_drift,
    frame_drift,
    interpolate_path,
    reach_delays,
    torso_hand_paths,
    velocity_limit_share,
    within_limits,
)
from taskrec.human.execution import ROBOT_FEET, ImitationSettings, imitation_stack, run_stack
from taskrec.human.imitation_result import ImitationResult
from taskrec.human.paths import HANDS
from taskrec.human.reference import (
    ImitationPlan,
    hand_references,
    plan_capture_imitation,
    plan_imitation,
)
from taskrec.human.report import clip_name, load_analysis, refuse_mapping
from taskrec.mocap.point_files import point_format
from taskrec.motion import Motion, save_motion
from taskrec.outputs import check_output
from taskrec.robot import Robot
from taskrec.robots import load_robot


def _timing(
    analysis: ClipAnalysis,
    hands: list[str],
    clip_time: np.ndarray,
    robot_paths: dict[str, np.ndarray],
    scaled: dict[str, np.ndarray],
    t: np.ndarray,
) -> list[ReachTiming]:
    """Timing of every reaching segment of a mapped hand (see
    :func:`~taskrec.human.evaluation.reach_delays`)."""
    from scipy.interpolate import CubicSpline

    rest_share = float(analysis.segmentation.settings.rest_share)
    out = []
    for k in analysis.reaching_segments():
        seg = analysis.segments[k]
        if seg.hand not in hands:
            continue
        window = (float(t[seg.start]), float(t[seg.stop]))
        spline = CubicSpline(t, scaled[seg.hand])
        delays = reach_delays(clip_time, robot_paths[seg.hand], spline, window, rest_share)
        out.append(ReachTiming(k, seg.hand, delays))
    return out


def _measure(
    robot: Robot,
    motion: Motion,
    plan: ImitationPlan,
    analysis: ClipAnalysis,
    settings: ImitationSettings,
) -> ImitationResult:
    """Compare the robot's ``motion`` with the plan's scaled human paths."""
    t, scaled, commanded = plan.t, plan.scaled, plan.commanded
    robot_paths = torso_hand_paths(robot, motion)
    clip_time = motion.t - settings.preparation
    executed = {h: interpolate_path(clip_time, robot_paths[h], t) for h in HANDS}
    errors = {h: np.linalg.norm(executed[h] - scaled[h], axis=1) for h in HANDS}
    return ImitationResult(
        motion=motion,
        clip_start=settings.preparation,
        t=t,
        hands=plan.hands,
        scale=plan.mapping.scale,
        scaled_human=scaled,
        commanded=commanded,
        executed=executed,
        rms={h: float(np.sqrt(np.mean(e**2))) for h, e in errors.items()},
        max_error={h: float(e.max()) for h, e in errors.items()},
        tracking_rms={
            h: float(np.sqrt(np.mean(np.sum((executed[h] - commanded[h]) ** 2, axis=1))))
            for h in HANDS
        },
        timing=_timing(analysis, plan.hands, clip_time, robot_paths, scaled, t),
        feet_drift=max(frame_drift(robot, motion, foot) for foot in ROBOT_FEET),
        com_drift=com_drift(robot, motion),
        within_limits=within_limits(robot, motion),
        velocity_limit_share=velocity_limit_share(robot, motion),
        analysis=analysis,
        human_torso=plan.human_torso,
        robot_paths=robot_paths,
        reference=settings.reference,
    )


def _execute(
    robot: Robot,
    plan: ImitationPlan,
    analysis: ClipAnalysis,
    settings: ImitationSettings,
    started: float,
) -> ImitationResult:
    """Run the plan's references with the robot's stack of tasks and measure the motion."""
    q0 = robot.posture()
    references = hand_references(robot, q0, plan, settings.preparation)
    stack = imitation_stack(robot, q0, plan.hands, settings)
    duration = settings.preparation + float(plan.t[-1])
    motion = run_stack(robot, q0, stack, references, duration, settings, plan.workspace)
    result = _measure(robot, motion, plan, analysis, settings)
    result.seconds = time.perf_counter() - started
    return result


def _check_robot(robot: Robot) -> None:
    """Refuse a robot that cannot stand (no free flyer)."""
    if not robot.has_free_flyer:
        raise TaskrecError(f"robot '{robot.name}' has no free flyer: it cannot stand on its feet")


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
        settings: Control settings (:class:`~taskrec.human.execution.ImitationSettings`).
        clip: The clip's name, for the analysis.
    """
    started = time.perf_counter()
    settings = settings or ImitationSettings()
    clip_motion = clip_motion.check_robot(human_robot)
    _check_robot(robot)
    analysis = analysis or analyze_clip(human_robot, clip_motion, clip)
    plan = plan_imitation(
        analysis, clip_motion, human_robot, robot, settings.reference, settings.max_extension
    )
    return _execute(robot, plan, analysis, settings, started)


def imitate_capture(
    analysis: ClipAnalysis, robot: Robot, settings: ImitationSettings | None = None
) -> ImitationResult:
    """Execute a point capture's recognized hand tasks on ``robot``: :func:`imitate` with the
    capture's body frame for the human's torso frame
    (:func:`~taskrec.human.reference.plan_capture_imitation`; both hands and both shoulders
    mapped).

    Args:
        analysis: The capture's analysis (:func:`taskrec.human.analysis.analyze_paths`).
        robot: The robot (frames ``torso``, both hands and feet; a free flyer).
        settings: Control settings (:class:`~taskrec.human.execution.ImitationSettings`).
    """
    started = time.perf_counter()
    settings = settings or ImitationSettings()
    _check_robot(robot)
    plan = plan_capture_imitation(analysis, robot, settings.reference, settings.max_extension)
    return _execute(robot, plan, analysis, settings, started)


# --- the command's entry point ------------------------------------------------------------------


def imitate_clip(
    clip: str,
    robot_name: str,
    out: Path,
    plot: Path | None,
    overwrite: bool,
    reference: str = "reach",
    mapping: str | Path | None = None,
) -> dict[str, Any]:
    """Imitate a clip on a robot: a DeepMimic clip (name or path) or a point capture (``.c3d``,
    ``.bvh``, ``.csv``, ``.npz``, with its ``mapping`` file, :func:`taskrec.human.report.
    load_analysis`); write its motion (``.npz`` or ``.csv``) and, when ``plot`` is given, the
    side-by-side PNG. ``reference`` is :attr:`ImitationSettings.reference
    <taskrec.human.execution.ImitationSettings.reference>`. Returns the summary
    (:meth:`ImitationResult.summary <taskrec.human.imitation_result.ImitationResult.summary>`
    plus the files written); existing files are kept unless ``overwrite``
    (:class:`TaskrecError`)."""
    from taskrec.human.imitation_plot import plot_imitation

    out = Path(out)
    check_output(out, (".npz", ".csv"), overwrite)
    if plot is not None:
        plot = Path(plot)
        check_output(plot, (".png",), overwrite)
    settings = ImitationSettings(reference=reference)
    robot = load_robot(robot_name)
    human: Robot | None = None
    if point_format(clip) is not None:
        result = imitate_capture(load_analysis(clip, mapping), robot, settings)
    else:
        from taskrec.mocap.deepmimic import load_clip
        from taskrec.mocap.humanoid import load_humanoid

        refuse_mapping(clip, mapping)
        human, motion = load_humanoid(), load_clip(clip)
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
    """The summary of :func:`imitate_clip` as lines for the terminal."""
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
