"""The verdict of a recognition (:mod:`taskrec.recognition.verdict`): explained, partial or
unexplained, with each task's evidence and confidence, and the share of motion a user accepts
left unexplained."""

from __future__ import annotations

import numpy as np
import pytest

import taskrec
from taskrec.control.stackfile import scenario_from_dict
from taskrec.experiments.random_splines import SplineDraw, spline_motion, spline_rng
from taskrec.motion import Motion
from taskrec.recognition.result import RecognitionResult
from taskrec.recognition.settings import RecognitionSettings

STACK = {
    "robot": "talos",
    "dt": 0.005,
    "duration": 3.0,
    "contacts": ["left_foot", "right_foot"],
    "tasks": [
        {"kind": "com", "dims": [0, 1], "gain": 3.0},
        {"kind": "position", "frames": ["right_hand"], "gain": 2.0, "offset": [0.2, -0.1, 0.2]},
        {"kind": "position", "frames": ["left_hand"], "gain": 1.5, "offset": [0.15, 0.05, 0.1]},
        {"kind": "gaze", "frames": ["head"], "gain": 1.0, "point": [2.0, -0.5, 1.2]},
    ],
}


@pytest.fixture(scope="module")
def motion() -> Motion:
    return scenario_from_dict(STACK).simulate(noisy=False)


@pytest.fixture(scope="module")
def result(talos: taskrec.Robot, motion: Motion) -> RecognitionResult:
    return taskrec.recognize(talos, motion)


def test_a_motion_of_the_library_is_explained_with_evidence(result: RecognitionResult) -> None:
    assert result.verdict is not None and result.verdict.state == "explained"
    assert result.complete and result.verdict.unexplained <= result.verdict.accepted
    assert not result.verdict.unsupported and not result.verdict.intervals
    moving = {t.name: t for t in result.moving}
    assert set(moving) == {"position:right_hand", "position:left_hand", "gaze:head"}
    assert all(t.evidence == "model" for t in moving.values())
    assert all(t.confidence is not None and t.confidence > 0.8 for t in moving.values())
    assert all(t.evidence == "hold" for t in result.tasks if not t.moving)


def test_explained_shares_are_what_the_remaining_curve_shows(result: RecognitionResult) -> None:
    drops = -np.diff(result.remaining_motion)
    assert [t.explained for t in result.tasks] == pytest.approx(list(drops))


def test_without_the_right_hand_the_verdict_is_partial_and_says_when(
    talos: taskrec.Robot, motion: Motion
) -> None:
    """The right hand reaches for the first ~2 s (gain 2/s); no candidate describes it."""
    candidates = [
        {"kind": "com", "dims": [0, 1]},
        {"kind": "position", "frames": ["left_hand"]},
        {"kind": "gaze", "frames": ["head"]},
    ]
    partial = taskrec.recognize(talos, motion, candidates=candidates)
    verdict = partial.verdict
    assert verdict is not None and verdict.state == "partial" and not partial.complete
    assert verdict.unexplained > 0.1  # the right hand's share of the motion
    assert verdict.intervals and verdict.intervals[0][0] == pytest.approx(0.0, abs=0.06)
    assert all(0.0 <= a <= b <= motion.t[-1] for a, b in verdict.intervals)


def test_accepting_more_unexplained_motion_stops_with_fewer_tasks(
    talos: taskrec.Robot, motion: Motion
) -> None:
    """The right hand makes about half of the motion: accepting 60 % unexplained stops after
    it, and the verdict is explained all the same."""
    loose = taskrec.recognize(talos, motion, settings=RecognitionSettings(unexplained=0.6))
    assert loose.verdict is not None and loose.verdict.state == "explained"
    assert 0.3 < loose.verdict.unexplained <= 0.6
    assert [t.name for t in loose.moving] == ["position:right_hand"]


@pytest.mark.parametrize("robot_name", ["talos", "g1"])
def test_random_joint_splines_are_not_explained(robot_name: str) -> None:
    """No controller made them: the verdict is not ``explained``, and the tasks the paper's
    rule pushes have no evidence."""
    robot = taskrec.load_robot(robot_name)
    motion = spline_motion(robot, spline_rng(0, 0), SplineDraw(duration=2.0))
    out = taskrec.recognize(robot, motion)
    assert out.verdict is not None and out.verdict.state != "explained" and not out.complete
    assert out.verdict.unexplained > 0.5
    assert sum(t.evidence == "none" for t in out.tasks) >= len(out.tasks) - 1


def test_the_verdict_and_evidence_survive_json(result: RecognitionResult) -> None:
    back = RecognitionResult.from_dict(result.to_dict())
    assert back.verdict == result.verdict
    assert [(t.evidence, t.confidence) for t in back.tasks] == [
        (t.evidence, t.confidence) for t in result.tasks
    ]


def test_tasks_are_left_out_without_evidence_first_then_the_least_supported(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """All tasks without evidence go at once; then one task at a time, the least supported,
    while its support is below 1 (two tasks that explain the same motion each have none)."""
    from types import SimpleNamespace

    from taskrec.recognition import pipeline

    a, b, c = (SimpleNamespace(name=n) for n in "abc")
    supports = {"a": 5.0, "b": 0.4, "c": 0.2}
    monkeypatch.setattr(pipeline, "support", lambda problem, ordered, cand: supports[cand.name])
    ordered = [a, b, c]
    evidence = {"a": "model", "b": "none", "c": "hold"}
    assert pipeline._left_out(None, ordered, evidence) == [b]
    evidence["b"] = "law"
    assert pipeline._left_out(None, ordered, evidence) == [c]
    supports["c"] = 1.5
    assert pipeline._left_out(None, ordered, evidence) == [b]
    supports["b"] = 1.0
    assert pipeline._left_out(None, ordered, evidence) == []
