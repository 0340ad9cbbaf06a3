"""What the streaming recognizer reports: changes of the recognized stack, and its segments.

Events, in the order they happen: ``started`` (a task enters the stack: pushed, re-targeted, or
seen once it moves enough), ``finished`` (a task leaves it: removed at a switch, or no longer
needed to explain the segment), ``refined`` (the same task with a gain or target that moved by
more than :data:`taskrec.sequence.instances.SAME_GAIN` / ``SAME_TARGET``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

from taskrec.recognition.result import RecognitionResult, RecognizedTask
from taskrec.sequence.instances import same_instance


@dataclass(frozen=True)
class StreamEvent:
    """A change of the recognized stack.

    Attributes:
        kind: ``started``, ``finished`` or ``refined``.
        time: Stream time when it was reported [s] (the last sample's time).
        segment_start: Start of the segment the stack belongs to [s].
        task: The task as now recognized (as it was last recognized for ``finished``).
    """

    kind: str
    time: float
    segment_start: float
    task: RecognizedTask

    def to_dict(self) -> dict[str, Any]:
        """The event as a JSON-ready dictionary: ``event`` (the kind), ``time`` and
        ``segment_start`` [s], and ``task`` as in the recognition JSON."""
        return {
            "event": self.kind,
            "time": self.time,
            "segment_start": self.segment_start,
            "task": asdict(self.task),
        }

    def line(self) -> str:
        """One human-readable line: time, event, task, and its estimate."""
        task = self.task
        if not task.moving:
            what = "hold"
        elif task.gain is None:
            what = "moving"
        else:
            what = f"gain {task.gain:.3g}/s"
        return f"{self.time:9.3f} s  {self.kind:<8} {task.name:<28} {what}"


@dataclass
class StreamSegment:
    """A finished (or, last, the current) segment of the stream and its stack.

    Attributes:
        start: Start time [s].
        end: End time [s] (the next segment's start; the last sample for the current one).
        result: Its stack as last recognized.
    """

    start: float
    end: float
    result: RecognitionResult


def stack_events(
    before: Sequence[RecognizedTask],
    after: Sequence[RecognizedTask],
    now: float,
    start: float,
    switched: bool,
) -> list[StreamEvent]:
    """The events that take the stack ``before`` to the stack ``after`` at stream time ``now``
    [s], for the segment starting at ``start`` [s]: first the tasks that left (``finished``),
    then, in ``after``'s order, those that entered (``started``) and those whose estimate
    changed (``refined``; ``started`` across a switch, ``switched``, where the task with a new
    estimate is a new instance). A task whose estimate did not change is silent."""
    old = {t.name: t for t in before}
    new = {t.name: t for t in after}
    events = [StreamEvent("finished", now, start, t) for n, t in old.items() if n not in new]
    for name, task in new.items():
        previous = old.get(name)
        if previous is None:
            events.append(StreamEvent("started", now, start, task))
        elif _differs(previous, task):
            events.append(StreamEvent("started" if switched else "refined", now, start, task))
    return events


def _differs(a: RecognizedTask, b: RecognizedTask) -> bool:
    """True when the same task's estimate changed beyond the same-instance tolerances."""
    if a.moving != b.moving:
        return True
    if not a.moving:
        return False
    if a.gain is None and b.gain is None:
        return False
    return not same_instance(a, b)


def segments_json(robot: str, segments: Sequence[StreamSegment]) -> dict[str, Any]:
    """Streamed segments in the segmentation JSON's layout (``robot``, ``segments``: ``start``,
    ``end``, ``tasks`` as in the recognition JSON, ``contacts``, ``complete``)."""
    out = []
    for seg in segments:
        content = seg.result.to_dict()
        out.append(
            {
                "start": seg.start,
                "end": seg.end,
                "tasks": content["tasks"],
                "contacts": content["contacts"],
                "complete": content["complete"],
            }
        )
    return {"robot": robot, "segments": out}
