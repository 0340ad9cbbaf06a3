"""Segments against ground truth: the true state of each recognized segment (by time overlap)
and the time during which labels are right, for training and scoring transition models.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from taskrec.errors import TaskrecError
from taskrec.sequence.segments import Segment


def align_states(
    segments: Sequence[Segment], phases: Sequence[tuple[float, float, str]]
) -> list[str]:
    """The ground-truth state of each segment: that of the phase it overlaps most in time.

    Args:
        segments: Recognized segments (``start``, ``end`` [s]).
        phases: True phases as ``(start, end, state)`` [s], contiguous, in time order.
    """
    if not phases:
        raise TaskrecError("no ground-truth phases to align segments with")
    out = []
    for seg in segments:
        overlaps = [max(0.0, min(seg.end, b) - max(seg.start, a)) for a, b, _ in phases]
        out.append(phases[int(np.argmax(overlaps))][2])
    return out


def time_accuracy(
    segments: Sequence[Segment],
    labels: Sequence[str],
    phases: Sequence[tuple[float, float, str]],
) -> tuple[float, float]:
    """Time [s] during which a segment's label equals the true phase's, and the total time
    the segments cover [s] (their ratio is the time-weighted accuracy)."""
    if len(labels) != len(segments):
        raise TaskrecError(f"{len(labels)} labels for {len(segments)} segments")
    right = 0.0
    for seg, label in zip(segments, labels, strict=True):
        for a, b, truth in phases:
            if truth == label:
                right += max(0.0, min(seg.end, b) - max(seg.start, a))
    total = sum(seg.end - seg.start for seg in segments)
    return right, total
