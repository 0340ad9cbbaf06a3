"""The paper's figures, drawn one at a time and written as PNGs (names in :data:`FIGURES`)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from taskrec.experiments.paper.data import PaperRun
from taskrec.experiments.paper.fig_fits import plot_fit
from taskrec.experiments.paper.fig_paths import plot_left_hand_paths
from taskrec.experiments.paper.fig_remaining import plot_remaining_motion
from taskrec.experiments.paper.fig_successive import plot_successive
from taskrec.experiments.paper.style import noise_text, png_bytes
from taskrec.outputs import write_file

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: File names of the figures, in the paper's order.
FIGURES = (
    "fig2_left_hand_paths.png",
    "fig3_remaining_motion.png",
    "fig4_right_hand_fit.png",
    "fig5_left_hand_fit.png",
    "fig6_left_hand_fit_scale.png",
    "fig7_successive_projections.png",
)


def write_figures(out_dir: Path, run: PaperRun) -> None:
    """Draw and write every figure of :data:`FIGURES` into ``out_dir``, one at a time."""
    reach = run.experiments["no_task"].observed
    duration = float(reach.t[-1] - reach.t[0])
    noise = noise_text(run)
    builders: dict[str, Callable[[], Figure]] = {
        "fig2_left_hand_paths.png": lambda: plot_left_hand_paths(run),
        "fig3_remaining_motion.png": lambda: plot_remaining_motion(run),
        "fig4_right_hand_fit.png": lambda: plot_fit(
            run.fits["right_hand"],
            "Fig. 4 — Right hand: the exponential task model fits",
            f"right-hand reach (only the right hand is driven), {duration:g} s, {noise}",
            run.noise,
        ),
        "fig5_left_hand_fit.png": lambda: plot_fit(
            run.fits["left_hand"],
            "Fig. 5 — Left hand: poor fit early on (the hand is dragged, not controlled)",
            f"same right-hand reach, left hand (no task drives it), {noise}",
            run.noise,
        ),
        "fig6_left_hand_fit_scale.png": lambda: plot_fit(
            run.fits["left_hand_scale_test"],
            "Fig. 6 — Scale test: left-hand trajectory fitted with an exponential decay",
            f"stack of 5 tasks (feet, balance, both hands, gaze), {noise}",
            run.noise,
        ),
        "fig7_successive_projections.png": lambda: plot_successive(run),
    }
    for name in FIGURES:
        write_file(out_dir / name, png_bytes(builders[name]()))
