"""The paper's figures are drawn without pyplot (:mod:`taskrec.experiments.paper.style`): importing
the experiments loads no matplotlib, and drawing leaves the user's backend alone."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np

from taskrec.experiments.paper.style import caption, new_figure, png_bytes


def test_importing_the_paper_loads_no_matplotlib_and_drawing_keeps_the_backend() -> None:
    code = textwrap.dedent(
        """
        import sys
        import taskrec.experiments.paper
        assert "matplotlib" not in sys.modules, "imported at import time"
        import matplotlib
        matplotlib.use("svg")
        from taskrec.experiments.paper.style import new_figure, png_bytes
        fig = new_figure(figsize=(3, 2))
        fig.subplots().plot([0, 1], [0, 1])
        assert png_bytes(fig).startswith(b"\\x89PNG")
        assert matplotlib.get_backend() == "svg", matplotlib.get_backend()
        assert "matplotlib.pyplot" not in sys.modules
        """
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr


def test_a_figure_renders_at_the_paper_resolution_with_its_caption(tmp_path: Path) -> None:
    fig = new_figure(figsize=(4, 3))
    fig.subplots().plot([0, 1], [1, 0], color="black")
    caption(fig, ["a note long enough to wrap " * 4])
    path = tmp_path / "figure.png"
    path.write_bytes(png_bytes(fig))
    image = mpimg.imread(path)
    assert image.shape[:2] == (360, 480)  # 120 dpi
    assert float(np.min(image[:, :, :3])) < 0.3  # ink
