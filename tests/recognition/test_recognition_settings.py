"""Recognition settings: their file form (dict, YAML, JSON) and its validation."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from taskrec.control.controller import SolverSettings
from taskrec.errors import TaskrecError
from taskrec.recognition.settings import (
    RecognitionSettings,
    SettingsError,
    load_settings,
    settings_from_dict,
    settings_to_dict,
)


def test_to_dict_is_json_and_round_trips() -> None:
    settings = RecognitionSettings(
        significance=4.0, floor=1e-3, window=7, controller=SolverSettings(damping=0.0)
    )
    data = settings_to_dict(settings)
    assert data["controller"]["damping"] == 0.0
    assert data["window"] == 7
    assert json.loads(json.dumps(data)) == data
    assert settings_from_dict(json.loads(json.dumps(data)), "x") == settings


def test_partial_dict_keeps_defaults() -> None:
    settings = settings_from_dict({"floor": 0.01, "controller": {"damping": 0.2}}, "x")
    assert settings.floor == 0.01
    assert settings.unexplained == RecognitionSettings().unexplained == 0.002
    assert settings_from_dict({"unexplained": 0.05}, "x").unexplained == 0.05
    assert settings.controller.damping == 0.2
    default = RecognitionSettings()
    assert settings.significance == default.significance
    assert settings.decision_step == default.decision_step
    assert settings.controller.damping_threshold == SolverSettings().damping_threshold
    assert settings_from_dict({}, "x") == default


def test_the_damping_law_is_estimated_unless_given() -> None:
    assert RecognitionSettings().controller is None
    assert settings_from_dict({"controller": None}, "x").controller is None
    data = settings_to_dict(RecognitionSettings())
    assert data["controller"] is None
    assert settings_from_dict(json.loads(json.dumps(data)), "x") == RecognitionSettings()


def test_ints_and_yaml_exponent_strings_are_numbers() -> None:
    settings = settings_from_dict({"significance": 5, "floor": "2e-3"}, "x")
    assert settings.significance == 5.0 and isinstance(settings.significance, float)
    assert settings.floor == 2e-3


@pytest.mark.parametrize(
    ("data", "field"),
    [
        ({"flor": 0.1}, "flor"),
        ({"controller": {"dampng": 0.1}}, "controller.dampng"),
        ({"significance": "high"}, "significance"),
        ({"significance": True}, "significance"),
        ({"significance": 0.0}, "significance"),
        ({"floor": -0.1}, "floor"),
        ({"floor": 1.0}, "floor"),
        ({"unexplained": -0.01}, "unexplained"),
        ({"unexplained": 1.5}, "unexplained"),
        ({"decision_step": float("nan")}, "decision_step"),
        ({"decision_step": float("inf")}, "decision_step"),
        ({"window": 4}, "window"),
        ({"window": 0}, "window"),
        ({"window": 3.0}, "window"),
        ({"controller": {"damping": -1}}, "controller.damping"),
        ({"controller": {"damping_threshold": 0}}, "controller.damping_threshold"),
        ({"controller": {"joint_limits": "yes"}}, "controller.joint_limits"),
        ({"controller": 0.1}, "controller"),
    ],
)
def test_invalid_fields_are_refused_naming_source_and_field(
    data: dict[str, object], field: str
) -> None:
    with pytest.raises(SettingsError) as info:
        settings_from_dict(data, "my.yaml")
    message = str(info.value)
    assert isinstance(info.value, TaskrecError)
    assert message.startswith("my.yaml: ")
    assert f"'{field}'" in message
    assert "\n" not in message


def test_not_a_mapping_is_refused() -> None:
    with pytest.raises(SettingsError, match=r"^s\.yaml: "):
        settings_from_dict([1, 2], "s.yaml")  # type: ignore[arg-type]  # a bad file's content


def test_load_yaml_and_json(tmp_path: Path) -> None:
    yaml_file = tmp_path / "s.yaml"
    yaml_file.write_text("significance: 4\nfloor: 1.0e-3\ncontroller:\n  damping: 0.05\n")
    settings = load_settings(yaml_file)
    assert settings == RecognitionSettings(
        significance=4.0, floor=1e-3, controller=SolverSettings(damping=0.05)
    )
    json_file = tmp_path / "s.json"
    json_file.write_text(json.dumps({"decision_step": 0.0, "window": None}))
    assert load_settings(json_file) == RecognitionSettings(decision_step=0.0)
    empty = tmp_path / "empty.yaml"
    empty.write_text("")
    assert load_settings(empty) == RecognitionSettings()


def test_load_errors_name_the_file(tmp_path: Path) -> None:
    with pytest.raises(SettingsError, match=r"missing\.yaml: file not found"):
        load_settings(tmp_path / "missing.yaml")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(SettingsError, match=r"bad\.json: invalid JSON at line 1"):
        load_settings(bad)
    wrong = tmp_path / "wrong.yaml"
    wrong.write_text("floor: [1, 2]\n")
    with pytest.raises(SettingsError, match=r"wrong\.yaml: field 'floor'"):
        load_settings(wrong)
