"""The robot hands' references: which hands, the blend of the fits' residuals, the preparation."""

from __future__ import annotations

import numpy as np
import pytest

from taskrec.human.analysis import ClipAnalysis
from taskrec.human.reference import HandReference, blend_residuals, mapped_hands, plan_imitation
from taskrec.robot import Robot


def test_the_punching_hand_is_mapped_first(punch: ClipAnalysis) -> None:
    assert mapped_hands(punch) == ["right_hand", "left_hand"]


def test_the_residual_blend_goes_from_one_end_to_the_other_without_a_jump() -> None:
    t = np.linspace(2.0, 3.0, 101)
    a, b = np.array([0.01, -0.02, 0.0]), np.array([-0.03, 0.0, 0.01])
    bridge = blend_residuals(t, a, b)
    np.testing.assert_allclose(bridge[0], a, atol=1e-15)
    np.testing.assert_allclose(bridge[-1], b, atol=1e-15)
    np.testing.assert_allclose(bridge[50], (a + b) / 2, atol=1e-12)  # symmetric profile
    assert np.abs(np.diff(bridge[:2], axis=0)).max() < 1e-5  # starts at rest


def test_a_hand_reference_prepares_then_follows_the_clip() -> None:
    from scipy.interpolate import CubicSpline

    t = np.linspace(0.0, 1.0, 11)
    clip = CubicSpline(t, np.column_stack([t, 0 * t, 0 * t + 0.5]))
    reference = HandReference(np.zeros(3), clip, preparation=2.0, end=1.0)
    np.testing.assert_allclose(reference.at(0.0), [0.0, 0.0, 0.0])
    np.testing.assert_allclose(reference.at(1.0), [0.0, 0.0, 0.25])  # halfway of the blend
    np.testing.assert_allclose(reference.at(2.0), [0.0, 0.0, 0.5])
    np.testing.assert_allclose(reference.at(2.5), [0.5, 0.0, 0.5])
    np.testing.assert_allclose(reference.at(9.0), [1.0, 0.0, 0.5])  # held at the clip's end
    assert reference.at(1.999)[2] == pytest.approx(0.5, abs=1e-6)


def test_the_reaches_replace_the_path_within_the_reaching_segments_only(
    humanoid: Robot, talos: Robot, punch: ClipAnalysis
) -> None:
    reach = plan_imitation(punch, punch.motion, humanoid, talos, "reach", 1.0)
    path = plan_imitation(punch, punch.motion, humanoid, talos, "path", 1.0)
    np.testing.assert_array_equal(reach.scaled["right_hand"], path.scaled["right_hand"])
    np.testing.assert_array_equal(reach.commanded["left_hand"], path.commanded["left_hand"])
    inside = np.zeros(len(reach.t), dtype=bool)
    for k in punch.reaching_segments():
        window = punch.fits[k].window
        inside[window] = True
        ends = [window.start, window.stop - 1]  # continuous: the measured path at both ends
        np.testing.assert_allclose(
            reach.commanded["right_hand"][ends], path.commanded["right_hand"][ends], atol=1e-12
        )
    gap = np.linalg.norm(reach.commanded["right_hand"] - path.commanded["right_hand"], axis=1)
    assert np.all(gap[~inside] == 0.0)
    assert gap[inside].max() > 1e-3  # m: the fitted reach, not the measured path
