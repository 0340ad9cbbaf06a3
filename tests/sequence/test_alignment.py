"""Segments against ground truth: the state each segment overlaps most."""

from __future__ import annotations

import pytest

from taskrec.errors import TaskrecError
from taskrec.recognition.result import RecognitionResult
from taskrec.sequence.alignment import align_states, time_accuracy
from taskrec.sequence.segments import Segment


def _segment(start: float, end: float) -> Segment:
    empty = RecognitionResult("talos", [], [], [1.0], {})
    return Segment(start, end, empty, 0, 0)


def test_segments_take_the_state_they_overlap_most() -> None:
    phases = [(0.0, 1.0, "a"), (1.0, 2.0, "b"), (2.0, 3.0, "c")]
    segments = [_segment(0.0, 1.04), _segment(1.04, 1.5), _segment(1.5, 2.7), _segment(2.7, 3.0)]
    states = align_states(segments, phases)
    assert states == ["a", "b", "c", "c"]
    right, total = time_accuracy(segments, states, phases)
    assert total == pytest.approx(3.0)
    assert right == pytest.approx(3.0 - 0.04 - 0.5)  # late switch to b, early switch to c
    with pytest.raises(TaskrecError, match="no ground-truth"):
        align_states(segments, [])
