"""Segmentation files read back, and a replay's input told apart by its content.

A segmentation file is the JSON :func:`taskrec.sequence.segments.save_segmentation` writes (and
``taskrec segment --json`` or ``taskrec recognize --follow --json``): ``robot``, ``segments``
(each ``start``, ``end``, ``tasks``, ``contacts``, ...) and ``info`` (``dt``, ``settings``). A
recognition result (``taskrec recognize --json``) has ``robot``, ``contacts`` and ``tasks``
instead. :func:`load_replay_source` reads either, by what the file holds, not by its name.

Both are read as :mod:`taskrec.text_files` says and checked in every field (each segment's
stack as a result is, :func:`taskrec.recognition.result.result_from_dict`; the sample period
at least :data:`MIN_PERIOD`, times within :data:`MAX_TIME`): a bad file is a one-line
:class:`~taskrec.errors.ResultError` naming the file and the field (``segments[1].end: ...``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from taskrec.errors import ResultError, SettingsError, TaskrecError
from taskrec.recognition.result import RecognitionResult, result_from_dict
from taskrec.recognition.settings import RecognitionSettings, settings_from_dict
from taskrec.sequence.segments import Segment, SegmentationResult
from taskrec.text_files import is_number, load_json

#: Smallest sample period a segmentation may record [s] (as stack files' smallest ``dt``).
MIN_PERIOD = 1e-6
#: Largest segment time accepted [s] (about 115 days): sample indices stay small integers.
MAX_TIME = 1e7


def load_replay_source(path: str | Path) -> RecognitionResult | SegmentationResult:
    """The recognition result or the segmentation the JSON file ``path`` holds; anything else
    is refused with one line naming the file (and the field, for a malformed one)."""
    path = Path(path)
    content = load_json(path, ResultError)
    try:
        if isinstance(content, dict) and "segments" in content:
            return segmentation_from_dict(content)
        if isinstance(content, dict) and {"contacts", "tasks"} <= set(content):
            return RecognitionResult.from_dict(content)
    except TaskrecError as exc:
        raise ResultError(f"{path}: {exc}") from None
    raise ResultError(
        f"{path}: neither a recognition result (robot, contacts, tasks: taskrec recognize "
        "--json) nor a segmentation (robot, segments: taskrec segment --json)"
    )


def load_segmentation(path: str | Path) -> SegmentationResult:
    """The segmentation the JSON file ``path`` holds (errors name the file and the field)."""
    path = Path(path)
    content = load_json(path, ResultError)
    try:
        return segmentation_from_dict(content)
    except TaskrecError as exc:
        raise ResultError(f"{path}: {exc}") from None


def segmentation_from_dict(content: Any) -> SegmentationResult:
    """Rebuild a segmentation from :meth:`SegmentationResult.to_dict` output. Each segment's
    sample indices are its times over ``info.dt`` from the first segment's start; its stack
    gets the recognition settings of ``info.settings`` (for the control period of its gains).
    The candidate switches and the break statistic are not read back.

    Raises:
        ResultError: One line naming the first bad field (``segments[1].end: ...``).
    """
    if not isinstance(content, dict) or not isinstance(content.get("robot"), str):
        raise ResultError("robot: missing (the robot's name)")
    segments = content.get("segments")
    if not isinstance(segments, list) or not segments:
        raise ResultError("segments: must be a non-empty list of segments")
    info: dict[str, Any] = content["info"] if isinstance(content.get("info"), dict) else {}
    dt = info.get("dt")
    if not is_number(dt) or not MIN_PERIOD <= dt <= MAX_TIME:
        raise ResultError(f"info.dt: missing or not a sample period of at least {MIN_PERIOD:g} s")
    settings = info.get("settings")
    recognition = settings.get("recognition") if isinstance(settings, dict) else None
    if recognition is not None:
        try:
            recognition = settings_from_dict(recognition, "info.settings.recognition")
        except SettingsError as exc:
            raise ResultError(str(exc)) from None
    origin = _time(segments[0], 0, "start")
    read = [
        _segment(item, i, content["robot"], recognition, origin, float(dt))
        for i, item in enumerate(segments)
    ]
    return SegmentationResult(content["robot"], read, [], dict(info))


def _segment(
    item: Any,
    index: int,
    robot: str,
    settings: RecognitionSettings | None,
    origin: float,
    dt: float,
) -> Segment:
    """Segment ``index`` of the file (numbered from 0 in the messages, as in the list), its
    stack given ``settings``."""
    where = f"segments[{index}]"
    if not isinstance(item, dict):
        raise ResultError(f"{where}: must be a mapping (start, end, tasks, contacts)")
    start, end = _time(item, index, "start"), _time(item, index, "end")
    if end <= start:
        raise ResultError(f"{where}.end: {end:g} s is not after its start {start:g} s")
    for key in ("tasks", "contacts"):
        if not isinstance(item.get(key), list):
            raise ResultError(f"{where}.{key}: missing or not a list")
    content = {
        "robot": robot,
        "contacts": item["contacts"],
        "tasks": item["tasks"],
        "unsupported": item.get("unsupported", []),
        "remaining_motion": item.get("remaining_motion") or [],
        "complete": item.get("complete", True),
        "verdict": item.get("verdict"),
        "warnings": item.get("warnings") or [],
    }
    result = result_from_dict(content, f"{where}.")
    result.settings = settings
    first, last = round((start - origin) / dt), round((end - origin) / dt)
    return Segment(start, end, result, first, last)


def _time(item: Any, index: int, key: str) -> float:
    """The time [s] ``item[key]`` of segment ``index``, checked to be a finite number of
    magnitude at most :data:`MAX_TIME`."""
    value = item.get(key) if isinstance(item, dict) else None
    if not is_number(value) or not abs(value) <= MAX_TIME:  # also refuses NaN
        raise ResultError(f"segments[{index}].{key}: missing or not a time in seconds")
    return float(value)
