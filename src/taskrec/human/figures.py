"""The paper's figures on a clip: Fig. 8 (one movement's jerk and trajectory under each
minimum-jerk model) and Fig. 9 (every movement's fits against the wrist path).

matplotlib is imported by the plotting functions only, and the figures are drawn on a
:class:`matplotlib.figure.Figure` of their own (no pyplot, no change of the user's backend).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from taskrec.human.analysis import ClipAnalysis
from taskrec.human.fits import MODEL_KEYS, MODEL_LABELS, why_below
from taskrec.models.base import Fit, ReachParams
from taskrec.models.jerk_stages import JerkStagesParams
from taskrec.outputs import figure_png, write_file

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

_DPI = 120
_AXIS_NAMES = "xyz"
#: Model key -> (colour, line style) of its curves.
_STYLES = {
    "jerk_stages": ("tab:red", "-"),
    "jerk_stages_direction": ("tab:green", "--"),
    "flash_hogan": ("tab:blue", ":"),
}


def featured_segment(analysis: ClipAnalysis) -> int | None:
    """The movement fig. 8 shows: the fastest reaching segment, else the fastest one (None when
    the clip has no movement)."""
    pool = analysis.reaching_segments() or list(range(len(analysis.segments)))
    if not pool:
        return None
    return max(pool, key=lambda k: analysis.segments[k].peak_speed)


def _fine_kinematics(fit: Fit, key: str, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Position ``(N, 3)`` and jerk ``(N, 3)`` of a fit on a fine grid ``t`` [s from the window's
    first sample]."""
    params = fit.params
    if not isinstance(params, ReachParams):
        raise TypeError(f"a {fit.model} fit is not a reach")
    if key == "flash_hogan":
        from taskrec.models.flash_hogan import evaluate

        kin = evaluate(t, float(params.t0), float(params.duration), params.start, params.end)
        return kin[:, 0, :], kin[:, 3, :]
    onsets = np.atleast_1d(np.asarray(params.t0, dtype=float))
    stages = fit.extra["stages"]
    if key == "jerk_stages_direction" and isinstance(params, JerkStagesParams):
        kin = stages[0].kinematics(t - onsets[0])  # along the line, from the start
        u = np.asarray(params.direction)
        return params.start + np.outer(kin[:, 0], u), np.outer(kin[:, 3], u)
    columns = [stage.kinematics(t - t0) for stage, t0 in zip(stages, onsets, strict=True)]
    start = np.asarray(params.start)
    position = np.column_stack([c[:, 0] for c in columns]) + start
    return position, np.column_stack([c[:, 3] for c in columns])


def plot_fig8(analysis: ClipAnalysis, path: Path, index: int | None = None) -> Path:
    """The paper's Fig. 8 on one movement (default :func:`featured_segment`): each model's jerk
    (top) and trajectory (bottom), per coordinate of the hand path in the body frame; written
    to the PNG ``path``."""
    from matplotlib.figure import Figure

    index = featured_segment(analysis) if index is None else index
    fig = Figure(figsize=(13, 6.5))
    axes = fig.subplots(2, 3, sharex=True)
    if index is None:
        _no_segment(fig, analysis.clip)
        return _save(fig, path)
    seg, fits = analysis.segments[index], analysis.fits[index]
    t = analysis.paths.t[fits.window]
    y = analysis.paths.hands[seg.hand][fits.window]
    grid = np.linspace(0.0, t[-1] - t[0], 400)
    jerks = {}
    for key in MODEL_KEYS:
        position, jerks[key] = _fine_kinematics(fits.fits[key], key, grid)
        label = f"{MODEL_LABELS[key]} (R² {fits.fits[key].r2:.3f})"
        color, style = _STYLES[key]
        for d in range(3):
            axes[0, d].plot(
                t[0] + grid, jerks[key][:, d], label=label, color=color, linestyle=style
            )
            axes[1, d].plot(t[0] + grid, position[:, d], label=label, color=color, linestyle=style)
    for d in range(3):
        _limit_jerk_axis(axes[0, d], [j[:, d] for j in jerks.values()])
        axes[1, d].plot(t, y[:, d], "ko", markersize=3.5, label="mocap wrist")
        axes[0, d].set_title(f"{_AXIS_NAMES[d]} ({analysis.paths.frame} frame)", fontsize=10)
        axes[0, d].axhline(0.0, color="0.7", linewidth=0.8)
        axes[1, d].set_xlabel("time [s]")
    axes[0, 0].set_ylabel("jerk [m/s³]")
    axes[1, 0].set_ylabel("position [m]")
    axes[1, 0].legend(fontsize=7, loc="best")
    fig.suptitle(
        f"{analysis.clip}: minimum-jerk models of the {seg.hand.replace('_', ' ')} "
        f"({analysis.paths.t[seg.start]:.2f}–{analysis.paths.t[seg.stop]:.2f} s)",
        fontsize=11,
    )
    return _save(fig, path)


def _limit_jerk_axis(ax: Axes, jerks: list[np.ndarray]) -> None:
    """Scale a jerk panel to the profiles' bulk (99th percentile of ``|jerk|``) and note a stage
    that collapses into a spike off that scale (an abrupt stop fitted by a very short stage)."""
    values = np.abs(np.concatenate(jerks))
    bulk = float(np.percentile(values, 99.0))
    peak = float(values.max())
    if bulk <= 0 or peak <= 1.5 * bulk:
        return
    ax.set_ylim(-1.4 * bulk, 1.4 * bulk)
    ax.text(
        0.02,
        0.03,
        f"off scale: a stage of {peak:.2g} m/s³ (abrupt stop)",
        transform=ax.transAxes,
        fontsize=7,
        color="0.3",
    )


def plot_fig9(analysis: ClipAnalysis, path: Path) -> Path:
    """The paper's Fig. 9 for every movement: the fits against the real wrist path, one column
    per movement, one row per coordinate; a movement where a model stays below
    :data:`~taskrec.human.fits.REACH_R2` says why (bounds of
    :func:`~taskrec.human.fits.straight_line_bound`, :func:`~taskrec.human.fits.monotone_bound`);
    written to the PNG ``path``."""
    from matplotlib.figure import Figure

    count = len(analysis.segments)
    fig = Figure(figsize=(3.6 * max(count, 1) + 1, 7.5))
    axes = fig.subplots(3, max(count, 1), squeeze=False)
    if count == 0:
        _no_segment(fig, analysis.clip)
        return _save(fig, path)
    for k in range(count):
        _fig9_column(analysis, k, axes[:, k])
    axes[0, 0].legend(fontsize=6, loc="best")
    fig.suptitle(
        f"{analysis.clip}: minimum-jerk fits of the wrist paths (pelvis frame)", fontsize=11
    )
    return _save(fig, path)


def _fig9_column(analysis: ClipAnalysis, index: int, column: np.ndarray) -> None:
    """Draw movement ``index``'s fits into ``column``, its three axes (x, y, z) ``(3,)``."""
    seg, fits = analysis.segments[index], analysis.fits[index]
    t = analysis.paths.t[fits.window]
    y = analysis.paths.hands[seg.hand][fits.window]
    grid = np.linspace(0.0, t[-1] - t[0], 300)
    for key in ("jerk_stages", "flash_hogan"):
        position, _ = _fine_kinematics(fits.fits[key], key, grid)
        color, style = _STYLES[key]
        for d in range(3):
            column[d].plot(
                t[0] + grid, position[:, d], label=MODEL_LABELS[key], color=color, linestyle=style
            )
    for d in range(3):
        column[d].plot(t, y[:, d], "ko", markersize=3, label="mocap wrist")
        column[d].set_ylabel(f"{_AXIS_NAMES[d]} [m]", fontsize=8)
        column[d].tick_params(labelsize=7)
    column[2].set_xlabel("time [s]", fontsize=8)
    role = "task" if analysis.is_reaching(index) else "not the task"
    r2 = {key: fits.fits[key].r2 for key in MODEL_KEYS}
    column[0].set_title(
        f"#{index} {seg.hand.replace('_', ' ')} ({role}){' truncated' if seg.truncated else ''}\n"
        f"R² stages {r2['jerk_stages']:.3f} | line {r2['jerk_stages_direction']:.3f} | "
        f"FH {r2['flash_hogan']:.3f}",
        fontsize=8,
    )
    below = any(why_below(fits, key) is not None for key in MODEL_KEYS)
    bounds = f"bounds: line {fits.line_bound:.3f}, monotone {fits.monotone_bound:.3f}"
    column[2].set_title(bounds, fontsize=7, color="tab:red" if below else "0.3")


def _no_segment(fig: Figure, clip: str) -> None:
    """Replace the figure's content by a note that the clip has no movement."""
    fig.clf()
    fig.text(0.5, 0.5, f"{clip}: no hand movement above the segmentation thresholds", ha="center")


def _save(fig: Figure, path: Path) -> Path:
    """Lay the figure out and write it to the PNG ``path`` (never over an existing file)."""
    fig.tight_layout()
    return write_file(path, figure_png(fig, _DPI))
