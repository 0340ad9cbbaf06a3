"""One look of the streaming recognizer at its buffer: the candidate switches of its last
``detection`` seconds and the sample counts its decisions need (see
:mod:`taskrec.sequence.stream`)."""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field

from taskrec.recognition.pipeline import MIN_SAMPLES
from taskrec.sequence.segmenter import Segmenter
from taskrec.sequence.settings import StreamSettings
from taskrec.sequence.stream_buffer import SampleBuffer


@dataclass
class Scan:
    """One look at the buffer (indices are buffer indices unless said otherwise).

    Attributes:
        base: Stream index of the buffer's first sample.
        first: The current segment's first sample (0 when it is no longer in the buffer).
        last: The last sample.
        now: Its time [s].
        dt: Sample period [s] of the detection window.
        half: Half-width of the break statistic's long windows [samples].
        settle: Settling time after a switch [samples].
        gap: Shortest segment [samples].
        need: Data a segment or a candidate needs before its first report [samples].
        confirm: Data after a dropped candidate [s] beyond which it is not tested again.
        candidates: Candidate switches in time order.
        make_run: Batch segmentation's machinery over the whole buffer.
        detector: Batch segmentation's machinery over the detection window.
    """

    base: int
    first: int
    last: int
    now: float
    dt: float
    half: int
    settle: int
    gap: int
    need: int
    confirm: float
    candidates: list[int]
    make_run: Callable[[], Segmenter]
    detector: Segmenter = field(repr=False)
    _run: Segmenter | None = field(default=None, init=False, repr=False)

    @functools.cached_property
    def testable(self) -> int:
        """Data after a candidate its law-break test needs [samples]: the settling time and the
        first report's data, then rates read ``law_window`` ahead, with ``half`` kept off each
        end (computed when first read: most scans test no candidate)."""
        return self.settle + self.need + self.detector.law_window + self.half

    def run(self) -> Segmenter:
        """The machinery over the whole buffer, made once, when first needed."""
        if self._run is None:
            self._run = self.make_run()
        return self._run

    def test_end(self, index: int) -> int:
        """Where the test of candidate ``index`` ends: at the next candidate far enough to
        leave the test its data (:attr:`testable`), else at the last sample."""
        local = self.candidates[index]
        later = [c for c in self.candidates[index + 1 :] if c - local >= self.testable]
        return later[0] if later else self.last


def scan_buffer(
    buffer: SampleBuffer,
    open_: int,
    settings: StreamSettings,
    segmenter: Callable[[int], Segmenter],
) -> Scan:
    """Candidate switches over the last ``detection`` seconds of ``buffer``, and the sample
    counts the decisions about them need. ``open_``: stream index of the current segment's
    first sample; ``segmenter(since)``: batch segmentation's machinery over the buffer from its
    sample ``since`` on."""
    base = buffer.offset
    since = max(0, len(buffer) - round(settings.detection / buffer.step))
    detector = segmenter(since)
    dt, half, settle = detector.dt, detector.half, detector.settle
    peaks, _ = detector.statistic(tail=half)
    need = max(MIN_SAMPLES, round(settings.first_report / dt))
    return Scan(
        base=base,
        first=max(open_ - base, 0),
        last=len(buffer) - 1,
        now=buffer.t[-1],
        dt=dt,
        half=half,
        settle=settle,
        gap=max(MIN_SAMPLES, round(settings.segmentation.min_segment / dt)),
        need=need,
        confirm=max(settings.segmentation.min_segment, settings.confirm),
        candidates=[since + int(p) for p in peaks],
        make_run=lambda: segmenter(0),
        detector=detector,
    )
