"""Segmentation files read back, and a replay's input told apart by its content.

A segmentation file is the JSON :func:`taskrec.sequence.segments.save_segmentation` writes (and
``taskrec segment --json`` or ``taskrec recognize --follow --json``): ``robot``, ``segments``
(each ``start``, ``end``, ``tasks``, ``contacts``, ...) and ``info`` (``dt``, ``settings``). A
recognition result (``taskrec recognize --json``) has ``robot``, ``contacts`` and ``tasks``
instead. :func:`load_replay_source` reads either, by what the file holds, not by its name.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from taskrec.errors import TaskrecError
from taskrec.recognition.result import RecognitionResult
from taskrec.sequence.segments import Segment, SegmentationResult

_NOT_A_RESULT = "not a recognition result: "


def load_replay_source(path: str | Path) -> RecognitionResult | SegmentationResult:
    """The recognition result or the segmentation the JSON file ``path`` holds; anything else
    is refused with one line naming the file (and the field, for a malformed one)."""
    path = Path(path)
    content = _read_json(path)
    try:
        if isinstance(content, dict) and "segments" in content:
            return segmentation_from_dict(content)
        if isinstance(content, dict) and {"contacts", "tasks"} <= set(content):
            return RecognitionResult.from_dict(content)
    except TaskrecError as exc:
        raise TaskrecError(f"{path}: {exc}") from None
    raise TaskrecError(
        f"{path}: neither a recognition result (robot, contacts, tasks: taskrec recognize "
        "--json) nor a segmentation (robot, segments: taskrec segment --json)"
    )


def load_segmentation(path: str | Path) -> SegmentationResult:
    """The segmentation the JSON file ``path`` holds (errors name the file and the field)."""
    path = Path(path)
    content = _read_json(path)
    try:
        return segmentation_from_dict(content)
    except TaskrecError as exc:
        raise TaskrecError(f"{path}: {exc}") from None


def _read_json(path: Path) -> Any:
    """The JSON content of ``path``, refusing a missing, empty or malformed file."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise TaskrecError(f"cannot read {path}: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise TaskrecError(f"{path}: not a text file (JSON expected)") from None
    if not text.strip():
        raise TaskrecError(f"{path}: the file is empty")
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise TaskrecError(f"{path}: not valid JSON ({exc.msg} at line {exc.lineno})") from None


def segmentation_from_dict(content: Any) -> SegmentationResult:
    """Rebuild a segmentation from :meth:`SegmentationResult.to_dict` output. Each segment's
    sample indices are its times over ``info.dt`` from the first segment's start; its stack
    gets the recognition settings of ``info.settings`` (for the control period of its gains).
    The candidate switches and the break statistic are not read back."""
    if not isinstance(content, dict) or not isinstance(content.get("robot"), str):
        raise TaskrecError("robot: missing (the robot's name)")
    segments = content.get("segments")
    if not isinstance(segments, list) or not segments:
        raise TaskrecError("segments: must be a non-empty list of segments")
    info: dict[str, Any] = content["info"] if isinstance(content.get("info"), dict) else {}
    dt = info.get("dt")
    if isinstance(dt, bool) or not isinstance(dt, int | float) or not dt > 0:
        raise TaskrecError("info.dt: missing or not a positive sample period [s]")
    settings = info.get("settings")
    recognition = settings.get("recognition") if isinstance(settings, dict) else None
    origin = _time(segments[0], 0, "start")
    read = [
        _segment(item, i, content["robot"], recognition, origin, float(dt))
        for i, item in enumerate(segments)
    ]
    return SegmentationResult(content["robot"], read, [], dict(info))


def _segment(item: Any, index: int, robot: str, settings: Any, origin: float, dt: float) -> Segment:
    """Segment ``index`` of the file (numbered from 0 in the messages, as in the list)."""
    where = f"segments[{index}]"
    if not isinstance(item, dict):
        raise TaskrecError(f"{where}: must be a mapping (start, end, tasks, contacts)")
    start, end = _time(item, index, "start"), _time(item, index, "end")
    if end <= start:
        raise TaskrecError(f"{where}.end: {end:g} s is not after its start {start:g} s")
    for key in ("tasks", "contacts"):
        if not isinstance(item.get(key), list):
            raise TaskrecError(f"{where}.{key}: missing or not a list")
    content = {
        "robot": robot,
        "contacts": item["contacts"],
        "tasks": item["tasks"],
        "unsupported": item.get("unsupported", []),
        "remaining_motion": item.get("remaining_motion") or [],
        "complete": item.get("complete", True),
        "verdict": item.get("verdict"),
        "warnings": item.get("warnings") or [],
        "settings": settings,
    }
    try:
        result = RecognitionResult.from_dict(content)
    except TaskrecError as exc:
        raise TaskrecError(f"{where}: {str(exc).removeprefix(_NOT_A_RESULT)}") from None
    first, last = round((start - origin) / dt), round((end - origin) / dt)
    return Segment(start, end, result, first, last)


def _time(item: Any, index: int, key: str) -> float:
    """The time [s] ``item[key]`` of segment ``index``, checked to be a finite number."""
    value = item.get(key) if isinstance(item, dict) else None
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise TaskrecError(f"segments[{index}].{key}: missing or not a time in seconds")
    return float(value)
