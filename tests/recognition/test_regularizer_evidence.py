"""A second-order task whose PD fit is pulled by TSID's posture regularizer gets its evidence
from the controller's law around it (:mod:`taskrec.recognition.regularizer_evidence`): dev draw 6
of ``benchmarks/recognition.py`` (series 0) at σ = 0, whose 3-D CoM task the second-order
selection, pushing only candidates with evidence, used to miss (it read the CoM's xy instead,
and the verdict was partial). Needs TSID's environment."""

from __future__ import annotations

import pytest
from _recognition_cases import DEV_DRAW_6_MOVING

import taskrec
from taskrec.experiments.scenarios import random_scenario, scenario_rng
from taskrec.experiments.third_party.tsid_controller import generate_tsid, tsid_environment_ready
from taskrec.recognition.result import EXPLAINED
from taskrec.robot import Robot

DRAW = 6
TRUE_MOVING = DEV_DRAW_6_MOVING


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


def _recognized(talos: Robot, draw: int) -> taskrec.RecognitionResult:
    if not tsid_environment_ready():
        pytest.skip("TSID's environment is not made")
    motion = generate_tsid(talos, random_scenario(talos, scenario_rng(0, draw))).motion
    return taskrec.recognize(talos, motion)


def test_a_hold_the_task_drags_comes_with_it(talos: Robot) -> None:
    """Dev draw 41 (a slow CoM under a held torso position): below the CoM alone the law fails,
    since the regularizer would have moved the torso, which the CoM's motion drags unless it is
    held; the hold the selection pushes next is tested with it. The verdict was unexplained."""
    result = _recognized(talos, 41)
    assert {task.name for task in result.moving} == {"com"}
    assert {task.name for task in result.tasks if task.estimate == "hold"} == {"position:torso"}
    assert result.verdict is not None and result.verdict.state == EXPLAINED


def test_a_pd_fit_the_law_supports_merges_a_frames_position_and_orientation(talos: Robot) -> None:
    """Dev draw 2 (a right hand's decoupled pose): its orientation and its position were two PD
    tasks, the pose's fit being pulled by the regularizer above the floor; with the law holding
    below them the pose takes their place, and TSID's decoupled pose, whose fit the data cannot
    tell from it, is its alternative."""
    result = _recognized(talos, 2)
    moving = {task.name: task for task in result.moving}
    assert set(moving) == {"orientation:head", "pose:right_hand"}
    alternatives = set(moving["pose:right_hand"].alternatives)
    assert "pose_decoupled:right_hand" in alternatives
    assert result.verdict is not None and result.verdict.state == EXPLAINED


def test_tasks_missing_together_are_found_as_a_group(talos: Robot) -> None:
    """Dev draw 21 noise-free: the torso's position, the left elbow and the held right hand are
    all missing below the torso's posture, and no one of them alone restores the law. The group
    is found, and the torso's orientation, which the forward steps take first, is not kept. The
    verdict was partial, with nine tenths of the motion left."""
    result = _recognized(talos, 21)
    moving = {task.name: task for task in result.moving}
    assert {"position:torso", "position:left_elbow", "posture:torso"} <= set(moving)
    assert moving["position:torso"].evidence == "law"
    assert moving["position:left_elbow"].evidence == "law"
    assert "orientation:torso" not in moving
    assert result.verdict is not None and result.verdict.state == EXPLAINED
