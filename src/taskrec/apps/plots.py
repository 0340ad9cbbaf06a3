"""Figures (matplotlib, written to PNG without a display).

matplotlib is imported when a figure is drawn, and figures are drawn on their own Agg canvas
(:func:`agg_figure`), not through pyplot: drawing one never changes the backend of the caller
(a notebook's, for instance).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from taskrec.outputs import figure_png, write_file

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

#: Unit of each task kind's error, for axis labels.
ERROR_UNITS = {
    "position": "m",
    "orientation": "rad",
    "pose": "m | rad",
    "pose_decoupled": "m | rad",
    "com": "m",
    "relative_position": "m",
    "relative_position_in_a": "m",
    "gaze": "image plane (tan of angle)",
    "posture": "rad",
}
_AXES = {
    "position": "xyz",
    "com": "xyz",
    "relative_position": "xyz",
    "relative_position_in_a": "xyz",
    "orientation": ["rx", "ry", "rz"],
    "pose": ["x", "y", "z", "rx", "ry", "rz"],
    "pose_decoupled": ["x", "y", "z", "rx", "ry", "rz"],
    "gaze": ["u = y/x", "v = z/x"],
}


def agg_figure(figsize: tuple[float, float]) -> Figure:
    """A new matplotlib figure of ``figsize`` [inch] on its own Agg canvas (no pyplot, no
    backend switch); :func:`taskrec.outputs.figure_png` renders it to PNG bytes."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize)
    FigureCanvasAgg(fig)
    return fig


def plot_task_errors(
    t: np.ndarray,
    errors: Mapping[str, np.ndarray],
    kinds: Mapping[str, str],
    path: str | Path,
    title: str = "Task errors",
) -> Path:
    """Plot each task's error components against time, one panel per task.

    Args:
        t: Sample times [s], shape ``(T,)``.
        errors: Task name -> error, shape ``(T, dim)``.
        kinds: Task name -> task kind (selects the unit and component labels).
        path: Output PNG path.
        title: Figure title.
    """
    names = list(errors)
    fig = agg_figure((8, 2.2 * len(names) + 0.8))
    axes = np.atleast_1d(fig.subplots(len(names), 1, sharex=True))
    for ax, name in zip(axes, names, strict=True):
        err = np.asarray(errors[name])
        kind = kinds.get(name, "")
        labels = list(_AXES.get(kind, [f"e{k}" for k in range(err.shape[1])]))
        for k in range(err.shape[1]):
            ax.plot(t, err[:, k], label=labels[k] if k < len(labels) else f"e{k}")
        ax.set_title(f"{name}  ({kind})", fontsize=10, loc="left")
        ax.set_ylabel(f"error [{ERROR_UNITS.get(kind, '-')}]")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=8, ncol=min(err.shape[1], 6))
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title)
    fig.tight_layout()
    return write_file(Path(path), figure_png(fig, 110), overwrite=True)  # the caller checked it


def plot_timeline(
    t: np.ndarray,
    speed: np.ndarray,
    remaining: np.ndarray,
    statistic: np.ndarray,
    segments: list[tuple[float, float, list[str]]],
    candidates: list[tuple[float, bool]],
    path: str | Path,
    title: str = "Segmentation",
) -> Path:
    """A segmentation's timeline: segments as coloured bands labelled with their moving tasks,
    over the joint speed and what each segment's stack leaves of it; below, the break statistic
    with the candidate switches (kept or merged).

    Args:
        t: Sample times [s], shape ``(T,)``.
        speed: ``‖q̇‖`` [rad/s], shape ``(T,)``.
        remaining: ``‖P q̇‖`` after each segment's stack [rad/s], shape ``(T,)``.
        statistic: Break statistic over its detection level (above 1: a candidate), shape
            ``(T,)``.
        segments: ``(start [s], end [s], moving task names)`` per segment.
        candidates: ``(time [s], kept)`` per candidate switch.
        path: Output PNG path.
        title: Figure title.
    """
    legend_lines = [
        f"S{i + 1} {start:.2f}–{end:.2f} s: " + (", ".join(names) if names else "(still)")
        for i, (start, end, names) in enumerate(segments)
    ]
    fig = agg_figure((11, 6.5 + 0.17 * len(legend_lines)))
    top, bottom = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [3, 1.3]})
    _draw_segment_bands(top, bottom, segments)
    floor = max(float(np.max(speed)) * 1e-7, 1e-12)
    top.semilogy(t, np.maximum(speed, floor), color="k", lw=1.2, label="joint speed ‖q̇‖")
    top.semilogy(
        t,
        np.maximum(remaining, floor),
        color="tab:red",
        lw=1.0,
        label="left by the segment's stack ‖P q̇‖",
    )
    top.set_ylabel("joint speed [rad/s]")
    top.legend(loc="lower left", fontsize=8)
    top.grid(True, alpha=0.3, which="both")
    _draw_statistic(bottom, t, statistic, candidates)
    fig.suptitle(title)
    fig.text(
        0.01,
        0.005,
        "moving tasks per segment —\n" + "\n".join(legend_lines),
        fontsize=7.5,
        va="bottom",
        family="monospace",
    )
    fig.tight_layout(rect=(0, 0.03 * (1 + len(legend_lines)) / 2 + 0.02, 1, 1))
    return write_file(Path(path), figure_png(fig, 110), overwrite=True)  # the caller checked it


def _draw_segment_bands(
    top: Axes, bottom: Axes, segments: list[tuple[float, float, list[str]]]
) -> None:
    """Each segment ``(start [s], end [s], names)`` as a coloured band on both panels, and its
    label ``S<i>`` at the top of the upper one."""
    from matplotlib import colormaps

    colours = colormaps["tab10"]
    for i, (start, end, _) in enumerate(segments):
        for ax in (top, bottom):
            ax.axvspan(start, end, color=colours(i % 10), alpha=0.13, lw=0)
        top.text(
            (start + end) / 2,
            0.98,
            f"S{i + 1}",
            transform=top.get_xaxis_transform(),
            ha="center",
            va="top",
            fontsize=9,
            fontweight="bold",
        )


def _draw_statistic(
    ax: Axes, t: np.ndarray, statistic: np.ndarray, candidates: list[tuple[float, bool]]
) -> None:
    """The break statistic over its level (shape ``(T,)`` at times ``t`` [s]), the level 1,
    and each candidate switch ``(time [s], kept)`` as a solid (kept) or dotted line."""
    ax.semilogy(t, np.maximum(statistic, 1e-3), color="tab:blue", lw=0.8)
    ax.axhline(1.0, color="tab:blue", ls="--", lw=0.8)
    for time, kept in candidates:
        ax.axvline(time, color="k" if kept else "0.6", ls="-" if kept else ":", lw=1.0)
    ax.set_ylabel("break statistic / level")
    ax.set_xlabel("time [s]  (solid: switch kept; dotted: candidate merged)")
    ax.grid(True, alpha=0.3, which="both")
