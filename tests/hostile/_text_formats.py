"""Valid YAML/JSON files of every text format taskrec reads, and hostile variants of them.

A *case* is ``(id, make, fragment)``: ``make(path, valid)`` writes the hostile file at ``path``
(``valid`` is the format's valid text), and ``fragment`` is what the one-line error must say
besides the file's name (the field, or the problem), ``""`` when the file's name is enough.
"""

from __future__ import annotations

import contextlib
import copy
import json
import math
import os
import pickle
import signal
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from taskrec.recognition.result import RecognitionResult, RecognizedTask, ResultWarning, Verdict
from taskrec.recognition.settings import RecognitionSettings, settings_to_dict
from taskrec.text_files import MAX_TEXT_BYTES, MAX_YAML_BYTES


class Hang(BaseException):
    """Code that ran past its deadline (a BaseException: the command line does not turn it
    into an error line)."""


@contextlib.contextmanager
def deadline(seconds: int) -> Iterator[None]:
    """Abort the block with :class:`Hang` after ``seconds`` (SIGALRM interrupts a blocking
    ``open`` or ``read`` too)."""

    def alarm(signum: int, frame: object) -> None:
        raise Hang(f"still running after {seconds} s")

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


Make = Callable[[Path, str], None]
Case = tuple[str, Make, str]

#: The YAML alias bomb of the issue: 9 levels of 9 aliases each, 9^9 = 387 million strings.
ALIAS_BOMB = "\n".join(
    [
        'a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]',
        *(
            f"{name}: &{name} [{','.join([f'*{previous}'] * 9)}]"
            for previous, name in zip("abcdefgh", "bcdefghi", strict=True)
        ),
    ]
)
#: An integer of 5000 digits (Python refuses to read more than 4300).
HUGE_INTEGER = "1" * 5000


def _text(text: str) -> Make:
    def make(path: Path, valid: str) -> None:
        path.write_text(text, encoding="utf-8")

    return make


def _bytes(data: bytes) -> Make:
    def make(path: Path, valid: str) -> None:
        path.write_bytes(data)

    return make


def _edited(edit: Callable[[str], str]) -> Make:
    def make(path: Path, valid: str) -> None:
        path.write_text(edit(valid), encoding="utf-8")

    return make


def _truncated(path: Path, valid: str) -> None:
    """Cut inside the first flow list (never valid), else at half (a YAML mapping cut between
    two fields is a valid, shorter file)."""
    cut = valid.index("[") + 3 if "[" in valid else len(valid) // 2
    path.write_text(valid[:cut], encoding="utf-8")


def _not_utf8(path: Path, valid: str) -> None:
    data = valid.encode("utf-8")
    path.write_bytes(data[:12] + b"\xff\xfe\xe9" + data[12:])


def _fifo(path: Path, valid: str) -> None:
    os.mkfifo(path)


def _dev_zero(path: Path, valid: str) -> None:
    path.symlink_to("/dev/zero")


def _folder(path: Path, valid: str) -> None:
    path.mkdir()


def _missing(path: Path, valid: str) -> None:
    pass


def _too_big(limit: int) -> Make:
    def make(path: Path, valid: str) -> None:
        with path.open("wb") as handle:  # sparse: no disk used
            handle.write(valid.encode("utf-8"))
            handle.truncate(limit + 1)

    return make


def generic_cases(yaml_format: bool) -> list[Case]:
    """Hostile files of any format (``yaml_format``: read as YAML, else as JSON)."""
    limit = MAX_YAML_BYTES if yaml_format else MAX_TEXT_BYTES
    rng = np.random.default_rng(18)
    return [
        ("empty", _text(""), ""),
        ("blank", _text("  \n\t\n"), ""),
        ("truncated", _truncated, ""),
        ("random_bytes", _bytes(rng.bytes(4096)), ""),
        ("not_utf8", _not_utf8, "UTF-8"),
        ("nul_bytes", _bytes(b"\x00" * 64), ""),
        ("pickle", _bytes(pickle.dumps({"robot": "talos"}, protocol=4)), ""),
        ("alias_bomb", _text(ALIAS_BOMB), ""),
        ("deep_nesting", _text("[" * 2000 + "]" * 2000), "nested too deeply"),
        ("huge_integer", _text(HUGE_INTEGER), ""),
        ("python_tag", _text("!!python/object/apply:os.system ['touch HACKED']\n"), ""),
        ("scalar", _text('"just a string"\n'), ""),
        ("too_big", _too_big(limit), "MiB"),
        ("fifo", _fifo, "named pipe"),
        ("dev_zero_link", _dev_zero, "character device"),
        ("folder", _folder, "folder"),
        ("missing", _missing, "not found"),
    ]


def _yaml(content: Any) -> str:
    return yaml.safe_dump(content, default_flow_style=None, sort_keys=False, width=10**6)


def _json(content: Any) -> str:
    return json.dumps(content, indent=1)


def _changed(content: Any, path: tuple[Any, ...], value: Any) -> Any:
    """A copy of ``content`` with the item at ``path`` set to ``value`` (deleted for DELETE)."""
    out = copy.deepcopy(content)
    holder = out
    for key in path[:-1]:
        holder = holder[key]
    if value is DELETE:
        del holder[path[-1]]
    else:
        holder[path[-1]] = value
    return out


DELETE = object()


def field_cases(
    valid: Any, dump: Callable[[Any], str], changes: list[tuple[str, tuple[Any, ...], Any, str]]
) -> list[Case]:
    """One case per ``(id, path, value, fragment)``: ``valid`` with that item changed."""
    return [
        (name, _text(dump(_changed(valid, path, value))), fragment)
        for name, path, value, fragment in changes
    ]


# --- stack files (YAML) ----------------------------------------------------------------------

STACK: dict[str, Any] = {
    "robot": "talos",
    "dt": 0.01,
    "duration": 0.3,
    "contacts": ["left_foot", "right_foot"],
    "tasks": [
        {"kind": "position", "frames": ["right_hand"], "gain": 2.0, "offset": [0.05, 0.0, 0.0]}
    ],
}
STACK_TEXT = _yaml(STACK)
_T = ("tasks", 0)
_STACK_CHANGES: list[tuple[str, tuple[Any, ...], Any, str]] = [
    ("duration_bool", ("duration",), True, "'duration'"),
    ("duration_string", ("duration",), "long", "'duration'"),
    ("duration_list", ("duration",), [1.0], "'duration'"),
    ("duration_nan", ("duration",), math.nan, "'duration'"),
    ("duration_negative", ("duration",), -1.0, "'duration'"),
    ("duration_36000", ("duration",), 36000, "600 s"),
    ("duration_1e308", ("duration",), 1e308, "'duration'"),
    ("duration_missing", ("duration",), DELETE, "'duration'"),
    ("dt_5e-303", ("dt",), 5e-303, "'dt'"),
    ("dt_zero", ("dt",), 0.0, "'dt'"),
    ("dt_bool", ("dt",), True, "'dt'"),
    ("dt_mapping", ("dt",), {"a": 1}, "'dt'"),
    ("dt_inf", ("dt",), math.inf, "'dt'"),
    ("robot_list", ("robot",), ["talos"], "'robot'"),
    ("robot_huge", ("robot",), "x" * 100_000, "'robot'"),
    ("posture_list", ("posture",), [1, 2], "posture"),
    ("contacts_string", ("contacts",), "left_foot", "'contacts'"),
    ("contacts_nested", ("contacts",), [["left_foot"]], "'contacts'"),
    ("contacts_huge", ("contacts",), ["x" * 100_000], "'contacts'"),
    ("tasks_mapping", ("tasks",), {"kind": "com"}, "'tasks'"),
    ("tasks_empty", ("tasks",), [], "'tasks'"),
    ("task_list", (*_T,), [1, 2], "task entry"),
    ("unknown_key", ("speed",), 3, "speed"),
    ("kind_list", (*_T, "kind"), ["position"], "unknown kind"),
    ("kind_int", (*_T, "kind"), 3, "unknown kind"),
    ("frames_int", (*_T, "frames"), 3, "frames"),
    ("frames_nested", (*_T, "frames"), [["right_hand"]], "frame"),
    ("frames_huge", (*_T, "frames"), ["x" * 100_000], "frame"),
    ("name_list", (*_T, "name"), ["x"] * 10_000, "name"),
    ("gain_bool", (*_T, "gain"), True, "gain"),
    ("gain_string", (*_T, "gain"), "fast", "gain"),
    ("gain_list", (*_T, "gain"), [2.0], "gain"),
    ("gain_1e308", (*_T, "gain"), 1e308, "gain x dt"),
    ("gain_negative", (*_T, "gain"), -2.0, "gain"),
    ("gain_dt_above_1", (*_T, "gain"), 150.0, "gain x dt"),
    ("gain_nan", (*_T, "gain"), math.nan, "gain"),
    ("offset_nested", (*_T, "offset"), [[0.05, 0.0, 0.0]], "offset"),
    ("offset_1e308", (*_T, "offset"), [1e308, 0.0, 0.0], "offset"),
    ("offset_nan", (*_T, "offset"), [math.nan, 0.0, 0.0], "offset"),
    ("offset_strings", (*_T, "offset"), ["a", 0.0, 0.0], "offset"),
    ("offset_bools", (*_T, "offset"), [True, False, True], "offset"),
    ("offset_short", (*_T, "offset"), [0.05, 0.0], "offset"),
    ("offset_scalar", (*_T, "offset"), 0.05, "offset"),
    ("offset_huge_list", (*_T, "offset"), [0.0] * 10_000, "offset"),
    ("dims_bools", (*_T, "dims"), [True], "dims"),
    ("dims_int", (*_T, "dims"), 2, "dims"),
    ("noise_bool", ("noise",), {"joints": True}, "noise"),
    ("noise_seed_list", ("noise",), {"seed": [1]}, "seed"),
    ("noise_string", ("noise",), "loud", "noise"),
    ("event_at_bool", ("events",), [{"at": True, "remove": "position:right_hand"}], "'at'"),
    ("event_at_1e308", ("events",), [{"at": 1e308, "remove": "position:right_hand"}], "'at'"),
    (
        "event_target_1e308",
        ("events",),
        [{"at": 0.1, "set": "position:right_hand", "target": [1e308, 0.0, 0.0]}],
        "target",
    ),
    ("events_string", ("events",), "soon", "'events'"),
    ("transition_bool", ("transition",), True, "'transition'"),
    ("transition_negative", ("transition",), -1.0, "'transition'"),
    ("contact_gain_1e308", ("contact_gain",), 1e308, "gain x dt"),
    ("contact_gain_bool", ("contact_gain",), True, "'contact_gain'"),
]


def _target_instead(value: Any) -> dict[str, Any]:
    content = copy.deepcopy(STACK)
    del content["tasks"][0]["offset"]
    content["tasks"][0]["target"] = value
    return content


STACK_CASES: list[Case] = [
    *field_cases(STACK, _yaml, _STACK_CHANGES),
    ("steps", _text(_yaml(STACK | {"dt": 1e-6, "duration": 10.0})), "steps"),
    ("target_1e308", _text(_yaml(_target_instead([1e308, 0.0, 0.9]))), "target"),
    ("target_nested", _text(_yaml(_target_instead([[0.3], [0.2], [0.9]]))), "target"),
    ("duplicate_key", _edited(lambda v: v + "dt: 0.02\n"), "duplicate key 'dt'"),
    ("huge_integer_field", _edited(lambda v: v.replace("0.3", HUGE_INTEGER, 1)), "4300 digits"),
    ("anchor", _edited(lambda v: "base: &b 1\n" + v), "aliases"),
]

# --- candidate files (YAML list) -------------------------------------------------------------

CANDIDATES: list[dict[str, Any]] = [
    {"kind": "position", "frames": ["right_hand"]},
    {"kind": "com", "dims": [0, 1]},
    {"kind": "posture", "joints": ["head_1_joint", "head_2_joint"]},
]
CANDIDATES_TEXT = _yaml(CANDIDATES)
CANDIDATE_CASES: list[Case] = [
    *field_cases(
        CANDIDATES,
        _yaml,
        [
            ("kind_list", (0, "kind"), ["position"], "unknown kind"),
            ("kind_int", (0, "kind"), 3, "unknown kind"),
            ("kind_unknown", (0, "kind"), "teleport", "unknown kind 'teleport'"),
            ("frames_int", (0, "frames"), 3, "frames"),
            ("frames_ints", (0, "frames"), [1], "frames"),
            ("frames_nested", (0, "frames"), [["right_hand"]], "frames"),
            ("frames_huge", (0, "frames"), ["x" * 100_000], "frames"),
            ("frame_unknown", (0, "frames"), ["nose"], "nose"),
            ("joints_int", (2, "joints"), 7, "joints"),
            ("joints_nested", (2, "joints"), [["head_1_joint"]], "joints"),
            ("dims_int", (1, "dims"), 2, "dims"),
            ("dims_strings", (1, "dims"), ["x"], "dims"),
            ("dims_bools", (1, "dims"), [True], "dims"),
            ("dims_out_of_range", (1, "dims"), [9], "dims"),
            ("name_list", (0, "name"), ["a", "b"], "name"),
            ("gain_given", (0, "gain"), 2.0, "unexpected key"),
            ("entry_int", (0,), 5, "mapping"),
            ("twice", (1,), {"kind": "position", "frames": ["right_hand"]}, "listed twice"),
        ],
    ),
    ("mapping_not_list", _text(_yaml({"kind": "com"})), "non-empty list"),
    ("empty_list", _text("[]\n"), "non-empty list"),
    ("duplicate_key", _text("- {kind: com, kind: position}\n"), "duplicate key 'kind'"),
    ("huge_integer_field", _text(f"- {{kind: com, dims: [{HUGE_INTEGER}]}}\n"), "4300 digits"),
]

# --- settings files (YAML mapping) -----------------------------------------------------------

SETTINGS: dict[str, Any] = {"significance": 3.0, "floor": 0.002, "controller": {"damping": 0.1}}
SETTINGS_TEXT = _yaml(SETTINGS)
SETTINGS_CASES: list[Case] = [
    *field_cases(
        SETTINGS,
        _yaml,
        [
            ("floor_bool", ("floor",), True, "'floor'"),
            ("floor_list", ("floor",), [1], "'floor'"),
            ("floor_nan", ("floor",), math.nan, "'floor'"),
            ("floor_negative", ("floor",), -1.0, "'floor'"),
            ("significance_string", ("significance",), "high", "'significance'"),
            ("window_even", ("window",), 2, "'window'"),
            ("window_huge", ("window",), 10**9 + 1, "'window'"),
            ("window_float", ("window",), 5.0, "'window'"),
            ("controller_int", ("controller",), 5, "'controller'"),
            ("damping_string", ("controller", "damping"), "x", "'controller.damping'"),
            ("limits_int", ("controller", "joint_limits"), 1, "'controller.joint_limits'"),
            ("unknown_field", ("speed",), 3, "'speed'"),
            ("unknown_field_huge", ("x" * 100_000,), 3, "unknown field"),
        ],
    ),
    ("list_not_mapping", _text("[1, 2]\n"), "mapping"),
    ("duplicate_key", _edited(lambda v: v + "floor: 0.5\n"), "duplicate key 'floor'"),
    ("huge_integer_field", _text(f"significance: {HUGE_INTEGER}\n"), "4300 digits"),
]

# --- result files (JSON) ---------------------------------------------------------------------


def _task(**changes: Any) -> RecognizedTask:
    values: dict[str, Any] = {
        "name": "position:right_hand",
        "kind": "position",
        "frames": ["right_hand"],
        "joints": [],
        "dims": [0, 1, 2],
        "gain": 2.0,
        "target": [0.3, -0.2, 0.9],
        "point": None,
        "score": 0.01,
        "moving": True,
        "priority": 1,
        "rate": 2.0,
        "explained": 0.9,
        "selected": 1,
        "evidence": "model",
        "confidence": 0.99,
        "alternatives": ["pose:right_hand"],
    }
    return RecognizedTask(**(values | changes))


RESULT: dict[str, Any] = RecognitionResult(
    robot="talos",
    contacts=["left_foot", "right_foot"],
    tasks=[
        _task(),
        _task(
            name="gaze:head",
            kind="gaze",
            frames=["head"],
            dims=[],
            target=None,
            point=[2.0, 0.0, 1.0],
        ),
        _task(
            name="pose:left_hand",
            kind="pose",
            frames=["left_hand"],
            dims=[],
            target={"translation": [0.3, 0.2, 0.9], "rotation": np.eye(3).tolist()},
            priority=2,
        ),
    ],
    remaining_motion=[0.5, 0.1, 0.01, 0.001],
    stop={"criterion": "threshold", "value": 0.001, "threshold": 0.002},
    info={"samples": 31, "seconds": 0.5, "dt": 0.01},
    settings=RecognitionSettings(),
    verdict=Verdict("explained", 0.0005, 0.002, [[0.1, 0.2]], []),
    warnings=[ResultWarning("gain_out_of_range", "position:right_hand", "gain 2 is fine")],
    unsupported=[_task(name="position:head", frames=["head"], priority=3)],
).to_dict()
RESULT_TEXT = _json(RESULT)
_R = ("tasks", 0)
_RESULT_CHANGES: list[tuple[str, tuple[Any, ...], Any, str]] = [
    ("robot_int", ("robot",), 5, "robot"),
    ("contacts_string", ("contacts",), "left_foot", "contacts"),
    ("contacts_ints", ("contacts",), [1], "contacts[0]"),
    ("tasks_mapping", ("tasks",), {}, "tasks"),
    ("task_int", ("tasks", 0), 5, "tasks[0]"),
    ("name_int", (*_R, "name"), 5, "tasks[0].name"),
    ("kind_list", (*_R, "kind"), ["position"], "tasks[0].kind"),
    ("kind_unknown", (*_R, "kind"), "teleport", "tasks[0].kind"),
    ("frames_string", (*_R, "frames"), "right_hand", "tasks[0].frames"),
    ("frames_ints", (*_R, "frames"), [1], "tasks[0].frames[0]"),
    ("joints_int", (*_R, "joints"), 5, "tasks[0].joints"),
    ("dims_string", (*_R, "dims"), "xyz", "tasks[0].dims"),
    ("dims_bools", (*_R, "dims"), [True], "tasks[0].dims[0]"),
    ("dims_out_of_range", (*_R, "dims"), [9], "tasks[0].dims"),
    ("gain_string", (*_R, "gain"), "fast", "tasks[0].gain"),
    ("gain_nan", (*_R, "gain"), math.nan, "tasks[0].gain"),
    ("gain_missing", (*_R, "gain"), DELETE, "tasks[0].gain"),
    ("target_nested", (*_R, "target"), [[0.3, -0.2, 0.9]], "tasks[0].target"),
    ("target_1e308", (*_R, "target"), [1e308, 0.0, 0.0], "tasks[0].target"),
    ("target_string", (*_R, "target"), "there", "tasks[0].target"),
    ("target_short", (*_R, "target"), [0.3], "tasks[0].target"),
    ("pose_target_list", ("tasks", 2, "target"), [1, 2, 3], "tasks[2].target"),
    ("pose_rotation_flat", ("tasks", 2, "target", "rotation"), [1] * 9, "tasks[2].target"),
    ("gaze_point_short", ("tasks", 1, "point"), [1.0, 2.0], "tasks[1].point"),
    ("gaze_point_string", ("tasks", 1, "point"), "far", "tasks[1].point"),
    ("score_string", (*_R, "score"), "good", "tasks[0].score"),
    ("moving_string", (*_R, "moving"), "yes", "tasks[0].moving"),
    ("priority_float", (*_R, "priority"), 1.5, "tasks[0].priority"),
    ("priority_negative", (*_R, "priority"), -1, "tasks[0].priority"),
    ("explained_string", (*_R, "explained"), "most", "tasks[0].explained"),
    ("selected_bool", (*_R, "selected"), True, "tasks[0].selected"),
    ("estimate_int", (*_R, "estimate"), 5, "tasks[0].estimate"),
    ("evidence_list", (*_R, "evidence"), ["model"], "tasks[0].evidence"),
    ("confidence_string", (*_R, "confidence"), "sure", "tasks[0].confidence"),
    ("alternatives_string", (*_R, "alternatives"), "pose", "tasks[0].alternatives"),
    ("unknown_task_key", (*_R, "colour"), "red", "tasks[0]: unknown key 'colour'"),
    ("remaining_string", ("remaining_motion",), "little", "remaining_motion"),
    ("remaining_strings", ("remaining_motion",), ["a"], "remaining_motion[0]"),
    ("stop_list", ("stop",), [1], "stop"),
    ("stop_value_string", ("stop", "value"), "low", "stop.value"),
    ("stop_criterion_int", ("stop", "criterion"), 5, "stop.criterion"),
    ("complete_string", ("complete",), "yes", "complete"),
    ("info_list", ("info",), [1], "info"),
    ("info_seconds_string", ("info", "seconds"), "fast", "info.seconds"),
    ("info_samples_float", ("info", "samples"), 1.5, "info.samples"),
    ("settings_int", ("settings",), 5, "settings"),
    ("settings_floor_negative", ("settings", "floor"), -1.0, "'floor'"),
    ("verdict_string", ("verdict",), "good", "verdict"),
    ("verdict_state_unknown", ("verdict", "state"), "great", "verdict.state"),
    ("verdict_unexplained_string", ("verdict", "unexplained"), "x", "verdict.unexplained"),
    ("verdict_intervals_short", ("verdict", "intervals"), [[1.0]], "verdict.intervals[0]"),
    ("verdict_intervals_string", ("verdict", "intervals"), "x", "verdict.intervals"),
    ("verdict_unsupported_ints", ("verdict", "unsupported"), [1], "verdict.unsupported[0]"),
    ("warnings_mapping", ("warnings",), {}, "warnings"),
    ("warning_int", ("warnings", 0), 5, "warnings[0]"),
    ("warning_kind_int", ("warnings", 0, "kind"), 5, "warnings[0].kind"),
    ("warning_message_missing", ("warnings", 0, "message"), DELETE, "warnings[0].message"),
    ("unsupported_int", ("unsupported",), [5], "unsupported[0]"),
    ("unsupported_gain", ("unsupported", 0, "gain"), "x", "unsupported[0].gain"),
]
RESULT_CASES: list[Case] = [
    *field_cases(RESULT, _json, _RESULT_CHANGES),
    ("not_a_result", _text('{"robot": "talos", "samples": 3}'), "recognition result"),
    ("duplicate_key", _edited(lambda v: '{"robot": "romeo", ' + v[1:]), "duplicate key 'robot'"),
    (
        "huge_integer_field",
        _edited(lambda v: v.replace('"priority": 1', f'"priority": {HUGE_INTEGER}', 1)),
        "4300 digits",
    ),
    ("nan_token", _edited(lambda v: v.replace('"gain": 2.0', '"gain": NaN', 1)), "tasks[0].gain"),
    ("yaml_not_json", _text(_yaml(RESULT)), "invalid JSON"),
]

# --- segmentation files (JSON) ---------------------------------------------------------------


def _segment(start: float, end: float) -> dict[str, Any]:
    return {
        "start": start,
        "end": end,
        "tasks": [copy.deepcopy(RESULT["tasks"][0])],
        "contacts": ["left_foot", "right_foot"],
        "remaining_motion": [0.5, 0.001],
        "complete": True,
        "verdict": None,
        "warnings": [],
    }


SEGMENTATION: dict[str, Any] = {
    "robot": "talos",
    "segments": [_segment(0.0, 0.15), _segment(0.15, 0.3)],
    "switches": [],
    "info": {"dt": 0.01, "settings": {"recognition": settings_to_dict(RecognitionSettings())}},
}
SEGMENTATION_TEXT = _json(SEGMENTATION)
_S = ("segments", 1)
SEGMENTATION_CASES: list[Case] = [
    *field_cases(
        SEGMENTATION,
        _json,
        [
            ("segments_int", ("segments",), 5, "segments"),
            ("segment_list", (*_S,), [1], "segments[1]"),
            ("start_string", (*_S, "start"), "now", "segments[1].start"),
            ("start_1e300", (*_S, "start"), 1e300, "segments[1].start"),
            ("end_before_start", (*_S, "end"), 0.1, "segments[1].end"),
            ("tasks_missing", (*_S, "tasks"), DELETE, "segments[1].tasks"),
            ("task_gain_string", (*_S, "tasks", 0, "gain"), "x", "segments[1].tasks[0].gain"),
            ("task_target_1e308", (*_S, "tasks", 0, "target"), [1e308, 0, 0], "segments[1].tasks"),
            ("contacts_ints", (*_S, "contacts"), [1], "segments[1].contacts[0]"),
            ("verdict_string", (*_S, "verdict"), "x", "segments[1].verdict"),
            ("dt_tiny", ("info", "dt"), 5e-303, "info.dt"),
            ("dt_bool", ("info", "dt"), True, "info.dt"),
            ("settings_floor", ("info", "settings", "recognition", "floor"), -1, "'floor'"),
        ],
    ),
    (
        "duplicate_key",
        _edited(lambda v: '{"segments": [], ' + v[1:]),
        "duplicate key 'segments'",
    ),
]

# --- capture mapping files (YAML mapping) ----------------------------------------------------

MAPPING: dict[str, Any] = {
    "right_hand": ["RWRA", "RWRB"],
    "left_hand": "LWRA",
    "units": "mm",
    "up": "z",
    "max_gap": 0.1,
}
MAPPING_TEXT = _yaml(MAPPING)
MAPPING_CASES: list[Case] = [
    *field_cases(
        MAPPING,
        _yaml,
        [
            ("hand_int", ("right_hand",), 3, "'right_hand'"),
            ("hand_nested", ("right_hand",), [["RWRA"]], "'right_hand'"),
            ("hand_huge", ("right_hand",), [1] * 10_000, "'right_hand'"),
            ("units_list", ("units",), ["mm"], "'units'"),
            ("up_x", ("up",), "x", "'up'"),
            ("up_int", ("up",), 5, "'up'"),
            ("max_gap_bool", ("max_gap",), True, "'max_gap'"),
            ("max_gap_string", ("max_gap",), "long", "'max_gap'"),
            ("max_gap_1e308", ("max_gap",), 1e308, "'max_gap'"),
            ("unknown_field", ("wrist",), "LWRA", "unknown field 'wrist'"),
        ],
    ),
    ("list_not_mapping", _text("- RWRA\n"), "mapping"),
    ("duplicate_key", _edited(lambda v: v + "up: y\n"), "duplicate key 'up'"),
    ("huge_integer_field", _text(f"max_gap: {HUGE_INTEGER}\n"), "4300 digits"),
    ("huge_integer_max_gap", _text(f"max_gap: {'9' * 400}\n"), "'max_gap'"),
]
