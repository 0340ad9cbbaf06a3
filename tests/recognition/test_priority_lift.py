"""A damped task below one task and above lower ones that nothing disturbs: the priority order
lifts it above the top group's tasks it needs below it (``priority._lifted``). Dev draw 28 of
``benchmarks/recognition.py``'s seed series 1 (a dev series), made by our controller: the
head's position, then the torso's position (damped: the smallest singular value of its
Jacobian below the head's is 0.03, under the controller's 0.1), then the right hand's
orientation, the hands' relative position and the torso's posture."""

from __future__ import annotations

import pytest

import taskrec
from taskrec.experiments.scenarios import random_scenario, scenario_rng
from taskrec.motion import Motion
from taskrec.recognition import priority

TRUE_MOVING = {
    "position:head",
    "position:torso",
    "orientation:right_hand",
    "relative_position:left_hand,right_hand",
    "posture:torso",
}
TORSO_GAIN = 0.87  # s⁻¹, the scenario's


@pytest.fixture(scope="module")
def motion(talos: taskrec.Robot) -> Motion:
    scenario = random_scenario(talos, scenario_rng(1, 28))
    return scenario.motion


def _moving(result: taskrec.RecognitionResult) -> dict[str, taskrec.RecognizedTask]:
    return {t.name: t for t in result.tasks if t.moving}


def test_the_damped_torso_is_placed_below_the_head_and_above_the_others(
    talos: taskrec.Robot, motion: Motion
):
    result = taskrec.recognize(talos, motion)
    moving = _moving(result)
    assert set(moving) == TRUE_MOVING
    assert result.verdict is not None and result.verdict.state == "explained"
    torso = moving["position:torso"]
    assert torso.evidence == "law"
    assert torso.gain == pytest.approx(TORSO_GAIN, rel=0.02)
    assert moving["position:head"].priority < torso.priority < moving["posture:torso"].priority


def test_without_the_lift_the_torso_has_no_evidence(
    talos: taskrec.Robot, motion: Motion, monkeypatch: pytest.MonkeyPatch
):
    """Below every task of the top group, the torso's law fails: it is left out."""
    monkeypatch.setattr(priority, "_lifted", lambda *args: None)
    result = taskrec.recognize(talos, motion)
    assert "position:torso" not in _moving(result)
    assert result.verdict is not None and result.verdict.state != "explained"
