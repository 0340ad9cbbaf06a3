"""The result of batch segmentation: segments, the fate of each candidate switch, JSON.

JSON layout (:meth:`SegmentationResult.to_json`, written by :func:`save_segmentation`)::

    {"robot": "talos",
     "segments": [{"start", "end", "tasks": [as in the recognition JSON], "contacts",
                   "remaining_motion", "complete", "verdict", "warnings"}, ...],
     "switches": [{"time", "statistic", "kept", "task", "p_value"}, ...],
     "info": {"samples", "dt", "candidates", "switches", "settings", ...},
     "contact_timeline": null or {"frames", "ground", "tolerance", "phases", "support",
                                  "steps"}}
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from taskrec.outputs import write_file
from taskrec.recognition.result import RecognitionResult
from taskrec.sequence.contact_phases import ContactTimeline


@dataclass
class Segment:
    """One segment of a motion and its recognized stack.

    Attributes:
        start: Start time [s] (the motion's own clock).
        end: End time [s]; the next segment starts there.
        result: The stack recognized on the segment (no tasks when it does not move).
        first: Index of the segment's first sample in the motion.
        last: Index of its last sample (shared with the next segment).
    """

    start: float
    end: float
    result: RecognitionResult
    first: int
    last: int

    def to_dict(self) -> dict[str, Any]:
        """The segment as in the segmentation JSON."""
        content = self.result.to_dict()
        return {
            "start": self.start,
            "end": self.end,
            "tasks": content["tasks"],
            "contacts": content["contacts"],
            "remaining_motion": content["remaining_motion"],
            "complete": content["complete"],
            "verdict": content.get("verdict"),
            "warnings": content["warnings"],
        }

    @property
    def task_names(self) -> list[str]:
        """Names of the segment's moving tasks."""
        return [t.name for t in self.result.moving]


@dataclass(frozen=True)
class SwitchDecision:
    """What became of one candidate switch.

    Attributes:
        time: Instant [s].
        statistic: Exceedance of the joint-velocity break statistic there (above 1: detected).
        kept: True when it separates two segments.
        task: The task whose law breaks most there ('' when none is significant).
        p_value: That task's Chow-test p-value.
    """

    time: float
    statistic: float
    kept: bool
    task: str
    p_value: float


@dataclass
class SegmentationResult:
    """A motion cut into segments, each with its stack.

    Attributes:
        robot: Name of the robot.
        segments: Contiguous segments in time order.
        switches: Every candidate switch and its fate.
        info: Run details.
        statistic: Exceedance of the joint-velocity break statistic at every sample (above 1:
            a candidate), shape ``(T,)`` (not in the JSON).
        contacts: The contact phases the segments were cut at and recognized with (None when
            the contacts were given, or held still throughout).
    """

    robot: str
    segments: list[Segment]
    switches: list[SwitchDecision]
    info: dict[str, Any] = field(default_factory=dict)
    statistic: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    contacts: ContactTimeline | None = None

    @property
    def switch_times(self) -> list[float]:
        """Instants [s] where one segment ends and the next starts."""
        return [s.start for s in self.segments[1:]]

    def to_dict(self) -> dict[str, Any]:
        """The JSON-ready dictionary: ``robot``, ``segments``, ``switches``, ``info``."""
        return {
            "robot": self.robot,
            "segments": [s.to_dict() for s in self.segments],
            "switches": [vars(s).copy() for s in self.switches],
            "info": dict(self.info),
            "contact_timeline": None if self.contacts is None else self.contacts.to_dict(),
        }

    def to_json(self, indent: int | None = 2) -> str:
        """The result as JSON text."""
        return json.dumps(self.to_dict(), indent=indent)


def save_segmentation(
    result: SegmentationResult, path: str | Path, overwrite: bool = False
) -> Path:
    """Write a segmentation as JSON, atomically; refuses to replace a file unless ``overwrite``."""
    return write_file(Path(path), result.to_json().encode("utf-8"), overwrite)
