"""Dropped candidate switches: found again near their place, retested as their data grow."""

from __future__ import annotations

from taskrec.sequence.stream_dropped import DroppedCandidates


def test_a_dropped_candidate_waits_for_more_data_then_is_skipped_for_good() -> None:
    dropped = DroppedCandidates()
    assert dropped.standing(500, 0.2, 3, confirm=0.75, retest=1.5) == "test"
    dropped.drop(500, 0.2)
    assert dropped.nearest(502, 3) == 0.2 and dropped.nearest(504, 3) is None
    assert dropped.standing(501, 0.29, 3, confirm=0.75, retest=1.5) == "wait"
    assert dropped.standing(501, 0.31, 3, confirm=0.75, retest=1.5) == "test"
    dropped.drop(501, 0.8)  # the nearest one counts
    assert dropped.standing(501, 2.0, 3, confirm=0.75, retest=1.5) == "skip"
    assert dropped.standing(498, 0.25, 3, confirm=0.75, retest=1.5) == "wait"


def test_kept_switches_and_trimmed_samples_forget_older_candidates() -> None:
    dropped = DroppedCandidates()
    for split in (100, 200, 300):
        dropped.drop(split, 0.3)
    dropped.keep_after(200)
    assert dropped.nearest(200, 0) is None and dropped.nearest(300, 0) == 0.3
    dropped.drop(250, 0.4)
    dropped.keep_from(300)
    assert dropped.nearest(250, 10) is None and dropped.nearest(300, 0) == 0.3
