"""Fig. 4-6: a hand's observed trajectory with its exponential fit (eq. 6), per axis, and the
fit's residual against the level the encoder noise alone would leave (IV.A and IV.B)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from taskrec.experiments.paper.data import AXIS_NAMES, EARLY_SHARE, TrajectoryFit
from taskrec.experiments.paper.style import new_figure

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def _r2_text(r2: float) -> str:
    """``R² = …`` with six decimals for a good fit, three otherwise."""
    return f"R² = {r2:.6f}" if r2 > 0.99 else f"R² = {r2:.3f}"


def plot_fit(fit: TrajectoryFit, title: str, subtitle: str, noise: float) -> Figure:
    """Fig. 4-6: a hand's observed trajectory per axis with its exponential fit, and the norm of
    the residual against the level the encoder noise (σ ``noise`` [rad]) alone would leave."""
    fig = new_figure(figsize=(8.5, 9.5))
    axes = fig.subplots(4, 1, sharex=True, gridspec_kw={"height_ratios": [1, 1, 1, 1.1]})
    r2_axes = fit.r2_per_axis
    for k, ax in enumerate(axes[:3]):
        ax.plot(
            fit.t,
            fit.observed[:, k],
            ".",
            ms=2.5,
            color="0.45",
            label="observed (from the noisy encoders)" if noise > 0 else "observed",
        )
        ax.plot(
            fit.t,
            fit.fit.fitted[:, k],
            color="tab:orange",
            lw=1.8,
            label=f"exponential fit x₁e^(−x₂t)+x₃, {_r2_text(r2_axes[k])}",
        )
        ax.set_ylabel(f"{AXIS_NAMES[k]} [m]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    _plot_residual(axes[3], fit)
    axes[3].set_xlabel("time [s]")
    params = fit.params
    fig.suptitle(
        f"{title}\n{subtitle}\n{fit.frame.replace('_', ' ')} position (world axes); "
        f"overall {_r2_text(fit.fit.r2)}, fitted rate x₂ = {params.rate:.3f} 1/s",
        fontsize=11,
    )
    fig.tight_layout()
    return fig


def _plot_residual(ax: Any, fit: TrajectoryFit) -> None:
    """``‖observed − fit‖`` [mm] over time, the early share shaded, the encoder-noise level."""
    residual = np.linalg.norm(fit.residual, axis=1) * 1e3
    early_end = EARLY_SHARE * fit.t[-1]
    ax.axvspan(
        0, early_end, color="tab:orange", alpha=0.08, label=f"first {EARLY_SHARE:.0%} of the motion"
    )
    ax.plot(
        fit.t,
        residual,
        color="tab:purple",
        lw=1.0,
        label=f"‖observed − fit‖ (RMS {fit.residual_rms(True) * 1e3:.2f} mm early, "
        f"{fit.residual_rms(False) * 1e3:.2f} mm after)",
    )
    noise = float(np.linalg.norm(fit.noise)) * 1e3
    if noise > 0:
        ax.axhline(
            noise,
            color="gray",
            ls=":",
            lw=1.5,
            label=f"encoder noise on the hand position (RMS {noise:.2f} mm)",
        )
    ax.set_ylabel("fit residual [mm]")
    ax.set_ylim(bottom=0)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
