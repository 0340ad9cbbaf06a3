"""The recognition result and its JSON (:mod:`taskrec.recognition.result`)."""

from __future__ import annotations

import json

import pytest
from _recognition_cases import look_alike_motions

import taskrec
from taskrec.control.controller import SolverSettings
from taskrec.errors import TaskrecError
from taskrec.motion import Motion
from taskrec.recognition.result import RecognitionResult, load_result, save_result
from taskrec.recognition.settings import RecognitionSettings


@pytest.fixture(scope="module")
def look_alike(talos: taskrec.Robot) -> dict[str, Motion]:
    return look_alike_motions(talos)


def test_result_json_has_the_documented_fields_and_round_trips(
    talos: taskrec.Robot, look_alike: dict[str, Motion]
) -> None:
    result = taskrec.recognize(talos, look_alike["no_task"])
    content = json.loads(result.to_json())
    assert {"robot", "contacts", "tasks", "remaining_motion", "stop"} <= set(content)
    task = content["tasks"][0]
    fields = {"name", "kind", "frames", "joints", "dims", "gain", "target", "point", "score"}
    assert fields | {"moving", "priority"} <= set(task)
    assert task["dims"] == [0, 1, 2] and task["frames"] == ["right_hand"]
    assert {"criterion", "value", "threshold"} <= set(content["stop"])
    assert RecognitionResult.from_dict(content).to_json() == result.to_json()


def test_the_settings_used_are_recorded_and_read_back(
    talos: taskrec.Robot, look_alike: dict[str, Motion], tmp_path
) -> None:
    """``recognize`` records its settings; the JSON holds them under ``settings`` and a saved
    result reads them back; a result written before settings were recorded loads with None."""
    settings = RecognitionSettings(significance=4.0, controller=SolverSettings(damping=0.05))
    result = taskrec.recognize(talos, look_alike["no_task"], settings=settings)
    assert result.settings == settings
    content = json.loads(result.to_json())
    assert content["settings"]["significance"] == 4.0
    assert content["settings"]["controller"]["damping"] == 0.05
    path = save_result(result, tmp_path / "result.json")
    assert load_result(path).settings == settings
    del content["settings"]
    old = tmp_path / "old.json"
    old.write_text(json.dumps(content))
    assert load_result(old).settings is None
    assert RecognitionResult.from_dict(content).to_dict() == content  # no settings written
    content["settings"] = {"significance": -1.0}
    old.write_text(json.dumps(content))
    with pytest.raises(TaskrecError, match=r"old\.json: settings"):
        load_result(old)
