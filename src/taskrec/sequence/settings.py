"""Settings of sequential recognition: batch segmentation and the streaming recognizer.

:class:`SegmentationSettings` are those of :func:`taskrec.sequence.segmentation.segment` (and of
the batch machinery the stream runs); :class:`StreamSettings` add how often and on how much data
:class:`taskrec.sequence.stream.Recognizer` decides.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from taskrec.recognition.settings import RecognitionSettings
from taskrec.sequence.law_break import LAW_PRECISION


@dataclass(frozen=True)
class SegmentationSettings:
    """Settings of :func:`taskrec.sequence.segmentation.segment`.

    Attributes:
        min_segment: Shortest segment [s]; candidate switches are at least this far apart.
        settle: Time after a switch left out of fits [s] (7 time constants of the default
            continuous switch, 0.02 s: what remains of the old law is 0.1 %; 0 for abrupt
            switches).
        window: Half-width of the break statistic's long windows [s] (the short ones are 4
            samples).
        false_alarm: Per-sample false-alarm probability of a candidate under noise alone.
        contrast: A candidate's statistic must exceed this multiple of the statistic's median.
        significance: p-value below which a task's law break keeps a switch.
        law_window: Longest averaging window of the law-break test [s] (the window is the
            velocity smoothing's, which the noise sets, up to this; at σ = 1e-3 rad a hand's
            rate over 0.05 s varies less than three times its noise, over 0.1 s it does not).
        precision: Relative precision of the control law in noise-free data.
        contact_frames: Frames whose contact phases cut the motion when no contacts are given
            (:mod:`taskrec.sequence.phase_contacts`); None: the feet. Hands that rest on the
            ground (crawling, getting up) are added here.
        recognition: Settings of each segment's recognition.
    """

    min_segment: float = 0.3
    settle: float = 0.15
    window: float = 0.06
    false_alarm: float = 1e-6
    contrast: float = 10.0
    significance: float = 1e-6
    law_window: float = 0.1
    precision: float = LAW_PRECISION
    contact_frames: tuple[str, ...] | None = None
    recognition: RecognitionSettings = field(default_factory=RecognitionSettings)


@dataclass(frozen=True)
class StreamSettings:
    """Settings of :class:`taskrec.sequence.stream.Recognizer`.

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
