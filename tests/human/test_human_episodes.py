"""Recognition per episode: grouping simultaneous movements, the body-frame motion, the task."""

from __future__ import annotations

import numpy as np
import pytest

from taskrec.human.analysis import ClipAnalysis
from taskrec.human.episodes import (
    SUPPORT_TOLERANCE,
    Episode,
    body_frame_motion,
    group_movements,
    hand_candidate,
)
from taskrec.human.fits import REACH_R2
from taskrec.human.movements import Movement

PUNCH = "humanoid3d_punch"


def movement(hand: str, start: int, stop: int, peak: int) -> Movement:
    return Movement(hand, start, stop, peak, 1.0, 0.1, False)


def test_simultaneous_movements_of_the_two_hands_form_one_episode() -> None:
    movements = [
        movement("right_hand", 0, 20, 10),
        movement("left_hand", 5, 25, 12),  # peaks within each other: with the first
        movement("right_hand", 30, 50, 40),
        movement("left_hand", 45, 70, 60),  # its peak is after the right hand's stop: alone
        movement("left_hand", 80, 90, 85),
    ]
    assert group_movements(movements) == [
        (0, 25, [0, 1]),
        (30, 50, [2]),
        (45, 70, [3]),
        (80, 90, [4]),
    ]
    same_hand = [movement("right_hand", 0, 20, 10), movement("right_hand", 5, 25, 12)]
    assert group_movements(same_hand) == [(0, 20, [0]), (5, 25, [1])]


def test_an_episode_recognition_refused_has_no_task_and_reports_its_support() -> None:
    feet = {"right_foot": SUPPORT_TOLERANCE, "left_foot": 0.2}
    episode = Episode(0, 10, [0], slice(0, 11), None, feet, "too short")
    assert episode.task is None
    assert episode.support == ["right_foot"]
    assert hand_candidate("left_hand") == "position:left_hand"


def test_recognition_names_the_punching_hand(punch: ClipAnalysis) -> None:
    strike = punch.reaching_segments()[0]
    episode = punch.episodes[punch.episode_of[strike]]
    assert episode.task == "position:right_hand"
    assert episode.result is not None
    others = [t for t in episode.result.tasks if t.name != "position:right_hand"]
    right = next(t for t in episode.result.tasks if t.name == "position:right_hand")
    assert right.selected == 1
    # It explains more of the motion than the other hand or either foot.
    assert all(right.explained > t.explained for t in others)
    assert right.score is not None and 1.0 - right.score >= REACH_R2


def test_the_body_frame_motion_holds_the_free_flyer() -> None:
    pytest.importorskip("pybullet")
    from taskrec.mocap import load_clip

    motion = load_clip(PUNCH)
    seen = body_frame_motion(motion, slice(10, 30))
    assert len(seen) == 20
    assert np.ptp(seen.q[:, :7], axis=0).max() == 0.0
    np.testing.assert_array_equal(seen.q[:, 7:], motion.q[10:30, 7:])
