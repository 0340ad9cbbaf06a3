"""One look at the stream's buffer: where a candidate's test ends, and the machinery made once."""

from __future__ import annotations

from types import SimpleNamespace
from typing import cast

from taskrec.sequence.segmenter import Segmenter
from taskrec.sequence.stream_scan import Scan


def _scan(candidates: list[int], made: list[int]) -> Scan:
    def make_run() -> Segmenter:
        made.append(1)
        return cast(Segmenter, object())  # a stand-in: the scan only hands it over

    return Scan(
        base=100,
        first=0,
        last=500,
        now=3.0,
        dt=0.005,
        half=12,
        settle=30,
        gap=60,
        need=20,
        confirm=0.75,
        candidates=candidates,
        make_run=make_run,
        # ``testable``: settle + need + the law window + half = 80 samples
        detector=cast(Segmenter, SimpleNamespace(law_window=18)),
    )


def test_a_test_ends_at_the_next_candidate_far_enough_else_at_the_last_sample() -> None:
    scan = _scan([100, 150, 190, 400], [])
    assert scan.test_end(0) == 190  # 150 is closer than ``testable`` (80 samples)
    assert scan.test_end(1) == 400
    assert scan.test_end(3) == 500


def test_the_machinery_is_made_once_when_first_needed() -> None:
    made: list[int] = []
    scan = _scan([], made)
    assert made == []
    assert scan.run() is scan.run()
    assert made == [1]
