"""Online recognition: the stack of tasks kept up to date as samples arrive.

:class:`Recognizer` takes samples one at a time (:meth:`Recognizer.push`) and keeps the stack of
the current segment of the motion, reporting what changes as :class:`StreamEvent`s. It is the
batch segmentation of :mod:`taskrec.sequence.segmentation` run on a bounded buffer, deciding
as soon as the data allow:

* **Switches.** Every ``hop`` seconds the joint-velocity break statistic
  (:mod:`taskrec.sequence.switches`) is computed over the last ``detection`` seconds. A
  candidate switch whose long window is complete, at least ``min_segment`` after the current
  segment's start, is first looked at once ``settle + first_report`` seconds follow it: the
  stack recognized after it is reported at once if it differs from the current one (a
  *provisional* report, so that a new task is known within a few tenths of a second). It is then
  tested as batch segmentation tests it, as soon as the law-break test has its data (its rate
  windows and guards: about 0.1 s more): the stacks before and after must differ, and some
  recognized task's control law must break there (the Chow test of
  :mod:`taskrec.sequence.law_break`). Kept, it ends the current segment, whose final stack is
  recognized on exactly the samples batch segmentation uses (the segment without its settling
  time), and starts the next one. Dropped, its provisional report is taken back (events back to
  the stack before), and it is tested again each time the data after it grow by ``retest``,
  until ``confirm`` seconds of them follow it. As in batch segmentation, the test's right side
  ends at the next candidate when there is one.
* **Refinement.** Within a segment the stack is recognized again each time the segment's data
  grow by ``growth`` (from ``first_report`` seconds on), so each sample is recognized a bounded
  number of times on average, ``growth / (growth - 1)``. While a candidate switch waits for its
  test the stack is left alone (recognizing across a switch would mix two stacks).
* **Memory.** The buffer holds at most ``window`` seconds, and past segments keep only their
  recognized stacks. A segment longer than that keeps the stack recognized on its first
  ``window`` seconds: what follows has lost the transients that tell tasks apart. (Batch
  segmentation recognizes such a segment whole, so the two agree on segments up to ``window``.)

The events (:class:`~taskrec.sequence.stream_events.StreamEvent`) are described in
:mod:`taskrec.sequence.stream_events`, the kept samples in :mod:`taskrec.sequence.stream_buffer`,
and a CSV stream's samples are read by :func:`~taskrec.sequence.stream_input.csv_samples`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from taskrec.models.base import TemporalModel
from taskrec.recognition.candidates import check_candidates
from taskrec.recognition.pipeline import MIN_SAMPLES
from taskrec.recognition.result import RecognitionResult, RecognizedTask
from taskrec.robot import Robot
from taskrec.sequence.instances import same_stack
from taskrec.sequence.segmenter import Segmenter, SwitchTest
from taskrec.sequence.settings import StreamSettings
from taskrec.sequence.stream_buffer import SampleBuffer
from taskrec.sequence.stream_dropped import DroppedCandidates, Standing
from taskrec.sequence.stream_events import StreamEvent, StreamSegment, stack_events
from taskrec.sequence.stream_scan import Scan, scan_buffer

if TYPE_CHECKING:
    from taskrec.recognition.candidates import CandidateLike

__all__ = [
    "Recognizer",
]


class Recognizer:
    """Streaming recognition of a robot's motion (see the module doc).

    Args:
        robot: The robot whose configurations are pushed.
        candidates: Candidates (:class:`~taskrec.recognition.candidates.Candidate` or their
            mappings); the robot's default library when None.
        contacts: Frames held fixed; detected among the feet when None.
        model: Temporal model of a task's trajectory (exponential decay by default).
        settings: :class:`StreamSettings`.
    """

    def __init__(
        self,
        robot: Robot,
        candidates: Sequence[CandidateLike] | None = None,
        contacts: Sequence[str] | None = None,
        model: TemporalModel | None = None,
        settings: StreamSettings | None = None,
    ) -> None:
        self.robot = robot
        self.candidates = None if candidates is None else check_candidates(robot, candidates)
        self.contacts = None if contacts is None else [robot.frame_name(c) for c in contacts]
        self.model = model
        self.settings = settings or StreamSettings()
        self.segments: list[StreamSegment] = []
        self._buffer = SampleBuffer(robot, self.settings.window)
        self._open = 0  # stream index of the current segment's first sample
        self._open_time = 0.0
        self._stack: RecognitionResult | None = None
        self._recognized_span = 0.0  # data [s] of the current stack's recognition
        self._complete = False  # the current segment's stack was recognized on a full window
        self._dropped = DroppedCandidates()
        self._last_examined = -np.inf
        self._pending: int | None = None  # candidate whose provisional stack is reported
        self._before: RecognitionResult | None = None  # the stack before that report

    @property
    def stack(self) -> list[RecognizedTask]:
        """The current segment's recognized tasks (empty before the first report)."""
        return [] if self._stack is None else list(self._stack.tasks)

    @property
    def samples(self) -> int:
        """Number of samples pushed so far."""
        return self._buffer.samples

    @property
    def buffered(self) -> int:
        """Number of samples held in memory."""
        return len(self._buffer)

    def push(self, t: float, q: Sequence[float] | np.ndarray) -> list[StreamEvent]:
        """Add the configuration ``q`` (shape ``(nq,)``, model order) at time ``t`` [s]; returns
        the events this sample brings (most samples bring none)."""
        buffer = self._buffer
        t, q = buffer.check(t, q)
        if buffer.samples == 0:
            self._open_time = t
        buffer.append(t, q)
        if buffer.t[0] < t - self.settings.window:
            self._trim()
        if len(buffer) < 2 * MIN_SAMPLES or t - self._last_examined < self.settings.hop:
            return []
        self._last_examined = t
        return self._examine()

    def flush(self) -> list[StreamEvent]:
        """End of the stream: the current segment's final stack, and the events it brings.
        :attr:`segments` then holds every segment, the last one included."""
        buffer = self._buffer
        if len(buffer) < MIN_SAMPLES:
            return []
        old = self._before if self._pending is not None else self._stack
        events: list[StreamEvent] = []
        result = old
        if not self._complete:
            run = self._segmenter()
            result = run.recognize(max(self._open - buffer.offset, 0), len(buffer) - 1)
        elif self._pending is not None:
            events = self._revert(buffer.t[-1])
        if result is not None:
            final = self._final(result, old)
            events += self._report(final, buffer.t[-1])
            self.segments.append(StreamSegment(self._open_time, buffer.t[-1], final))
        self._pending = self._before = None
        return events

    # -- internals ---------------------------------------------------------------------------

    def _segmenter(self, since: int = 0) -> Segmenter:
        """Batch segmentation's machinery over the buffer from its sample ``since`` on."""
        motion, raw = self._buffer.motion(since)
        return Segmenter(
            self.robot,
            motion,
            self.contacts,
            self.candidates,
            self.model,
            self.settings.segmentation,
            raw=raw,
        )

    def _scan(self) -> Scan:
        """Candidate switches over the last ``detection`` seconds, and the sample counts the
        decisions about them need."""
        return scan_buffer(self._buffer, self._open, self.settings, self._segmenter)

    def _examine(self) -> list[StreamEvent]:
        """Look at the buffer after new samples: the candidate switches in time order (reported
        provisionally, tested, kept or dropped; the first one kept ends the current segment),
        else the current segment's stack recognized again when its data have grown enough."""
        scan = self._scan()
        taken_back: list[StreamEvent] = []
        live = False  # a dropped candidate that will be tested again
        for index, local in enumerate(scan.candidates):
            standing = self._standing(scan, local)
            if standing != "test":
                live = live or standing == "wait"  # later candidates are still looked at
                continue
            split = scan.base + local
            if scan.last - local < scan.settle + scan.need:
                return taken_back  # too early to say anything of the new segment
            if scan.last - local < scan.testable:
                run = scan.run()
                return taken_back + self._provisional_report(run, split, local, scan.last, scan.now)
            # Batch segmentation tests a candidate between its neighbours: so does the stream
            # when the next candidate leaves the test its data.
            end = scan.test_end(index)
            test = scan.run().judge_switch(scan.first, local, end)
            if not test.kept:
                self._dropped.drop(split, (scan.last - local) * scan.dt)
                taken_back += self._revert(scan.now)
                live = True
                continue
            return taken_back + self._switch(scan, local, end, test)
        events = taken_back + self._revert(scan.now)  # a candidate that is no longer one
        if live:
            return events  # the stack may not be recognized across a candidate still tested
        return events + self._refine(scan)

    def _standing(self, scan: Scan, local: int) -> Standing:
        """What to do with the candidate at buffer sample ``local``: ``skip`` it (too close to
        the segment's start, or dropped for good), ``wait`` (dropped for now: tested again once
        the data after it have grown by ``retest``), or ``test`` it."""
        split = scan.base + local
        if split < self._open + scan.gap:
            return "skip"
        after = (scan.last - local) * scan.dt
        retest = self.settings.retest
        return self._dropped.standing(split, after, scan.half, scan.confirm, retest)

    def _switch(self, scan: Scan, local: int, end: int, test: SwitchTest) -> list[StreamEvent]:
        """A kept switch at buffer sample ``local`` (tested up to sample ``end``): the current
        segment ends with its final stack, and the next one starts with the stack after it."""
        split = scan.base + local
        provisional = self._pending is not None
        old = self._before if provisional else self._stack
        events = [] if self._complete or provisional else self._report(test.current, scan.now)
        final = self._final(test.current, old)
        switch = float(self._buffer.t[local])
        self.segments.append(StreamSegment(self._open_time, switch, final))
        self._open, self._open_time, self._complete = split, switch, False
        self._before, self._pending = None, None
        self._dropped.keep_after(split)
        events += self._report(test.following, scan.now, switched=not provisional)
        self._recognized_span = (end - local - scan.settle) * scan.dt
        return events

    def _refine(self, scan: Scan) -> list[StreamEvent]:
        """The current segment's stack recognized again (from ``first_report`` seconds of
        data, then each time they grow by ``growth``, until a full window)."""
        settings = self.settings
        first, last, settle = scan.first, scan.last, scan.settle
        start = first + settle if self._open > 0 and first == self._open - scan.base else first
        span = (last - start) * scan.dt
        full = span >= settings.window - settle * scan.dt - settings.hop
        if self._complete or span < settings.first_report:
            return []
        if self._stack is not None and span < self._recognized_span * settings.growth and not full:
            return []
        self._recognized_span, self._complete = span, full
        return self._report(scan.run().recognize(first, last), scan.now)

    def _provisional_report(
        self, run: Segmenter, split: int, local: int, last: int, now: float
    ) -> list[StreamEvent]:
        """Before a candidate switch can be tested, the stack recognized after it, reported
        when it differs from the current one (once per candidate); :meth:`_revert` takes it
        back if the test drops the switch."""
        if self._pending is not None and abs(self._pending - split) <= run.half:
            return []
        following = run.recognize(local, last)
        if not following.tasks or (self._stack is not None and same_stack(self._stack, following)):
            return []
        self._pending, self._before = split, self._stack
        return self._report(following, now, switched=True, start=self._buffer.t[local])

    def _revert(self, now: float) -> list[StreamEvent]:
        """Take back a provisional stack whose switch was dropped (or vanished)."""
        if self._pending is None:
            return []
        before, self._pending, self._before = self._before, None, None
        if before is None:
            self._stack = None
            return []
        return self._report(before, now)

    def _final(self, result: RecognitionResult, old: RecognitionResult | None) -> RecognitionResult:
        """The stack a segment ends with, from its last recognition ``result`` and the stack
        ``old`` it had: recognized on its first ``window`` seconds when it is longer (its tail
        has lost the transients that tell tasks apart), and a still stretch keeps ``old``."""
        if old is not None and (self._complete or not result.tasks):
            return old
        return result

    def _report(
        self,
        result: RecognitionResult,
        now: float,
        switched: bool = False,
        start: float | None = None,
    ) -> list[StreamEvent]:
        """Events from the current stack to ``result``, which becomes the current stack; a
        still stretch (no tasks recognized) leaves the stack as it is. Across a switch, a task
        whose estimate changed is a new instance (``started``), one that did not is silent.
        ``start``: the segment the events belong to (the current one by default)."""
        if not result.tasks:
            return []
        start = self._open_time if start is None else start
        before = self._stack.tasks if self._stack else []
        events = stack_events(before, result.tasks, now, start, switched)
        self._stack = result
        return events

    def _trim(self) -> None:
        """Drop samples older than ``window`` seconds (see :meth:`SampleBuffer.trim`), and the
        dropped candidates among them."""
        self._buffer.trim(self._open)
        self._dropped.keep_from(self._buffer.offset)
