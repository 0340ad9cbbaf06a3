"""Stream events: their JSON form, their line, and the events between two stacks."""

from __future__ import annotations

import json
from dataclasses import replace

from taskrec.recognition.result import RecognitionResult, RecognizedTask
from taskrec.sequence.stream_events import (
    StreamEvent,
    StreamSegment,
    segments_json,
    stack_events,
)


def _task(name: str = "position:right_hand", gain: float | None = 2.0, **kw) -> RecognizedTask:
    values = dict(
        name=name,
        kind="position",
        frames=[name.split(":")[1]],
        joints=[],
        dims=[0, 1, 2],
        gain=gain,
        target=[0.3, -0.2, 1.0],
        point=None,
        score=0.01,
        moving=True,
        priority=1,
    )
    values.update(kw)
    return RecognizedTask(**values)


def test_an_event_is_json_with_the_task_as_in_the_recognition_json() -> None:
    task = _task()
    event = StreamEvent("started", 1.25, 1.0, task)
    content = json.loads(json.dumps(event.to_dict()))
    assert content["event"] == "started" and content["time"] == 1.25
    assert content["segment_start"] == 1.0
    result = RecognitionResult("talos", [], [task], [1.0, 0.0], {})
    assert content["task"] == result.to_dict()["tasks"][0]


def test_an_event_line_names_time_kind_task_and_estimate() -> None:
    line = StreamEvent("refined", 2.5, 2.0, _task(gain=3.0)).line()
    assert line.split() == ["2.500", "s", "refined", "position:right_hand", "gain", "3/s"]
    hold = StreamEvent("started", 0.5, 0.0, _task(gain=None, moving=False)).line()
    assert hold.endswith("hold")


def test_stack_events_report_only_what_changed() -> None:
    hand, head = _task(), _task("position:head")
    moved = replace(hand, target=[0.5, -0.2, 1.0])  # 0.2 m: another instance
    same = replace(hand, gain=2.05)  # within SAME_GAIN
    events = stack_events([hand, head], [same], 3.0, 2.0, switched=False)
    assert [(e.kind, e.task.name) for e in events] == [("finished", "position:head")]
    events = stack_events([hand], [moved, head], 3.0, 2.0, switched=False)
    assert [(e.kind, e.task.name) for e in events] == [
        ("refined", "position:right_hand"),
        ("started", "position:head"),
    ]
    across = stack_events([hand], [moved], 3.0, 2.0, switched=True)
    assert [e.kind for e in across] == ["started"]
    assert all(e.time == 3.0 and e.segment_start == 2.0 for e in events + across)


def test_segments_json_has_the_segmentation_layout() -> None:
    result = RecognitionResult("talos", ["left_foot"], [_task()], [1.0, 0.0], {})
    content = segments_json("talos", [StreamSegment(0.0, 1.2, result)])
    assert content["robot"] == "talos"
    (segment,) = content["segments"]
    assert (segment["start"], segment["end"], segment["contacts"]) == (0.0, 1.2, ["left_foot"])
    assert segment["tasks"] == result.to_dict()["tasks"] and segment["complete"] is True
