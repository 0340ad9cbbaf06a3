"""A second-order reading replaces the first-order one only when it leaves significantly less
of the motion unexplained (:func:`taskrec.recognition.pipeline._first_or_second_order`): dev
draw 14 of ``benchmarks/recognition.py`` (series 0) made by pink at σ = 0, a left hand's
orientation and the left elbow in its own axes under held torso joints and right elbow. Both
readings leave less than the floor (0.07 % and 0.04 % of the motion); the second one read the
hand's orientation as its decoupled pose, a hand position no controller ran."""

from __future__ import annotations

import pytest

import taskrec
from taskrec.experiments.scenarios import random_scenario, scenario_rng
from taskrec.recognition.result import EXPLAINED
from taskrec.robot import Robot

DRAW = 14


def test_the_first_order_reading_stays_when_both_explain_the_motion(talos: Robot) -> None:
    pytest.importorskip("pink")
    from taskrec.experiments.third_party.pink_controller import generate_pink

    motion = generate_pink(talos, random_scenario(talos, scenario_rng(0, DRAW))).motion
    result = taskrec.recognize(talos, motion)
    assert {task.name for task in result.moving} == {
        "orientation:left_hand",
        "frame:left_elbow[012]",
    }
    assert all(task.estimate != "pd" for task in result.moving)
    assert result.verdict is not None and result.verdict.state == EXPLAINED
