"""Online recognition: the stack of tasks kept up to date as samples arrive.

:class:`Recognizer` takes samples one at a time (:meth:`Recognizer.push`) and keeps the stack of
the current segment of the motion, reporting what changes as :class:`StreamEvent`s. It is the
batch segmentation of :mod:`taskrec.segmentation` run on a bounded buffer, deciding as soon as
the data allow:

* **Switches.** Every ``hop`` seconds the joint-velocity break statistic
  (:mod:`taskrec.switches`) is computed over the last ``detection`` seconds. A candidate switch
  whose long window is complete, at least ``min_segment`` after the current segment's start, is
  first looked at once ``settle + first_report`` seconds follow it: the stack recognized after
  it is reported at once if it differs from the current one (a *provisional* report, so that a
  new task is known within a few tenths of a second). It is then tested as batch segmentation
  tests it, as soon as the law-break test has its data (its rate windows and guards: about
  0.1 s more): the stacks before and after must differ, and some recognized task's control
  law must break there (the Chow test of :mod:`taskrec.law_break`). Kept, it ends the current
  segment, whose final stack is recognized on exactly the samples batch segmentation uses (the
  segment without its settling time), and starts the next one. Dropped, its provisional report
  is taken back (events back to the stack before), and it is tested again each time the data
  after it grow by ``retest``, until ``confirm`` seconds of them follow it. As in batch
  segmentation, the test's right side ends at the next candidate when there is one.
* **Refinement.** Within a segment the stack is recognized again each time the segment's data
  grow by ``growth`` (from ``first_report`` seconds on), so each sample is recognized a bounded
  number of times on average, ``growth / (growth - 1)``. While a candidate switch waits for its
  test the stack is left alone (recognizing across a switch would mix two stacks).
* **Memory.** The buffer holds at most ``window`` seconds, and past segments keep only their
  recognized stacks. A segment longer than that keeps the stack recognized on its first
  ``window`` seconds: what follows has lost the transients that tell tasks apart. (Batch
  segmentation recognizes such a segment whole, so the two agree on segments up to ``window``.)

Events, in the order they happen: ``started`` (a task enters the stack: pushed, re-targeted, or
seen once it moves enough), ``finished`` (a task leaves it: removed at a switch, or no longer
needed to explain the segment), ``refined`` (the same task with a gain or target that moved by
more than :data:`taskrec.segmentation.SAME_GAIN` / ``SAME_TARGET``).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin

from taskrec.errors import MotionError
from taskrec.models.base import TemporalModel
from taskrec.motion import Motion
from taskrec.recognition.candidates import check_candidates
from taskrec.recognition.pipeline import MIN_SAMPLES
from taskrec.recognition.result import RecognitionResult, RecognizedTask
from taskrec.robot import Robot
from taskrec.sequence.segmentation import (
    SegmentationSettings,
    Segmenter,
    same_instance,
    same_stack,
    union_tasks,
)


@dataclass(frozen=True)
class StreamSettings:
    """Settings of :class:`Recognizer`.

    Attributes:
        window: Longest stretch of samples kept [s].
        hop: The stream is examined every ``hop`` seconds of samples [s].
        detection: Switches are detected over the last ``detection`` seconds [s] (the break
            statistic's threshold is set from that stretch).
        first_report: Data a segment needs (after its settling time) before its first stack,
            and a candidate switch before its first test [s].
        growth: A segment's stack is recognized again each time its data grow by this factor.
        retest: A dropped candidate is tested again each time the data after it grow by this
            factor,
        confirm: until this much data follows it [s] (at least ``min_segment``).
        segmentation: The batch segmentation's settings (switch detection, settling time,
            law-break test, each segment's recognition).
    """

    window: float = 5.0
    hop: float = 0.025
    detection: float = 1.0
    first_report: float = 0.1
    growth: float = 2.0
    retest: float = 1.5
    confirm: float = 0.75
    segmentation: SegmentationSettings = field(default_factory=SegmentationSettings)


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
        """The event as a JSON-ready dictionary (the task as in the recognition JSON)."""
        return {
            "event": self.kind,
            "time": self.time,
            "segment_start": self.segment_start,
            "task": self.task.to_dict(),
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


class Recognizer:
    """Streaming recognition of a robot's motion (see the module doc).

    Args:
        robot: The robot whose configurations are pushed.
        candidates: Candidate entries; the robot's default library when None.
        contacts: Frames held fixed; detected among the feet when None.
        model: Temporal model of a task's trajectory (exponential decay by default).
        settings: :class:`StreamSettings`.
    """

    def __init__(
        self,
        robot: Robot,
        candidates: Sequence[dict[str, Any]] | None = None,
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
        self._t: list[float] = []
        self._q: list[np.ndarray] = []
        self._raw: list[np.ndarray] = []
        self._offset = 0  # global index of the buffer's first sample
        self._open = 0  # global index of the current segment's first sample
        self._open_time = 0.0
        self._stack: RecognitionResult | None = None
        self._recognized_span = 0.0  # data [s] of the current stack's recognition
        self._complete = False  # the current segment's stack was recognized on a full window
        self._rejected: dict[int, float] = {}  # dropped candidate -> data after it when tested
        self._last_examined = -np.inf
        self._dt: float | None = None
        self._pending: int | None = None  # candidate whose provisional stack is reported
        self._before: RecognitionResult | None = None  # the stack before that report

    @property
    def stack(self) -> list[RecognizedTask]:
        """The current segment's recognized tasks (empty before the first report)."""
        return [] if self._stack is None else list(self._stack.tasks)

    @property
    def samples(self) -> int:
        """Number of samples pushed so far."""
        return self._offset + len(self._t)

    @property
    def buffered(self) -> int:
        """Number of samples held in memory."""
        return len(self._t)

    def push(self, t: float, q: Sequence[float] | np.ndarray) -> list[StreamEvent]:
        """Add the configuration ``q`` (shape ``(nq,)``, model order) at time ``t`` [s]; returns
        the events this sample brings (most samples bring none)."""
        t, q = self._checked(t, q)
        if self._t:
            step = t - self._t[-1]
            self._dt = step if self._dt is None else self._dt
            self._raw[-1] = pin.difference(self.robot.model, self._q[-1], q) / step
        if not self._t and self._offset == 0:
            self._open_time = t
        self._t.append(t)
        self._q.append(q)
        self._raw.append(self._raw[-1] if self._raw else np.zeros(self.robot.nv))
        if self._t[0] < t - self.settings.window:
            self._trim()
        if len(self._t) < 2 * MIN_SAMPLES or t - self._last_examined < self.settings.hop:
            return []
        self._last_examined = t
        return self._examine()

    def flush(self) -> list[StreamEvent]:
        """End of the stream: the current segment's final stack, and the events it brings.
        :attr:`segments` then holds every segment, the last one included."""
        if len(self._t) < MIN_SAMPLES:
            return []
        old = self._before if self._pending is not None else self._stack
        events: list[StreamEvent] = []
        result = old
        if not self._complete:
            run = self._segmenter()
            result = run.recognize(max(self._open - self._offset, 0), len(self._t) - 1)
        elif self._pending is not None:
            events = self._revert(self._t[-1])
        if result is not None:
            final = self._final(result, old)
            events += self._report(final, self._t[-1])
            self.segments.append(StreamSegment(self._open_time, self._t[-1], final))
        self._pending = self._before = None
        return events

    # -- internals ---------------------------------------------------------------------------

    def _checked(self, t: float, q: Sequence[float] | np.ndarray) -> tuple[float, np.ndarray]:
        robot = self.robot
        try:
            t = float(t)
            q = np.asarray(q, dtype=float)
        except (TypeError, ValueError):
            raise MotionError(f"sample {self.samples}: t and q must be numbers") from None
        if q.shape != (robot.nq,):
            raise MotionError(
                f"sample {self.samples}: q has shape {q.shape}, robot '{robot.name}' needs "
                f"({robot.nq},)"
            )
        if not np.isfinite(t) or not np.all(np.isfinite(q)):
            raise MotionError(f"sample {self.samples}: t or q is not finite (NaN or inf)")
        if self._t and t <= self._t[-1]:
            raise MotionError(
                f"sample {self.samples}: time {t:g} s does not increase (last {self._t[-1]:g} s)"
            )
        if not pin.isNormalized(robot.model, q, 1e-6):
            raise MotionError(f"sample {self.samples}: quaternion not of unit norm (t = {t:g} s)")
        return t, q

    def _segmenter(self, since: int = 0) -> Segmenter:
        """Batch segmentation's machinery over the buffer from its sample ``since`` on."""
        motion = Motion(
            np.array(self._t[since:]),
            np.array(self._q[since:]),
            self.robot.name,
            list(self.robot.joint_names),
        )
        raw = np.array(self._raw[since:])
        raw[-1] = raw[-2]
        return Segmenter(
            self.robot,
            motion,
            self.contacts,
            self.candidates,
            self.model,
            self.settings.segmentation,
            raw=raw,
        )

    def _examine(self) -> list[StreamEvent]:
        settings = self.settings
        base, last, now = self._offset, len(self._t) - 1, self._t[-1]
        first = max(self._open - base, 0)
        since = max(0, len(self._t) - round(settings.detection / self._dt))
        detector = self._segmenter(since)
        dt, half, settle = detector.dt, detector.half, detector.settle
        peaks, _ = detector.statistic(tail=half)
        gap = max(MIN_SAMPLES, round(settings.segmentation.min_segment / dt))
        need = max(MIN_SAMPLES, round(settings.first_report / dt))
        # The law-break test reads rates ``law_window`` ahead and keeps ``half`` off each end.
        testable = settle + need + detector.law_window + half
        confirm = max(settings.segmentation.min_segment, settings.confirm)
        run: Segmenter | None = None
        live = False  # a dropped candidate that will be tested again
        taken_back: list[StreamEvent] = []
        candidates = [since + int(p) for p in peaks]
        for index, local in enumerate(candidates):
            split = base + local
            if split < self._open + gap:
                continue
            after = (last - local) * dt
            tested = self._rejection(split, half)
            if tested is not None and tested >= confirm:
                continue  # dropped for good
            if tested is not None and after < tested * settings.retest:
                live = True  # dropped for now: later candidates are still looked at
                continue
            if last - local < settle + need:
                return taken_back  # too early to say anything of the new segment
            run = run or self._segmenter()
            if last - local < testable:
                return taken_back + self._provisional_report(run, split, local, last, now)
            # Batch segmentation tests a candidate between its neighbours: so does the stream
            # when the next candidate leaves the test its data.
            later = [c for c in candidates[index + 1 :] if c - local >= testable]
            end = later[0] if later else last
            kept, current, following = self._test(run, first, local, end)
            if not kept:
                self._rejected[split] = after
                taken_back += self._revert(now)
                live = True
                continue
            provisional = self._pending is not None
            old = self._before if provisional else self._stack
            events = taken_back
            events += [] if self._complete or provisional else self._report(current, now)
            final = self._final(current, old)
            switch = float(self._t[local])
            self.segments.append(StreamSegment(self._open_time, switch, final))
            self._open, self._open_time, self._complete = split, switch, False
            self._before, self._pending = None, None
            self._rejected = {k: v for k, v in self._rejected.items() if k > split}
            events += self._report(following, now, switched=not provisional)
            self._recognized_span = (end - local - settle) * dt
            return events
        events = taken_back + self._revert(now)  # a candidate that is no longer one
        if live:
            return events  # the stack may not be recognized across a candidate still tested
        start = first + settle if self._open > 0 and first == self._open - base else first
        span = (last - start) * dt
        full = span >= settings.window - settle * dt - settings.hop
        if self._complete or span < settings.first_report:
            return events
        if self._stack is not None and span < self._recognized_span * settings.growth and not full:
            return events
        self._recognized_span, self._complete = span, full
        run = run or self._segmenter()
        return events + self._report(run.recognize(first, last), now)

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
        return self._report(following, now, switched=True, start=self._t[local])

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

    def _rejection(self, split: int, tolerance: int) -> float | None:
        """Data after the dropped candidate nearest ``split`` (within ``tolerance`` samples: a
        candidate's place may move by a sample as data arrive) when it was tested."""
        near = [k for k in self._rejected if abs(k - split) <= tolerance]
        return None if not near else self._rejected[min(near, key=lambda k: abs(k - split))]

    def _test(
        self, run: Segmenter, first: int, split: int, last: int
    ) -> tuple[bool, RecognitionResult, RecognitionResult]:
        """Batch segmentation's test of a candidate switch between ``first`` and ``last``."""
        current, following = run.recognize(first, split), run.recognize(split, last)
        tasks = union_tasks(current.tasks, following.tasks)
        _, p_value = run.law_break(tasks, first, split, last)
        significance = self.settings.segmentation.significance
        kept = p_value < significance and not same_stack(current, following)
        return kept, current, following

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
        before = {t.name: t for t in (self._stack.tasks if self._stack else [])}
        after = {t.name: t for t in result.tasks}
        events = [
            StreamEvent("finished", now, start, t) for n, t in before.items() if n not in after
        ]
        for name, task in after.items():
            old = before.get(name)
            if old is None:
                events.append(StreamEvent("started", now, start, task))
            elif _differs(old, task):
                events.append(StreamEvent("started" if switched else "refined", now, start, task))
        self._stack = result
        return events

    def _trim(self) -> None:
        """Drop samples older than ``window`` seconds, keeping one before the current segment's
        start while that is in the window (so its settling time is known to follow a switch)."""
        horizon = self._t[-1] - self.settings.window
        drop = int(np.searchsorted(self._t, horizon))
        drop = min(drop, len(self._t) - 2 * MIN_SAMPLES)
        first = self._open - self._offset
        if first >= 1 and self._t[first] >= horizon:
            drop = min(drop, first - 1)
        if drop <= 0:
            return
        del self._t[:drop], self._q[:drop], self._raw[:drop]
        self._offset += drop
        self._rejected = {k: v for k, v in self._rejected.items() if k >= self._offset}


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


def csv_samples(
    lines: Iterable[str], robot: Robot | None, load: Callable[[str], Robot]
) -> tuple[Robot, Iterator[tuple[float, np.ndarray]]]:
    """The robot and the samples ``(t, q)`` (``q`` in model order) of CSV lines as a motion CSV
    file has them (:func:`taskrec.motion.save_motion`): ``#`` comment lines (``# robot: NAME``
    names the robot when ``robot`` is None; ``load`` loads it), a header ``t,<configuration
    names>`` (optional when ``robot`` is given: the columns are then ``t`` and ``q`` in model
    order), then one sample per line. Errors name the line."""
    it = iter(lines)
    number = 0
    name: str | None = None
    first_data: str | None = None
    for raw in it:
        number += 1
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            key, _, value = line.lstrip("#").partition(":")
            if key.strip().lower() == "robot" and value.strip():
                name = value.strip()
            continue
        first_data = line
        break
    if robot is None:
        if name is None:
            raise MotionError("the stream names no robot: give --robot or a '# robot: NAME' line")
        robot = load(name)
    elif name is not None and name != robot.name:
        raise MotionError(f"the stream is for robot '{name}', not '{robot.name}'")
    names = robot.configuration_names()
    order: list[int] | None = None
    if first_data is not None and first_data.split(",")[0].strip() == "t":
        header = [c.strip() for c in first_data.split(",")[1:]]
        missing = [n for n in names if n not in header]
        extra = [c for c in header if c not in set(names)]
        if missing or extra or len(set(header)) != len(header):
            problem = f"missing {missing[:3]}" if missing else f"unexpected {extra[:3]}"
            raise MotionError(
                f"line {number}: header does not match robot '{robot.name}': {problem}"
            )
        order = [header.index(n) for n in names]
        first_data = None
    width = robot.nq + 1

    def parse(line: str, at: int) -> tuple[float, np.ndarray]:
        cells = line.split(",")
        if len(cells) != width:
            raise MotionError(f"line {at}: {len(cells)} values, expected {width} (t and q)")
        try:
            values = np.array([float(c) for c in cells])
        except ValueError:
            raise MotionError(f"line {at}: a value is not a number") from None
        q = values[1:] if order is None else values[1:][order]
        return float(values[0]), q

    def samples() -> Iterator[tuple[float, np.ndarray]]:
        at = number
        if first_data is not None:
            yield parse(first_data, at)
        for raw in it:
            at += 1
            line = raw.strip()
            if line and not line.startswith("#"):
                yield parse(line, at)

    return robot, samples()
