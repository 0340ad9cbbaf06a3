"""The imitation figure: the instant shown and the stick figures."""

from __future__ import annotations

import numpy as np

from taskrec.human.imitation_plot import key_instant, skeleton_segments
from taskrec.human.imitation_result import ImitationResult
from taskrec.robot import Robot


def test_the_key_instant_is_the_end_of_the_first_reach(imitation: ImitationResult) -> None:
    strike = imitation.analysis.segments[1]
    assert strike.hand == "right_hand"
    assert key_instant(imitation) == strike.stop


def test_stick_figures_are_in_the_torso_frame(talos: Robot) -> None:
    q = talos.posture()
    lines = skeleton_segments(talos, q, ("right_hand",))
    assert len(lines) == talos.model.njoints - 2 + 1
    assert all(line.shape == (2, 3) for line in lines)
    moved = q.copy()
    moved[:3] += [1.0, 2.0, 0.5]  # the whole robot moved in the world: the same stick figure
    again = skeleton_segments(talos, moved, ("right_hand",))
    np.testing.assert_allclose(np.array(again), np.array(lines), atol=1e-12)
