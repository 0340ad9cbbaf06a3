"""The figures: written as PNG, and drawing one never changes the caller's matplotlib backend."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np

from taskrec.apps.plots import agg_figure, plot_task_errors, plot_timeline

PNG = b"\x89PNG\r\n\x1a\n"


def test_task_errors_and_timeline_are_pngs(tmp_path: Path) -> None:
    t = np.linspace(0.0, 1.0, 51)
    errors = {"position:right_hand": np.outer(np.exp(-2 * t), [0.1, 0.0, -0.05])}
    out = plot_task_errors(t, errors, {"position:right_hand": "position"}, tmp_path / "e.png")
    assert out.read_bytes()[:8] == PNG
    speed = np.abs(np.sin(3 * t)) + 1e-3
    timeline = plot_timeline(
        t,
        speed,
        speed * 1e-3,
        np.full_like(t, 0.5),
        [(0.0, 0.5, ["position:right_hand"]), (0.5, 1.0, [])],
        [(0.5, True), (0.8, False)],
        tmp_path / "t.png",
    )
    assert timeline.read_bytes()[:8] == PNG
    assert timeline.stat().st_size > out.stat().st_size / 4


def test_agg_figure_has_its_own_canvas() -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = agg_figure((4.0, 3.0))
    assert isinstance(fig.canvas, FigureCanvasAgg)
    assert tuple(fig.get_size_inches()) == (4.0, 3.0)


def test_plotting_keeps_the_callers_backend(tmp_path: Path) -> None:
    code = f"""
        import matplotlib
        matplotlib.use("svg")
        import numpy as np
        from taskrec.apps.plots import plot_task_errors
        t, out = np.linspace(0, 1, 11), {str(tmp_path / "p.png")!r}
        plot_task_errors(t, {{"c": np.zeros((11, 2))}}, {{"c": "gaze"}}, out)
        print(matplotlib.get_backend())
        """
    done = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "svg"
    assert (tmp_path / "p.png").read_bytes()[:8] == PNG


def test_importing_the_plots_does_not_import_matplotlib() -> None:
    code = "import sys, taskrec.apps.plots; print('matplotlib' in sys.modules)"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.stdout.strip() == "False", done.stderr
