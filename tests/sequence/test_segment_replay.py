"""Replay of a segmentation (:mod:`taskrec.sequence.segment_replay`) and segmentation files read
back (:mod:`taskrec.sequence.segments_file`)."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import taskrec
from taskrec.control.stackfile import scenario_from_dict
from taskrec.errors import TaskrecError
from taskrec.motion import Motion
from taskrec.recognition.result import RecognitionResult, RecognizedTask, save_result
from taskrec.robot import Robot
from taskrec.sequence.segment_replay import replay_segmentation
from taskrec.sequence.segmentation import segment
from taskrec.sequence.segments import SegmentationResult, save_segmentation
from taskrec.sequence.segments_file import load_replay_source, load_segmentation

FEET = ["left_foot", "right_foot"]
SWITCH = 1.0

#: The right hand reaches; at 1 s the left hand is pushed above it (dt 10 ms, 2 s).
TWO_STACKS = {
    "robot": "talos",
    "posture": "half_sitting",
    "dt": 0.01,
    "duration": 2.0,
    "contacts": FEET,
    "transition": 0.0,
    "tasks": [
        {
            "name": "right_hand",
            "kind": "position",
            "frames": ["right_hand"],
            "gain": 3.0,
            "offset": [0.25, -0.05, 0.15],
        },
        {"name": "balance", "kind": "com", "dims": [0, 1], "gain": 5.0},
    ],
    "events": [
        {
            "at": SWITCH,
            "push": {
                "name": "left_hand",
                "kind": "position",
                "frames": ["left_hand"],
                "gain": 4.0,
                "offset": [0.2, 0.05, 0.2],
            },
        }
    ],
}


@pytest.fixture(scope="module")
def segmented() -> tuple[Robot, Motion, SegmentationResult]:
    scenario = scenario_from_dict(TWO_STACKS)
    motion = scenario.simulate()
    return scenario.robot, motion, segment(scenario.robot, motion, contacts=FEET)


def test_the_replay_switches_stacks_at_the_cuts_and_beats_never_moving(segmented) -> None:
    robot, motion, segmentation = segmented
    assert len(segmentation.segments) == 2
    report = replay_segmentation(robot, segmentation, motion)
    assert np.array_equal(report.motion.t, motion.t)
    np.testing.assert_allclose(report.motion.q[0], motion.q[0])
    assert report.still_rms > 0.05
    assert report.joint_rms < 0.05 * report.still_rms
    first, second = report.segments
    assert (first.first, first.last, second.first) == (0, segmentation.segments[0].last, first.last)
    assert "position:left_hand" in second.tasks and "position:left_hand" not in first.tasks
    for seg in report.segments:
        assert seg.joint_rms < 0.1 * seg.still_rms
        assert max(seg.task_rms.values()) < 0.01  # m (a hand's position, the CoM)
        assert not seg.left_out and not seg.capped
    # Continuous: the second stack starts where the first left the robot, not at the observed
    # configuration (which it differs from by the first segment's error).
    cut = first.last
    assert 1e-6 < np.abs(report.motion.q[cut, 7:] - motion.q[cut, 7:]).max() < 0.1
    # The first stack kept for the whole motion does not reproduce it.
    kept = taskrec.replay(robot, segmentation.segments[0].result, motion)
    assert report.joint_rms < 0.2 * kept.joint_rms


def test_a_segmentation_file_replays_as_the_segmentation(segmented, tmp_path: Path) -> None:
    robot, motion, segmentation = segmented
    path = save_segmentation(segmentation, tmp_path / "s.json")
    loaded = load_replay_source(path)
    assert isinstance(loaded, SegmentationResult)
    assert [(s.first, s.last) for s in loaded.segments] == [
        (s.first, s.last) for s in segmentation.segments
    ]
    again = replay_segmentation(robot, loaded, motion)
    assert again.joint_rms == pytest.approx(
        replay_segmentation(robot, segmentation, motion).joint_rms, rel=1e-9
    )
    json.dumps(again.to_dict())


def test_a_gaze_behind_the_head_in_a_segment_is_left_out_there(segmented) -> None:
    robot, motion, segmentation = segmented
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
        priority=99,
    )
    second = segmentation.segments[1]
    tasks = [*second.result.tasks, behind]
    changed = replace(second, result=replace(second.result, tasks=tasks))
    report = replay_segmentation(
        robot, replace(segmentation, segments=[segmentation.segments[0], changed]), motion
    )
    assert [(i, item.task) for i, item in report.left_out] == [(1, "gaze:head")]
    (item,) = report.segments[1].left_out
    assert item.duration == pytest.approx(second.end - second.start)
    assert report.joint_rms < 0.05 * report.still_rms


def test_a_gain_the_loop_cannot_run_is_capped_and_listed(segmented) -> None:
    robot, motion, segmentation = segmented
    first = segmentation.segments[0]
    tasks = [replace(t, gain=500.0) if t.gain is not None else t for t in first.result.tasks]
    changed = replace(first, result=replace(first.result, tasks=tasks))
    report = replay_segmentation(
        robot, replace(segmentation, segments=[changed, *segmentation.segments[1:]]), motion
    )
    assert report.segments[0].capped == ["position:right_hand"]
    assert report.segments[1].capped == []


def test_segments_that_are_not_of_the_motion_are_refused(segmented) -> None:
    robot, motion, segmentation = segmented
    short = Motion(motion.t[:150], motion.q[:150], motion.robot, list(motion.joint_names))
    with pytest.raises(TaskrecError, match="not the motion segmented"):
        replay_segmentation(robot, segmentation, short)
    late = Motion(motion.t + 0.007, motion.q, motion.robot, list(motion.joint_names))
    with pytest.raises(TaskrecError, match=r"segments\[0\].start = 0 s is no sample time"):
        replay_segmentation(robot, segmentation, late)


def test_the_file_kind_is_told_by_content(segmented, tmp_path: Path) -> None:
    _, _, segmentation = segmented
    result = tmp_path / "weird_name.json"
    save_result(segmentation.segments[0].result, result)
    assert isinstance(load_replay_source(result), RecognitionResult)
    other = tmp_path / "other.json"
    other.write_text('{"robot": "talos", "samples": 3}')
    with pytest.raises(TaskrecError, match=r"other\.json: neither a recognition result"):
        load_replay_source(other)
    content = json.loads(segmentation.to_json())
    del content["segments"][1]["tasks"]
    broken = tmp_path / "broken.json"
    broken.write_text(json.dumps(content))
    with pytest.raises(TaskrecError, match=r"broken\.json: segments\[1\].tasks: missing"):
        load_segmentation(broken)
    content = json.loads(segmentation.to_json())
    content["segments"][0]["tasks"][0]["colour"] = "red"
    broken.write_text(json.dumps(content))
    with pytest.raises(TaskrecError, match=r"segments\[0\]\.tasks\[0\]: unknown key 'colour'"):
        load_replay_source(broken)
