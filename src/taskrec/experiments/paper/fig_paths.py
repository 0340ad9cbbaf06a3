"""Fig. 2: the left hand's 3-D path in the look-alike "no task" and "task" motions (III.B)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from taskrec.experiments.paper.data import PaperRun
from taskrec.experiments.paper.style import MOTION_COLORS, MOTION_LABELS, new_figure
from taskrec.tasks import PositionTask

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def plot_left_hand_paths(run: PaperRun) -> Figure:
    """Fig. 2: the left hand's 3-D path in the "no task" and "task" motions."""
    paths = run.left_hand_paths
    target = _left_hand_target(run)
    gap = float(np.max(np.linalg.norm(paths["task"] - paths["no_task"], axis=1)))
    fig = new_figure(figsize=(8.5, 7.5))
    ax = fig.add_subplot(projection="3d")
    _draw_paths(ax, paths, target)
    ax.set_xlabel("x (forward) [m]")
    ax.set_ylabel("y (left) [m]")
    ax.set_zlabel("z (up) [m]")
    ax.view_init(elev=22, azim=-60)
    ax.legend(loc="upper left", fontsize=9)
    fig.suptitle("Fig. 2 — 3-D paths of the left hand in two look-alike motions", fontsize=13)
    fig.text(
        0.5,
        0.02,
        '"no task": only the right hand is driven, the chest drags the left hand along.\n'
        '"task": a left-hand position task drives it to where the "no task" motion ends.\n'
        f"Largest distance between the two paths at equal times: {gap * 1e3:.1f} mm "
        "(noise-free simulation, Talos, world axes).",
        ha="center",
        fontsize=9,
    )
    fig.subplots_adjust(left=0.02, right=0.95, top=0.93, bottom=0.12)
    return fig


def _left_hand_target(run: PaperRun) -> np.ndarray:
    """Target [m] of the left-hand position task of the "task" motion, world axes, ``(3,)``."""
    task = run.experiments["task"].scenario.stack["left_hand"]
    if not isinstance(task, PositionTask):
        raise TypeError(f"the left_hand task of the 'task' motion is a {task.kind} task")
    return np.asarray(task.target)


def _draw_paths(ax: Any, paths: dict[str, np.ndarray], target: np.ndarray) -> None:
    """Both paths ``(T, 3)`` [m] with their ends, the common start and the left-hand target."""
    for key, path in paths.items():
        color = MOTION_COLORS[key]
        ax.plot(*path.T, color=color, lw=2, label=f"{MOTION_LABELS[key]}: left-hand path")
        ax.scatter(*path[-1], color=color, s=40, marker="o", depthshade=False)
    ax.scatter(*paths["no_task"][0], color="black", s=50, marker="s", label="start (both motions)")
    ax.scatter(
        *target,
        facecolor="none",
        edgecolor="black",
        linewidth=1.2,
        s=260,
        marker="*",
        depthshade=False,
        label='target of the left-hand task ("task" motion only)',
    )
    end_gap = float(np.linalg.norm(paths["task"][-1] - paths["no_task"][-1]))
    ax.scatter(
        [],
        [],
        color="gray",
        s=40,
        marker="o",
        label=f"ends of the paths ({end_gap * 1e3:.1f} mm apart)",
    )
    _equal_3d_limits(ax, np.vstack([*paths.values(), target[None, :]]))


def _equal_3d_limits(ax: Any, points: np.ndarray) -> None:
    """Same scale on the three axes of a 3-D plot, so that paths keep their shape."""
    low, high = points.min(axis=0), points.max(axis=0)
    center, half = (low + high) / 2, max(float(np.max(high - low)) / 2, 1e-3) * 1.1
    ax.set_xlim(center[0] - half, center[0] + half)
    ax.set_ylim(center[1] - half, center[1] + half)
    ax.set_zlim(center[2] - half, center[2] + half)
    ax.set_box_aspect((1, 1, 1))
