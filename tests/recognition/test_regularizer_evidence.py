"""A second-order task whose PD fit is pulled by TSID's posture regularizer gets its evidence
from the controller's law around it (:mod:`taskrec.recognition.regularizer_evidence`): dev draw 6
of ``benchmarks/recognition.py`` (series 0) at σ = 0, whose 3-D CoM task the second-order
selection, pushing only candidates with evidence, used to miss (it read the CoM's xy instead,
and the verdict was partial). Needs TSID's environment."""

from __future__ import annotations

import pytest

import taskrec
from taskrec.experiments.scenarios import random_scenario, scenario_rng
from taskrec.experiments.third_party.tsid_controller import generate_tsid, tsid_environment_ready
from taskrec.recognition.result import EXPLAINED
from taskrec.robot import Robot

DRAW = 6
TRUE_MOVING = {
    "posture:torso",
    "posture:neck",
    "orientation:left_hand",
    "orientation:right_hand",
    "com",
}


@pytest.fixture(scope="module")
def result(talos: Robot) -> taskrec.RecognitionResult:
    if not tsid_environment_ready():
        pytest.skip("TSID's environment is not made")
    motion = generate_tsid(talos, random_scenario(talos, scenario_rng(0, DRAW))).motion
    return taskrec.recognize(talos, motion)


def test_the_com_is_found_by_the_regularizers_law(result: taskrec.RecognitionResult) -> None:
    assert {task.name for task in result.moving} == TRUE_MOVING
    com = next(task for task in result.moving if task.name == "com")
    assert com.evidence == "law" and com.estimate == "pd"


def test_the_whole_stack_leaves_the_regularizers_motion(
    result: taskrec.RecognitionResult,
) -> None:
    assert result.verdict is not None and result.verdict.state == EXPLAINED
    regularizer = result.stop.get("regularizer")
    assert regularizer is not None
    assert regularizer["kp"] == pytest.approx(1.0, rel=0.02)
    assert regularizer["kd"] == pytest.approx(2.0, rel=0.02)
