"""The imitation figure: human and robot side by side, stick figures with their hand paths, and
each hand's coordinates against time.

matplotlib is imported by :func:`plot_imitation` only, and the figure is drawn on a
:class:`matplotlib.figure.Figure` of its own (no pyplot, no change of the user's backend).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from taskrec.human.imitation_result import ImitationResult
from taskrec.human.mapping import TORSO, in_torso
from taskrec.human.paths import HANDS, BodyPaths
from taskrec.outputs import figure_png, write_file
from taskrec.robot import Robot

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from matplotlib.gridspec import GridSpec

_DPI = 110
_COLORS = {"right_hand": "tab:red", "left_hand": "tab:blue"}


def skeleton_segments(robot: Robot, q: np.ndarray, frames: tuple[str, ...]) -> list[np.ndarray]:
    """Lines ``(2, 3)`` of a stick figure at the configuration ``q`` ``(nq,)`` in the torso frame
    [m]: every joint to its parent, and each of ``frames`` to its joint."""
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


def capture_segments(paths: BodyPaths, k: int) -> list[np.ndarray]:
    """Lines ``(2, 3)`` of a point capture's stick figure at sample ``k``, in its body frame [m]:
    the body's origin (the pelvis) to the shoulders' middle, shoulder to shoulder, each
    shoulder to its hand, the shoulders' middle to the head (the parts that are mapped)."""
    points = {**paths.hands, **paths.points}
    at = {role: path[k] for role, path in points.items()}
    lines = []
    if "right_shoulder" in at and "left_shoulder" in at:
        middle = 0.5 * (at["right_shoulder"] + at["left_shoulder"])
        lines.append(np.array([at["right_shoulder"], at["left_shoulder"]]))
        if paths.frame.startswith("pelvis"):
            lines.append(np.array([np.zeros(3), middle]))
        if "head" in at:
            lines.append(np.array([middle, at["head"]]))
    for hand in HANDS:
        shoulder = f"{hand.split('_')[0]}_shoulder"
        if hand in at and shoulder in at:
            lines.append(np.array([at[shoulder], at[hand]]))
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


def plot_imitation(
    result: ImitationResult, human_robot: Robot | None, robot: Robot, path: Path
) -> Path:
    """Human and robot side by side: stick figures at the key instant with the hand paths (front
    view, torso frames: y left, z up), and each hand's coordinates against time; written to the
    PNG ``path`` (replaced: the caller checked it). ``human_robot`` is None for a point
    capture, whose stick figure joins its mapped points (:func:`capture_segments`)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(13, 9))
    grid = fig.add_gridspec(2, 2, height_ratios=[1.25, 1.0])
    _stick_figures(fig, grid, result, human_robot, robot)
    for col, hand in enumerate(HANDS):
        _coordinates(fig.add_subplot(grid[1, col]), result, hand, robot.name)
    fig.suptitle(
        f"{result.analysis.clip} → {robot.name}: feet drift {result.feet_drift * 1e3:.3f} mm, "
        f"CoM drift {result.com_drift * 1e3:.1f} mm, joint limits "
        f"{'respected' if result.within_limits else 'VIOLATED'}",
        fontsize=11,
    )
    fig.tight_layout()
    return write_file(path, figure_png(fig, _DPI), overwrite=True)  # the caller checked the path


def _stick_figures(
    fig: Figure, grid: GridSpec, result: ImitationResult, human_robot: Robot | None, robot: Robot
) -> None:
    """The top row: the human (left) and the robot (right) at :func:`key_instant`, with the hand
    paths (the robot's beside the scaled human's), front view of the torso frames."""
    k = key_instant(result)
    human_ax, robot_ax = fig.add_subplot(grid[0, 0]), fig.add_subplot(grid[0, 1])
    motion_k = int(np.argmin(np.abs(result.motion.t - (result.clip_start + result.t[k]))))
    clip_motion = result.analysis.motion
    if human_robot is None or clip_motion is None:
        human_lines = capture_segments(result.analysis.paths, k)
        human_frame = f"{result.analysis.paths.frame} frame"
    else:
        human_lines = skeleton_segments(human_robot, clip_motion.q[k], (*HANDS, "head"))
        human_frame = "torso frame"
    _stick(human_ax, human_lines, "0.4")
    _stick(robot_ax, skeleton_segments(robot, result.motion.q[motion_k], HANDS), "0.4")
    for hand in HANDS:
        human_path = result.human_torso[hand]
        human_ax.plot(human_path[:, 1], human_path[:, 2], color=_COLORS[hand], label=hand)
        robot_ax.plot(
            result.scaled_human[hand][:, 1],
            result.scaled_human[hand][:, 2],
            "--",
            color=_COLORS[hand],
            label=f"{hand}: scaled human",
        )
        robot_ax.plot(
            result.executed[hand][:, 1],
            result.executed[hand][:, 2],
            color=_COLORS[hand],
            label=f"{hand}: {robot.name} (RMS {result.rms[hand] * 100:.1f} cm)",
        )
    human_ax.set_title(
        f"human ({result.analysis.clip}) at t = {result.t[k]:.2f} s, {human_frame}", fontsize=10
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


def _coordinates(ax: Axes, result: ImitationResult, hand: str, robot_name: str) -> None:
    """One hand's x, y, z against clip time: the scaled human (dots), the robot (lines)."""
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
            label=f"{name} {robot_name}",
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


def _stick(ax: Axes, lines: list[np.ndarray], color: str) -> None:
    """Draw a stick figure's lines ``(2, 3)`` in front view (y, z)."""
    for line in lines:
        ax.plot(line[:, 1], line[:, 2], "-", color=color, linewidth=1.5)
        ax.plot(line[:, 1], line[:, 2], ".", color=color, markersize=3)
