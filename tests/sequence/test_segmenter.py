"""One segmentation run's machinery: candidate switches, and the test that keeps one."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import taskrec
from taskrec.control.stackfile import load_stack_file
from taskrec.motion import Motion
from taskrec.recognition.pipeline import MIN_SAMPLES
from taskrec.recognition.result import RecognizedTask
from taskrec.sequence.segmenter import Segmenter
from taskrec.sequence.settings import SegmentationSettings
from taskrec.sequence.switches import MIN_HALF_WINDOW, break_statistic, candidate_switches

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


def _all_candidates(segmenter: Segmenter, tail: int | None) -> np.ndarray:
    """The candidates as :func:`candidate_switches` places them (the short windows' statistic
    always computed), then kept ``min_segment`` from the start and ``tail`` from the end."""
    raw, sigma, settings = segmenter.raw[:-1], segmenter.sigma_raw, segmenter.settings
    coarse = break_statistic(raw, sigma, segmenter.half)
    fine = break_statistic(raw, sigma, MIN_HALF_WINDOW)
    gap = max(MIN_SAMPLES, round(settings.min_segment / segmenter.dt))
    peaks = candidate_switches(coarse, fine, gap, settings.false_alarm, settings.contrast)
    last = len(segmenter.motion) - 1 - (gap if tail is None else tail)
    return peaks[(peaks >= gap) & (peaks <= last)]


def test_candidates_on_windows_are_those_of_the_full_placement(run) -> None:
    """The statistic skips the short windows' statistic when no peak can be placed within
    bounds: on windows sliding over the events (peaks crossing both ends, as in the stream's
    scans) the candidates are those of placing every peak."""
    _, whole = run
    motion, found = whole.motion, 0
    for since in range(0, len(motion) - 200, 7):
        piece = slice(since, since + 200)
        window = Motion(motion.t[piece], motion.q[piece], motion.robot, motion.joint_names)
        raw = whole.raw[piece].copy()
        raw[-1] = raw[-2]
        segmenter = Segmenter(whole.robot, window, None, None, None, whole.settings, raw=raw)
        for tail in (segmenter.half, None):
            peaks, _ = segmenter.statistic(tail=tail)
            np.testing.assert_array_equal(peaks, _all_candidates(segmenter, tail))
            found += len(peaks)
    assert found > 0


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


def test_a_task_undefined_on_the_window_is_left_out_of_the_law_break_test(run) -> None:
    """A gazed point behind the head (a gaze fitted on another piece of the motion) has no
    error there: the law-break test skips it instead of stopping the segmentation."""
    scenario, segmenter = run
    t = segmenter.motion.t
    first = int(np.argmin(np.abs(t - scenario.events[0].time)))
    hand = next(task for task in segmenter.recognize(0, first).found if task.moving)
    behind = RecognizedTask(
        name="gaze:head",
        kind="gaze",
        frames=["head"],
        joints=[],
        dims=[],
        gain=1.0,
        target=None,
        point=[-5.0, 0.0, 1.0],  # behind Talos's head, which faces +x
        score=1e-3,
        moving=True,
        priority=1,
    )
    series = segmenter._task_series([behind, hand], 0, first)
    assert series[0] is None and series[1] is not None
    name, p_value = segmenter.law_break([behind, hand], 0, first // 2, first)
    assert name != "gaze:head" and 0.0 <= p_value <= 1.0
