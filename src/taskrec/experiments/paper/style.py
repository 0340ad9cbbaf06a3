"""What the paper's figures share: new Agg figures (no pyplot, the user's backend is left alone),
PNG bytes, the motions' labels and colours, the noise text and the wrapped captions."""

from __future__ import annotations

import io
import textwrap
from typing import TYPE_CHECKING, Any

from taskrec.experiments.paper.data import PaperRun

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: Resolution of the written PNGs [dots per inch].
DPI = 120
#: Legend name of each motion of the look-alike pair.
MOTION_LABELS = {"no_task": '"no task" motion', "task": '"task" motion'}
#: Colour of each motion of the look-alike pair.
MOTION_COLORS = {"no_task": "tab:blue", "task": "tab:red"}
#: Unit of the plotted joint-velocity norms.
VELOCITY_UNIT = "rad/s"
#: What the joint-velocity norm adds up (caption text).
VELOCITY_NOTE = "joint-velocity norm; the floating base's translation counts in m/s"


def new_figure(**kwargs: Any) -> Figure:
    """A matplotlib figure drawn by the Agg canvas, made without pyplot (``kwargs`` go to
    :class:`matplotlib.figure.Figure`, e.g. ``figsize`` in inches)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(**kwargs)
    FigureCanvasAgg(fig)
    return fig


def png_bytes(fig: Figure) -> bytes:
    """``fig`` rendered as PNG bytes at :data:`DPI`."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=DPI)
    return buffer.getvalue()


def noise_text(run: PaperRun) -> str:
    """The encoder noise of ``run`` in words, for titles."""
    if run.noise == 0:
        return "noise-free encoders"
    return f"encoder noise σ = {run.noise:g} rad"


def caption(fig: Figure, notes: list[str], fontsize: float = 8) -> None:
    """Put ``notes`` under the axes, wrapped to the figure's width, and lay the figure out."""
    width = int(fig.get_figwidth() * 72 / (0.62 * fontsize))  # characters of ~0.62 em
    lines = [line for note in notes for line in textwrap.wrap(note, width)]
    fig.text(0.5, 0.01, "\n".join(lines), ha="center", va="bottom", fontsize=fontsize)
    line_height = fontsize * 1.25 / 72 / fig.get_figheight()  # share of the figure's height
    fig.tight_layout(rect=(0, 0.01 + line_height * (len(lines) + 0.5), 1, 1))
