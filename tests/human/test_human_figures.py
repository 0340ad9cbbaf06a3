"""The paper's Fig. 8 and Fig. 9: which movement is shown, the empty case, lazy matplotlib."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path

from taskrec.human.analysis import ClipAnalysis
from taskrec.human.figures import featured_segment, plot_fig8, plot_fig9


def test_fig8_features_the_fastest_reaching_segment(punch: ClipAnalysis) -> None:
    assert featured_segment(punch) == 1  # the strike (after the left swing), not its return
    assert punch.segments[1].peak_speed > punch.segments[2].peak_speed


def test_a_clip_without_movement_still_gets_both_figures(
    punch: ClipAnalysis, tmp_path: Path
) -> None:
    still = dataclasses.replace(punch, segments=[], fits=[], episodes=[], episode_of={})
    assert featured_segment(still) is None
    for plot, name in ((plot_fig8, "fig8.png"), (plot_fig9, "fig9.png")):
        written = plot(still, tmp_path / name)
        assert written.read_bytes()[:4] == b"\x89PNG"


def test_importing_the_figures_does_not_import_matplotlib() -> None:
    code = (
        "import sys, taskrec.human.figures, taskrec.human.imitation_plot, taskrec.human; "
        "taskrec.human.human_report; taskrec.human.imitate_clip; "
        "assert 'matplotlib' not in sys.modules, 'matplotlib imported'"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
