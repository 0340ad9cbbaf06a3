"""Fig. 3: ``‖P q̇(t)‖`` of the look-alike pair once projected into the null space of the contacts
and of the right-hand position task: about 0 for "no task", not for "task" (III.B)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from taskrec.experiments.paper.data import PaperRun
from taskrec.experiments.paper.style import (
    MOTION_COLORS,
    MOTION_LABELS,
    VELOCITY_NOTE,
    VELOCITY_UNIT,
    caption,
    new_figure,
    noise_text,
)

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def plot_remaining_motion(run: PaperRun) -> Figure:
    """Fig. 3: ``‖P q̇(t)‖`` after the contacts and the right hand, noise-free and noisy."""
    cases = ["noise_free"] if run.noise == 0 else ["noise_free", "noisy"]
    width = 12.4 if len(cases) == 2 else 9.0
    fig = new_figure(figsize=(width, 4.8))
    axes = fig.subplots(1, len(cases), sharey=True, squeeze=False)
    for ax, case in zip(axes[0], cases, strict=True):
        _plot_case(ax, run, case)
    axes[0][0].set_ylabel(f"‖P q̇(t)‖ [{VELOCITY_UNIT}]")
    fig.suptitle(
        "Fig. 3 — Joint velocity left after projection into the null space of the contacts\n"
        "and of the right-hand position task (≈ 0 when the right hand explains the whole motion)",
        fontsize=12,
    )
    notes = [f"P: projector onto that null space (joints at a limit included); {VELOCITY_NOTE}."]
    notes += _limit_notes(run)
    if run.noise > 0:
        window = run.after_right_hand["noisy"]["no_task"].window
        notes.append(
            "With noise, the velocity is smoothed (Savitzky–Golay, "
            f"{window} samples): the rise in the last {window // 2} samples is an edge effect "
            "of that smoothing, not motion."
        )
    caption(fig, notes)
    return fig


def _plot_case(ax: Any, run: PaperRun, case: str) -> None:
    """One panel: both motions' ``‖P q̇(t)‖`` for ``case`` (``noise_free`` or ``noisy``, with
    the level the encoder noise alone would leave)."""
    for key, projected in run.after_right_hand[case].items():
        share = projected.shares[-1]
        ax.plot(
            projected.t,
            projected.norms[-1],
            color=MOTION_COLORS[key],
            lw=1.6,
            label=f"{MOTION_LABELS[key]}: {share:.2%} of ∫‖q̇‖²dt left",
        )
    if case == "noisy":
        noise_level = run.after_right_hand[case]["no_task"]
        ax.plot(
            noise_level.t,
            noise_level.noise_norms[-1],
            color="gray",
            ls=":",
            lw=1.5,
            label="expected from the encoder noise alone",
        )
    title = "noise-free encoders" if case == "noise_free" else noise_text(run)
    ax.set_title(title, fontsize=11)
    ax.set_xlabel("time [s]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=9, loc="upper right")
    ax.set_ylim(bottom=0)


def _limit_notes(run: PaperRun) -> list[str]:
    """One caption line per joint that reaches a limit, with when it does in each motion."""
    joints = sorted({j for arrivals in run.limit_arrivals.values() for j in arrivals})
    notes = []
    for joint in joints:
        times = ", ".join(
            f"{run.limit_arrivals[key][joint]:.3f} s ({MOTION_LABELS[key]})"
            for key in run.limit_arrivals
            if joint in run.limit_arrivals[key]
        )
        notes.append(
            f"Short spike: {joint} reaches its limit at {times}; in that step the controller "
            "stops it, so q̇ briefly leaves the tasks' row space."
        )
    return notes
