"""The relative position of two frames in the first frame's axes (placo's relative position
task): a candidate of the default library, told from the world relative position by the
look-alike rule, and recognized with its gain and target on motions made by our controller."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from _recognition_cases import moving_names, simulate_tasks

import taskrec
from taskrec.motion import Motion
from taskrec.recognition.candidates import default_candidates

#: The hands' relative position's offset [m] and the left hand's rotation below it [rad].
SHIFT = [0.05, -0.08, 0.06]
TURN = [0.3, -0.4, 0.35]
GAIN = 2.0


def _tasks(kind: str) -> list[dict[str, Any]]:
    """The hands' relative position (``kind``), and below it an orientation task that turns
    the left hand, so that its axes and the world's part ways."""
    relative = {"kind": kind, "frames": ["left_hand", "right_hand"], "gain": GAIN, "offset": SHIFT}
    turn = {"kind": "orientation", "frames": ["left_hand"], "gain": 1.0, "offset": TURN}
    return [relative, turn]


@pytest.fixture(scope="module")
def motions(talos: taskrec.Robot) -> dict[str, Motion]:
    kinds = ("relative_position", "relative_position_in_a")
    return {kind: simulate_tasks(talos, _tasks(kind)) for kind in kinds}


def test_the_default_library_has_the_hands_in_the_left_hands_axes(talos: taskrec.Robot):
    names = {c.name for c in default_candidates(talos)}
    assert "relative_position_in_a:left_hand,right_hand" in names
    assert "relative_position:left_hand,right_hand" in names


@pytest.mark.parametrize("kind", ["relative_position", "relative_position_in_a"])
def test_recognition_names_the_axes_the_relative_position_was_in(
    talos: taskrec.Robot, motions: dict[str, Motion], kind: str
):
    """Each convention is recognized as itself, with its gain and its target (in its own axes:
    the world's, or the left hand's at the target)."""
    motion = motions[kind]
    result = taskrec.recognize(talos, motion)
    name = f"{kind}:left_hand,right_hand"
    assert result.complete
    assert moving_names(result) == {name, "orientation:left_hand"}
    found = result.task(name)
    assert found.gain == pytest.approx(GAIN, rel=0.02)
    data = talos.compute_kinematics(motion.q[0], talos.model.createData())
    left = data.oMf[talos.frame_id("left_hand")]
    right = data.oMf[talos.frame_id("right_hand")]
    start = right.translation - left.translation
    if kind == "relative_position_in_a":
        start = left.rotation.T @ start
    assert np.linalg.norm(np.subtract(found.target, start + SHIFT)) < 5e-3
    assert taskrec.replay(talos, result, motion).joint_rms < 1e-3


def test_with_the_left_hand_held_the_two_conventions_are_alternatives(talos: taskrec.Robot):
    """While the left hand does not turn, its axes are a constant rotation of the world's, so
    the two relative positions are one exponential each: the result keeps one and lists the
    other as its alternative, whichever the controller ran."""
    relative = {
        "kind": "relative_position_in_a",
        "frames": ["left_hand", "right_hand"],
        "gain": GAIN,
        "offset": SHIFT,
    }
    held = {"kind": "orientation", "frames": ["left_hand"], "gain": 1.0}
    result = taskrec.recognize(talos, simulate_tasks(talos, [held, relative]))
    moving = [t for t in result.tasks if t.moving]
    assert len(moving) == 1
    names = {moving[0].name, *moving[0].alternatives}
    assert names == {
        "relative_position:left_hand,right_hand",
        "relative_position_in_a:left_hand,right_hand",
    }
    assert moving[0].gain == pytest.approx(GAIN, rel=0.02)
