"""The simplification leaves the motion as explained as the selection left it
(:func:`taskrec.recognition.simplify.keeps_regularizer`): dev draw 39 of
``benchmarks/recognition.py`` (series 0) made by pink at σ = 0, a left hand's orientation under
a CoM held on its three axes. The selection stops on pink's posture regularizer, with 0.47 % of
the motion left (above the floor, 0.2 %). Shrinking the CoM's hold to its two horizontal axes
explains as much by the floor, and leaves the vertical free to a regularizer that did not move
it: the invariant then fails, and the verdict was partial."""

from __future__ import annotations

import pytest

import taskrec
from taskrec.experiments.scenarios import random_scenario, scenario_rng
from taskrec.recognition.result import EXPLAINED
from taskrec.robot import Robot

DRAW = 39


@pytest.fixture(scope="module")
def result(talos: Robot) -> taskrec.RecognitionResult:
    pytest.importorskip("pink")
    from taskrec.experiments.third_party.pink_controller import generate_pink

    motion = generate_pink(talos, random_scenario(talos, scenario_rng(0, DRAW))).motion
    return taskrec.recognize(talos, motion)


def test_the_com_keeps_its_three_held_axes(result: taskrec.RecognitionResult) -> None:
    holds = {task.name for task in result.tasks if task.estimate == "hold"}
    assert holds == {"com"}
    assert {task.name for task in result.moving} == {"orientation:left_hand"}


def test_the_motion_left_is_the_regularizers(result: taskrec.RecognitionResult) -> None:
    assert result.verdict is not None and result.verdict.state == EXPLAINED
    assert result.stop.get("regularizer") is not None
