"""Contact phases of the feet, detected from the motion: steps, support phases, skating."""

from __future__ import annotations

import numpy as np
import pytest

from taskrec.errors import TaskrecError
from taskrec.mocap.deepmimic import load_clip
from taskrec.mocap.humanoid import load_humanoid
from taskrec.motion import Motion
from taskrec.robot import Robot
from taskrec.sequence.contact_phases import (
    ContactTolerance,
    _merged_short_runs,
    contact_points,
    detect_contacts,
)


@pytest.fixture(scope="module")
def humanoid() -> Robot:
    return load_humanoid()


def test_a_walk_alternates_single_and_double_support(humanoid: Robot) -> None:
    timeline = detect_contacts(humanoid, load_clip("humanoid3d_walk"))
    kinds = [s.kind for s in timeline.support]
    assert kinds == ["double", "single", "double", "single", "double"]
    assert [s.contacts for s in timeline.support[1::2]] == [("right_foot",), ("left_foot",)]
    # One step of each foot in the cycle, each about a stride long (1.2 m at this pace).
    assert [s.frame for s in timeline.steps] == ["left_foot", "right_foot"]
    for step in timeline.steps:
        assert 0.4 < step.touch_down - step.lift_off < 0.7
        assert 0.9 < step.length < 1.5
    assert abs(timeline.ground) < 0.01


def test_a_skating_stance_stays_one_contact_with_its_slip_reported(humanoid: Robot) -> None:
    t = np.arange(200) * 0.01
    q = np.tile(humanoid.posture(), (len(t), 1))
    q[:, 0] += 0.05 * t  # both feet slide forward at 5 cm/s, as retargeted feet do
    q[:, 2] += 0.002 * np.sin(7 * t)  # and bob by 2 mm
    timeline = detect_contacts(humanoid, Motion(t, q, humanoid.name, humanoid.joint_names))
    assert [s.kind for s in timeline.support] == ["double"]
    assert len(timeline.phases) == 2 and not timeline.steps
    for phase in timeline.phases:
        assert phase.slip == pytest.approx(0.05 * t[-1], rel=0.02)
        assert phase.speed == pytest.approx(0.05, rel=0.05)
    assert timeline.to_dict()["tolerance"]["speed"] == ContactTolerance().speed


def test_a_lifted_foot_leaves_contact_and_comes_back(humanoid: Robot) -> None:
    t = np.arange(300) * 0.01
    q = np.tile(humanoid.posture(), (len(t), 1))
    motion = Motion(t, q, humanoid.name, humanoid.joint_names)
    # Bend the left hip and knee between 1 s and 2 s: the left foot rises by centimetres.
    hip = humanoid.model.joints[humanoid.joint_id("left_hip")].idx_q
    knee = humanoid.model.joints[humanoid.joint_id("left_knee")].idx_q
    lift = np.clip(np.minimum(t - 1.0, 2.0 - t) * 4, 0, 1)[:, None]
    bent = np.array([0.0, 0.0, np.sin(-0.25), np.cos(-0.25)])  # hip quaternion x y z w
    motion.q[:, hip : hip + 4] = (1 - lift) * q[:, hip : hip + 4] + lift * bent
    motion.q[:, hip : hip + 4] /= np.linalg.norm(motion.q[:, hip : hip + 4], axis=1)[:, None]
    motion.q[:, knee] = -1.0 * lift[:, 0]
    timeline = detect_contacts(humanoid, motion)
    left = [p for p in timeline.phases if p.frame == "left_foot"]
    assert len(left) == 2 and left[0].start == 0.0 and left[1].end == t[-1]
    assert 1.0 <= left[0].end < 1.15 and 1.85 < left[1].start <= 2.0
    assert [s.kind for s in timeline.support] == ["double", "single", "double"]
    assert timeline.contacts_between(110, 180) == ["right_foot"]
    assert timeline.changes() == [round(left[0].end / 0.01) + 1, round(left[1].start / 0.01)]


def test_short_runs_are_merged_but_the_ends_are_kept() -> None:
    flags = np.array([1, 0, 1, 1, 1, 1, 0, 0, 1, 1, 1, 1, 1, 0], dtype=bool)
    merged = _merged_short_runs(flags, 3)
    assert merged.tolist() == [1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 0]


def test_contact_points_and_bad_arguments(humanoid: Robot) -> None:
    assert contact_points(humanoid, "left_foot") == ["left_foot", "left_toe", "left_heel"]
    motion = load_clip("humanoid3d_walk")
    with pytest.raises(TaskrecError, match="distinct names"):
        detect_contacts(humanoid, motion, ["left_foot", "left_foot"])
    with pytest.raises(TaskrecError, match="'hysteresis'"):
        ContactTolerance(hysteresis=0.5)
    with pytest.raises(TaskrecError, match="'speed'"):
        ContactTolerance(speed=float("nan"))
