"""One segmentation run's machinery: candidate switches, and the test that keeps one."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import taskrec
from taskrec.control.stackfile import load_stack_file
from taskrec.sequence.segmenter import Segmenter
from taskrec.sequence.settings import SegmentationSettings

STACKS = Path(taskrec.__file__).parent / "data" / "stacks"


@pytest.fixture(scope="module")
def run():
    scenario = load_stack_file(STACKS / "reach_hold_return.yaml")
    motion = scenario.simulate()
    feet = ["left_foot", "right_foot"]
    segmenter = Segmenter(scenario.robot, motion, feet, None, None, SegmentationSettings())
    return scenario, segmenter


def test_candidates_include_each_event(run) -> None:
    scenario, segmenter = run
    peaks, stat = segmenter.statistic()
    t = segmenter.motion.t
    assert stat.shape == t.shape
    for event in scenario.events:
        assert np.min(np.abs(t[peaks] - event.time)) <= 0.05
    gap = round(0.3 / segmenter.dt)  # min_segment from both ends
    assert peaks.min() >= gap and peaks.max() <= len(t) - 1 - gap


def test_an_event_is_kept_and_a_point_inside_a_segment_is_not(run) -> None:
    scenario, segmenter = run
    t = segmenter.motion.t
    first, second = (int(np.argmin(np.abs(t - e.time))) for e in scenario.events)
    kept = segmenter.judge_switch(0, first, second)
    assert kept.kept and kept.task == "position:right_hand" and kept.p_value < 1e-6
    assert "position:right_hand" in [task.name for task in kept.following.moving]
    inside = int(np.argmin(np.abs(t - 0.6 * t[first])))
    dropped = segmenter.judge_switch(0, inside, first)
    assert not dropped.kept
