"""The safe reader of YAML/JSON files (:mod:`taskrec.text_files`) and the Python API of every
loader built on it: hostile files and wrong types give one-line errors of the loader's own
:class:`~taskrec.errors.TaskrecError` subclass, naming the file and the field."""

from __future__ import annotations

import copy
import json
import os
import time
from pathlib import Path

import numpy as np
import pytest
from _text_formats import (
    ALIAS_BOMB,
    CANDIDATES_TEXT,
    HUGE_INTEGER,
    MAPPING_TEXT,
    RESULT,
    RESULT_TEXT,
    SEGMENTATION,
    SEGMENTATION_TEXT,
    SETTINGS_TEXT,
    STACK,
    STACK_TEXT,
    deadline,
)

from taskrec.control.controller import SolverSettings
from taskrec.control.stackfile import MAX_DURATION, load_stack_file, scenario_from_dict
from taskrec.errors import (
    CandidateError,
    MotionError,
    ResultError,
    SettingsError,
    StackFileError,
    TaskrecError,
    TaskSpecError,
)
from taskrec.human.point_mapping import load_point_mapping
from taskrec.recognition.candidates import check_candidates, load_candidates
from taskrec.recognition.result import RecognitionResult, load_result
from taskrec.recognition.settings import RecognitionSettings, load_settings
from taskrec.robot import Robot
from taskrec.sequence.segments_file import load_replay_source, load_segmentation
from taskrec.tasks.spec import build_task
from taskrec.text_files import (
    MAX_DEPTH,
    QUOTE_LIMIT,
    integer_field,
    load_data,
    load_json,
    load_yaml,
    number_field,
    numbers_field,
    parse_json,
    parse_yaml,
    quoted,
    read_text,
)


class OwnError(TaskrecError):
    """The caller's error class, which the reader must raise."""


def _raises(call, fragment: str, error: type[Exception] = OwnError) -> str:
    with pytest.raises(error) as info:
        call()
    message = str(info.value)
    assert fragment in message, message
    assert "\n" not in message
    return message


# --- quoting ---------------------------------------------------------------------------------


def test_quoted_cuts_long_values_without_rendering_them_whole() -> None:
    assert quoted("jump") == "'jump'"
    assert quoted([1, 2]) == "[1, 2]"
    long = quoted("x" * 10**6)
    assert len(long) <= QUOTE_LIMIT and "..." in long
    started = time.perf_counter()
    nested = [[list(range(10**4))] * 10**3] * 10**2  # 10^9 numbers if rendered in full
    text = quoted(nested)
    assert time.perf_counter() - started < 0.5 and len(text) <= QUOTE_LIMIT
    assert quoted(10**5000).startswith("<an integer of")
    assert len(quoted("y" * 500, limit=20)) == 20
    assert "\n" not in quoted("a\nb" * 100)


# --- what is read ----------------------------------------------------------------------------


def test_only_regular_files_are_opened(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe.yaml"
    os.mkfifo(fifo)  # no writer: opening it for reading would block forever
    zero = tmp_path / "zero.json"
    zero.symlink_to("/dev/zero")
    with deadline(10):
        _raises(lambda: read_text(fifo, OwnError), "named pipe (FIFO)")
        _raises(lambda: load_json(zero, OwnError), "character device")
        _raises(lambda: load_yaml(tmp_path, OwnError), "is a folder")
        _raises(lambda: load_yaml(tmp_path / "none.yaml", OwnError), "none.yaml: file not found")
        _raises(lambda: read_text(str(tmp_path / "a\0b"), OwnError), "not a valid file name")


def test_the_size_cap_is_checked_before_reading(tmp_path: Path) -> None:
    path = tmp_path / "a.json"
    path.write_text("[" + " " * 98 + "]")  # 100 bytes
    assert read_text(path, OwnError, limit=100).startswith("[")
    message = _raises(lambda: read_text(path, OwnError, limit=99), "MiB such a file may have")
    assert message.startswith(f"{path}: 100 bytes")


def test_text_must_be_utf8_and_a_bom_is_skipped(tmp_path: Path) -> None:
    path = tmp_path / "s.yaml"
    path.write_bytes(b"\xef\xbb\xbfa: 1\n")
    assert load_yaml(path, OwnError) == {"a": 1}
    path.write_bytes(b"a: caf\xe9\n")
    _raises(lambda: load_yaml(path, OwnError), "not UTF-8 text (byte 0xe9 at offset 6)")


# --- YAML ------------------------------------------------------------------------------------


def test_plain_yaml_is_read_as_data() -> None:
    content = parse_yaml("a: [1, 2.5, .nan, x]\nb: {c: null, d: true}\n", "f.yaml")
    assert content["a"][:2] == [1, 2.5] and content["a"][2] != content["a"][2]
    assert content["b"] == {"c": None, "d": True}
    assert parse_yaml("", "f.yaml") is None


def test_the_alias_bomb_fails_at_once() -> None:
    started = time.perf_counter()
    message = _raises(lambda: parse_yaml(ALIAS_BOMB, "bomb.yaml", OwnError), "aliases")
    assert time.perf_counter() - started < 1.0
    assert message.startswith("bomb.yaml: invalid YAML at line 1") and len(message) < 200
    _raises(lambda: parse_yaml("a: &x 1\nb: 2\n", "f", OwnError), "(&x)")  # an anchor alone
    _raises(lambda: parse_yaml("a: 1\nb: *x\n", "f", OwnError), "invalid YAML")


def test_duplicate_keys_are_refused_naming_the_key() -> None:
    message = _raises(lambda: parse_yaml("dt: 1\nduration: 2\ndt: 3\n", "f", OwnError), "'dt'")
    assert "line 3" in message and "duplicate key" in message
    nested = "tasks:\n  - {kind: com, gain: 1, gain: 2}\n"
    _raises(lambda: parse_yaml(nested, "f", OwnError), "duplicate key 'gain'")
    _raises(lambda: parse_yaml("[1, 2]: a\n", "f", OwnError), "unhashable")
    assert parse_yaml("1: a\n'1': b\n", "f") == {1: "a", "1": "b"}  # different keys


def test_yaml_limits_nesting_integers_and_tags() -> None:
    assert parse_yaml("[" * MAX_DEPTH + "]" * MAX_DEPTH, "f") is not None
    deep = "[" * (MAX_DEPTH + 1) + "]" * (MAX_DEPTH + 1)
    _raises(lambda: parse_yaml(deep, "f", OwnError), "nested too deeply")
    _raises(lambda: parse_yaml(f"a: {HUGE_INTEGER}\n", "f", OwnError), "4300 digits")
    _raises(lambda: parse_yaml("!!python/object/apply:os.system [ls]", "f", OwnError), "tag")
    _raises(lambda: parse_yaml("a: 2020-02-30\n", "f", OwnError), "invalid YAML value")
    _raises(lambda: parse_yaml("a: \x07\n", "f", OwnError), "unacceptable character")


# --- JSON ------------------------------------------------------------------------------------


def test_json_refuses_duplicates_huge_integers_and_deep_nesting() -> None:
    assert parse_json('{"a": [1, NaN]}', "f")["a"][0] == 1
    _raises(lambda: parse_json('{"a": 1, "b": {"c": 1, "c": 2}}', "f", OwnError), "key 'c'")
    _raises(lambda: parse_json(f"[{HUGE_INTEGER}]", "f", OwnError), "4300 digits")
    _raises(lambda: parse_json("[" * 5000 + "]" * 5000, "f", OwnError), "nested too deeply")
    deep = "[" * (MAX_DEPTH + 1) + "]" * (MAX_DEPTH + 1)
    _raises(lambda: parse_json(deep, "f", OwnError), "nested too deeply")
    assert parse_json("[" * MAX_DEPTH + "]" * MAX_DEPTH, "f") is not None
    _raises(lambda: parse_json(" \n", "f", OwnError), "f: the file is empty")
    _raises(lambda: parse_json('{"a": ', "f", OwnError), "invalid JSON at line 1")


def test_load_data_picks_the_parser_by_suffix(tmp_path: Path) -> None:
    (tmp_path / "a.JSON").write_text('{"a": 1}')
    (tmp_path / "a.yml").write_text("a: 1\n")
    assert load_data(tmp_path / "a.JSON") == load_data(tmp_path / "a.yml") == {"a": 1}
    (tmp_path / "b.json").write_text("a: 1\n")  # YAML in a .json file
    _raises(lambda: load_data(tmp_path / "b.json", OwnError), "invalid JSON")


# --- field checks ----------------------------------------------------------------------------


def test_field_checks_name_the_field_and_refuse_booleans() -> None:
    _raises(lambda: number_field(True, "dt", OwnError), "dt: must be a number, not True")
    _raises(lambda: number_field(10**400, "dt", OwnError), "dt: must be a finite number")
    assert number_field(float("nan"), "x", OwnError, finite=False) != 0
    _raises(lambda: integer_field(1.0, "priority", OwnError), "priority: must be an integer")
    _raises(lambda: integer_field(False, "priority", OwnError), "priority")
    _raises(lambda: numbers_field([1, 2], "target", OwnError, 3), "target: must have 3 values")
    _raises(lambda: numbers_field([1, "a"], "target", OwnError), "target[1]: must be a number")
    _raises(lambda: numbers_field([1e308], "t", OwnError, bound=1e3), "t[0]: 1e+308 is beyond")
    message = _raises(lambda: number_field("z" * 10**5, "gain", OwnError), "gain")
    assert len(message) < 120


# --- every loader, by its own error class ----------------------------------------------------

LOADERS = [
    ("stack.yaml", STACK_TEXT, load_stack_file, StackFileError),
    ("candidates.yaml", CANDIDATES_TEXT, "candidates", CandidateError),
    ("settings.yaml", SETTINGS_TEXT, load_settings, SettingsError),
    ("result.json", RESULT_TEXT, load_result, ResultError),
    ("segmentation.json", SEGMENTATION_TEXT, load_segmentation, ResultError),
    ("replay.json", RESULT_TEXT, load_replay_source, ResultError),
    ("mapping.yaml", MAPPING_TEXT, load_point_mapping, MotionError),
]


def _loader(load, talos: Robot):
    return (lambda path: load_candidates(path, talos)) if load == "candidates" else load


@pytest.mark.parametrize(("name", "valid", "load", "error"), LOADERS)
def test_each_loader_reads_its_valid_file_and_refuses_hostile_ones(
    name: str, valid: str, load, error: type[TaskrecError], talos: Robot, tmp_path: Path
) -> None:
    read = _loader(load, talos)
    path = tmp_path / name
    path.write_text(valid)
    assert read(path) is not None
    raw = valid.encode()
    if name.endswith(".yaml"):
        repeated = (b"x: &a 1\n" + raw, "aliases")
    else:  # the first key of the object given twice
        first_key = json.loads(valid).__iter__().__next__()
        repeated = (json.dumps({first_key: 1})[:-1].encode() + b", " + raw[1:], "duplicate key")
    hostile = {
        "not UTF-8": raw[:5] + b"\xff" + raw[5:],
        "invalid": b"\x00\x01{[",
        repeated[1]: repeated[0],
    }
    for fragment, data in hostile.items():
        path.write_bytes(data)
        message = _raises(lambda: read(path), "", error)
        assert str(path) in message and (fragment in message or fragment == "invalid")
    fifo = tmp_path / f"fifo_{name}"
    os.mkfifo(fifo)
    with deadline(10):
        assert "named pipe" in _raises(lambda: read(fifo), str(fifo), error)


def test_the_valid_files_read_back_exactly(talos: Robot, tmp_path: Path) -> None:
    path = tmp_path / "r.json"
    path.write_text(RESULT_TEXT)
    assert load_result(path).to_dict() == RESULT
    path.write_text(SEGMENTATION_TEXT)
    segmentation = load_segmentation(path)
    assert [s.start for s in segmentation.segments] == [0.0, 0.15]
    assert segmentation.segments[1].result.settings == RecognitionSettings()
    path = tmp_path / "s.yaml"
    path.write_text(SETTINGS_TEXT)
    assert load_settings(path) == RecognitionSettings(
        significance=3.0, floor=0.002, controller=SolverSettings(damping=0.1)
    )
    path = tmp_path / "c.yaml"
    path.write_text(CANDIDATES_TEXT)
    names = [c.name for c in load_candidates(path, talos)]
    assert names == ["position:right_hand", "com[xy]", "posture:head_1_joint,head_2_joint"]
    path = tmp_path / "m.yaml"
    path.write_text(MAPPING_TEXT)
    mapping = load_point_mapping(path)
    assert mapping.roles["right_hand"] == ("RWRA", "RWRB") and mapping.units == "mm"


# --- the Python API --------------------------------------------------------------------------


def test_result_from_dict_checks_every_field() -> None:
    assert RecognitionResult.from_dict(copy.deepcopy(RESULT)).to_dict() == RESULT
    for path, value, field in [
        (("stop",), "x", "stop"),
        (("info",), [1], "info"),
        (("remaining_motion",), [None], "remaining_motion[0]"),
        (("contacts",), [["left_foot"]], "contacts[0]"),
        (("tasks", 1, "point"), [1e308, 0, 0], "tasks[1].point[0]"),
        (("tasks", 2, "target", "translation"), [[1, 2, 3]], "tasks[2].target.translation"),
    ]:
        content = copy.deepcopy(RESULT)
        holder = content
        for key in path[:-1]:
            holder = holder[key]
        holder[path[-1]] = value
        message = _raises(lambda c=content: RecognitionResult.from_dict(c), field, ResultError)
        assert message.startswith(field)
    _raises(lambda: RecognitionResult.from_dict([1]), "not a recognition result", ResultError)


def test_segmentation_refuses_a_period_that_would_overflow(tmp_path: Path) -> None:
    content = copy.deepcopy(SEGMENTATION)
    content["info"]["dt"] = 5e-303
    path = tmp_path / "s.json"
    path.write_text(json.dumps(content))
    _raises(lambda: load_segmentation(path), "info.dt", ResultError)


def test_candidates_of_the_wrong_type_are_candidate_errors(talos: Robot) -> None:
    for entry, fragment in [
        ({"kind": ["position"], "frames": ["right_hand"]}, "unknown kind ['position']"),
        ({"kind": "posture", "joints": 3}, "joints"),
        ({"kind": "com", "dims": 2}, "dims"),
        ({"kind": "position", "frames": [7]}, "frames"),
    ]:
        error = _raises(lambda e=entry: check_candidates(talos, [e]), fragment, CandidateError)
        assert error
    assert issubclass(CandidateError, TaskSpecError)  # what callers caught before


def test_stack_values_are_checked_at_the_boundary(talos: Robot) -> None:
    for change, fragment in [
        ({"duration": True}, "'duration' must be a number"),
        ({"dt": 5e-303}, "'dt' must be a finite number >= 1e-06"),
        ({"duration": 36000}, f"more than the {MAX_DURATION:g} s"),
    ]:
        _raises(lambda c=change: scenario_from_dict(STACK | c), fragment, StackFileError)
    data0 = talos.compute_kinematics(talos.posture())
    far = {"kind": "position", "frames": ["right_hand"], "gain": 1, "target": [1e308, 0, 0]}
    _raises(lambda: build_task(talos, far, data0), "beyond", TaskSpecError)
    nested = {"kind": "com", "gain": 1, "offset": [[0.1, 0.0, 0.0]]}
    _raises(lambda: build_task(talos, nested, data0), "must have 3 values", TaskSpecError)
    columns = {"kind": "com", "gain": 1, "offset": [[0.1], [0.0], [0.0]]}
    _raises(lambda: build_task(talos, columns, data0), "flat list", TaskSpecError)


def test_the_duration_cap_can_be_lifted(tmp_path: Path) -> None:
    long = STACK | {"duration": 700.0, "dt": 0.01}
    assert scenario_from_dict(long, max_duration=1000.0).duration == 700.0
    path = tmp_path / "long.yaml"
    path.write_text(json.dumps(long))
    _raises(lambda: load_stack_file(path), "max_duration", StackFileError)
    assert load_stack_file(path, max_duration=1000.0).duration == 700.0
    _raises(
        lambda: load_stack_file(path, max_duration=1000.0, max_steps=1000), "steps", StackFileError
    )


# --- mutations of the valid files (a seeded fuzz) --------------------------------------------

_SPECIAL = [*"[]{}:,-&*!|>\"'#\n ?%@`0123456789.e", "\u00e9", "\x00", "\t", "~", "1e999"]


def _mutated(valid: str, rng: np.random.Generator) -> str:
    """``valid`` with 1 to 3 random edits: a character replaced, a slice deleted, a line
    repeated, or the end cut."""
    text = valid
    for _ in range(int(rng.integers(1, 4))):
        at = int(rng.integers(0, max(len(text), 1)))
        edit = int(rng.integers(0, 4))
        if edit == 0:
            text = text[:at] + str(rng.choice(_SPECIAL)) + text[at + 1 :]
        elif edit == 1:
            text = text[:at] + text[at + int(rng.integers(1, 12)) :]
        elif edit == 2:
            lines = text.splitlines(keepends=True) or [""]
            k = int(rng.integers(0, len(lines)))
            text = "".join([*lines[: k + 1], lines[k], *lines[k + 1 :]])
        else:
            text = text[:at]
    return text


@pytest.mark.parametrize(("name", "valid", "load", "error"), LOADERS)
def test_mutated_files_load_or_fail_in_one_line(
    name: str, valid: str, load, error: type[TaskrecError], talos: Robot, tmp_path: Path
) -> None:
    read = _loader(load, talos)
    rng = np.random.default_rng(sum(map(ord, name)))
    path = tmp_path / name
    refused = 0
    for _ in range(40):
        path.write_text(_mutated(valid, rng), encoding="utf-8")
        try:
            read(path)
        except error as exc:
            refused += 1
            assert "\n" not in str(exc) and str(path) in str(exc), str(exc)
    assert refused > 0
