"""The contacts of each piece of a segmentation, from the motion's contact phases.

When the user names no contacts, segmentation detects the feet's contact phases
(:func:`taskrec.sequence.contact_phases.detect_contacts`) and, when they change during the
motion (a step) or a foot stands while it slips, it

- cuts the motion where the set of contacts changes (:meth:`PhaseContacts.cuts`): a contact that
  starts or ends changes the stack's top level, so it is a switch without a test;
- recognizes each piece with the contacts held over the whole piece, accepting their slip
  (:meth:`PhaseContacts.for_piece`): the slip is reported, not explained by a task.

A motion whose feet stand still throughout is left to recognition's own check of fixed
contacts (:mod:`taskrec.recognition.contacts`), as before.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from taskrec.kinematics import frame_positions
from taskrec.motion import Motion
from taskrec.recognition.contacts import POSITION_TOLERANCE
from taskrec.robot import Robot
from taskrec.sequence.contact_phases import ContactTimeline, ContactTolerance, detect_contacts


@dataclass(frozen=True)
class PhaseContacts:
    """The contact phases of a motion, as segmentation uses them.

    Attributes:
        timeline: The detected phases.
        positions: World positions of the timeline's frames [m], shape ``(T, F, 3)``.
    """

    timeline: ContactTimeline
    positions: np.ndarray

    def cuts(self, gap: int, samples: int) -> list[int]:
        """Samples where the set of contacts changes, at least ``gap`` samples from each other
        and from both ends of a motion of ``samples`` samples (a closer change joins the
        previous piece: a piece must be long enough to be recognized)."""
        kept: list[int] = []
        for k in self.timeline.changes():
            if k >= (kept[-1] if kept else 0) + gap and k <= samples - 1 - gap:
                kept.append(k)
        return kept

    def for_piece(self, first: int, last: int) -> tuple[list[str], float]:
        """The contacts held over samples ``first .. last`` and their slip [m]: the largest
        distance of one from where it was at ``first``, plus the drift a fixed contact may show
        (:data:`~taskrec.recognition.contacts.POSITION_TOLERANCE`). The last sample of a piece
        is the first of the next one, where a contact may already have changed: it is not
        asked to hold there."""
        held_until = last - 1 if first < last < len(self.positions) - 1 else last
        contacts = self.timeline.contacts_between(first, held_until)
        slip = 0.0
        for name in contacts:
            path = self.positions[first : last + 1, self.timeline.frames.index(name)]
            slip = max(slip, float(np.linalg.norm(path - path[0], axis=1).max()))
        return contacts, slip + POSITION_TOLERANCE if contacts else 0.0


def phase_contacts(
    robot: Robot,
    motion: Motion,
    frames: Sequence[str] | None = None,
    tolerance: ContactTolerance | None = None,
) -> PhaseContacts | None:
    """The contact phases of ``frames`` (default: the feet) along ``motion`` (module doc), or
    None when the robot has no free-flying base or no such frames, or when the set of contacts
    never changes and every frame in contact stays fixed (recognition's own check applies)."""
    if not robot.has_free_flyer:
        return None
    timeline = detect_contacts(robot, motion, frames, tolerance)
    if not timeline.frames:
        return None
    ids = [robot.frame_id(f) for f in timeline.frames]
    phases = PhaseContacts(timeline, frame_positions(robot, motion.q, ids))
    if timeline.changes():
        return phases
    _, slip = phases.for_piece(0, len(motion) - 1)
    return phases if slip > 2 * POSITION_TOLERANCE else None
