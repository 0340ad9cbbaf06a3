"""Segmentation results: switch times, the JSON layout, and the file."""

from __future__ import annotations

import json

import numpy as np
import pytest

from taskrec.errors import TaskrecError
from taskrec.recognition.result import RecognitionResult
from taskrec.sequence.segments import (
    Segment,
    SegmentationResult,
    SwitchDecision,
    save_segmentation,
)


def _result() -> SegmentationResult:
    still = RecognitionResult("talos", ["left_foot"], [], [0.5], {"criterion": "still"})
    segments = [Segment(0.0, 1.2, still, 0, 240), Segment(1.2, 2.0, still, 240, 400)]
    decisions = [
        SwitchDecision(0.7, 3.0, False, "", 0.2),
        SwitchDecision(1.2, 40.0, True, "position:right_hand", 1e-9),
    ]
    info = {"samples": 401}
    return SegmentationResult("talos", segments, decisions, info, np.zeros(401))


def test_switch_times_are_the_starts_of_all_segments_but_the_first() -> None:
    assert _result().switch_times == [1.2]


def test_json_layout_and_file(tmp_path) -> None:
    content = json.loads(_result().to_json())
    assert set(content) == {"robot", "segments", "switches", "info", "contact_timeline"}
    first = content["segments"][0]
    assert set(first) == {
        "start",
        "end",
        "tasks",
        "contacts",
        "remaining_motion",
        "complete",
        "verdict",
        "warnings",
    }
    assert (first["start"], first["end"], first["contacts"]) == (0.0, 1.2, ["left_foot"])
    assert content["switches"][1] == {
        "time": 1.2,
        "statistic": 40.0,
        "kept": True,
        "task": "position:right_hand",
        "p_value": 1e-9,
    }
    assert "statistic" not in content["info"]
    path = save_segmentation(_result(), tmp_path / "s.json")
    assert json.loads(path.read_text()) == content
    with pytest.raises(TaskrecError, match="exists"):
        save_segmentation(_result(), path)
