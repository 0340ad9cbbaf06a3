"""Fig. 7: the scale test's ``‖P_i q̇(t)‖`` after each successive projection into the null space
of the recognized tasks, down to the noise (IV.B)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from taskrec.experiments.paper.data import PaperRun
from taskrec.experiments.paper.projections import selection_order
from taskrec.experiments.paper.style import (
    VELOCITY_NOTE,
    VELOCITY_UNIT,
    caption,
    new_figure,
    noise_text,
)

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def plot_successive(run: PaperRun) -> Figure:
    """Fig. 7: ``‖P_i q̇(t)‖`` after each successive projection, linear and logarithmic."""
    import matplotlib

    projected = run.successive
    fig = new_figure(figsize=(9, 9))
    linear, log = fig.subplots(2, 1, sharex=True)
    colors = matplotlib.colormaps["viridis"](np.linspace(0, 0.9, len(projected.labels)))
    for i, label in enumerate(_stage_labels(run)):
        for ax in (linear, log):
            ax.plot(projected.t, projected.norms[i], color=colors[i], lw=1.5, label=label)
    for ax in (linear, log):
        if run.noise > 0:
            ax.plot(
                projected.t,
                projected.noise_norms[-1],
                color="gray",
                ls=":",
                lw=1.5,
                label="expected from the encoder noise alone (last stage)",
            )
        ax.set_ylabel(f"‖P_i q̇(t)‖ [{VELOCITY_UNIT}]")
        ax.grid(True, alpha=0.3, which="both")
    log.set_yscale("log")
    linear.set_ylim(bottom=0)
    linear.set_title("linear scale", fontsize=10)
    log.set_title("logarithmic scale", fontsize=10)
    linear.legend(
        fontsize=8,
        loc="upper right",
        title="i. projected out (in the order of selection): share left",
        title_fontsize=8,
    )
    log.set_xlabel("time [s]")
    fig.suptitle(
        "Fig. 7 — Scale test: joint velocity left after each successive projection\n"
        f"into the null space of the recognized tasks ({noise_text(run)})",
        fontsize=12,
    )
    caption(fig, _successive_notes(run))
    return fig


def _stage_labels(run: PaperRun) -> list[str]:
    """Legend entries of fig. 7: stage, what it projects out (holds marked), share left."""
    tasks = selection_order(run.results["scale_test"])
    projected = run.successive
    labels = []
    for i, label in enumerate(projected.labels):
        hold = i > 0 and not tasks[i - 1].moving
        text = f"{label} (hold)" if hold else label
        labels.append(f"{i}. {text}: {projected.shares[i]:.2%}")
    return labels


def _successive_notes(run: PaperRun) -> list[str]:
    """Caption lines of fig. 7."""
    notes = [f"Share left: ∫‖P_i q̇‖²dt / ∫‖q̇‖²dt; {VELOCITY_NOTE}."]
    holds = [task.name for task in run.results["scale_test"].tasks if not task.moving]
    if holds:
        notes.append(
            f"Holds ({', '.join(holds)}: features kept still) are selected last: q̇ has a "
            "component along them only once the moving tasks are projected out."
        )
    if run.noise > 0:
        window = run.successive.window
        notes.append(
            f"The rise in the last {window // 2} samples is an edge effect of the velocity "
            f"smoothing (Savitzky–Golay, {window} samples), not motion."
        )
    return notes
