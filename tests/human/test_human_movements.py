"""Hand movements: the hysteresis segmentation of a speed profile and of the punch clip."""

from __future__ import annotations

import numpy as np
import pytest

from taskrec.errors import TaskrecError
from taskrec.human.analysis import ClipAnalysis
from taskrec.human.movements import MovementSettings, movement_intervals, segment_hands
from taskrec.human.paths import BodyPaths
from taskrec.models.minimum_jerk import minimum_jerk_position, minimum_jerk_profile


def bell(t: np.ndarray, onset: float, duration: float, peak: float) -> np.ndarray:
    """A Flash–Hogan speed profile [m/s] peaking at ``peak``."""
    _, velocity, _, _ = minimum_jerk_profile((t - onset) / duration)
    return peak * velocity / 1.875


def test_two_movements_separated_by_rest_are_two_segments() -> None:
    t = np.arange(0.0, 3.0, 1 / 30)
    speed = bell(t, 0.3, 0.6, 2.0) + bell(t, 1.8, 0.8, 1.0) + 0.01
    intervals = movement_intervals(speed, floor=0.02, entry=0.5, settings=MovementSettings())
    assert len(intervals) == 2
    (s0, p0, e0, rest0), (s1, p1, _, _) = intervals
    assert abs(t[p0] - 0.6) <= 1 / 30 and abs(t[p1] - 2.2) <= 1 / 30
    # Onset and end where the speed falls to 10 % of the peak (tau = 0.08 and 0.92 of a bell).
    assert abs(t[s0] - (0.3 + 0.08 * 0.6)) <= 1 / 30 and abs(t[e0] - (0.3 + 0.92 * 0.6)) <= 1 / 30
    assert rest0 == pytest.approx(0.1 * speed[p0])
    assert e0 < s1


def test_a_wobbling_speed_is_one_movement_and_a_dip_splits_two() -> None:
    t = np.arange(0.0, 2.0, 1 / 100)
    wobble = bell(t, 0.2, 0.6, 2.0) + bell(t, 0.5, 0.6, 2.0)  # valley at 80 % of the peaks
    assert len(movement_intervals(wobble, 0.01, 0.5, MovementSettings())) == 1
    dip = bell(t, 0.2, 0.5, 2.0) + bell(t, 0.6, 0.5, 2.0)  # valley at 20 %: two movements
    first, second = movement_intervals(dip, 0.01, 0.5, MovementSettings())
    assert first[2] == second[0]  # they share the valley


def test_slow_bumps_below_the_entry_speed_are_no_movement() -> None:
    t = np.arange(0.0, 2.0, 1 / 30)
    assert movement_intervals(bell(t, 0.5, 0.5, 0.3), 0.01, 0.5, MovementSettings()) == []


def test_segmentation_settings_are_checked() -> None:
    with pytest.raises(TaskrecError, match="rest_share"):
        MovementSettings(rest_share=1.5)
    with pytest.raises(TaskrecError, match="noise_multiple"):
        MovementSettings(noise_multiple=-1.0)


def reach(t: np.ndarray, onset: float, duration: float, length: float) -> np.ndarray:
    """A minimum-jerk reach of ``length`` [m] along x, ``(T, 3)``."""
    tau = np.clip((t - onset) / duration, 0.0, 1.0)
    return np.outer(minimum_jerk_position(tau), [length, 0.0, 0.0])


def test_segment_hands_finds_each_hands_movements_and_the_cut_one() -> None:
    t = np.arange(0.0, 2.0, 0.01)
    right = reach(t, 0.2, 0.6, 0.4)  # a whole reach, peak 1.875 x 0.4 / 0.6 = 1.25 m/s
    left = reach(t, 1.3, 1.0, 0.3)  # peaks at 1.8 s, cut by the clip's end at 1.99 s
    paths = BodyPaths(t, "pelvis", {"right_hand": right, "left_hand": left}, {})
    movements, thresholds = segment_hands(paths)
    assert [(m.hand, m.truncated) for m in movements] == [
        ("right_hand", False),
        ("left_hand", True),
    ]
    whole = movements[0]
    assert whole.peak_speed == pytest.approx(1.25, rel=1e-2)
    assert abs(t[whole.peak] - 0.5) <= 0.01
    assert whole.rest_speed == pytest.approx(0.1 * whole.peak_speed)
    assert thresholds.largest_hand_speed == pytest.approx(whole.peak_speed)
    assert thresholds.entry_speed >= 0.25 * thresholds.largest_hand_speed
    report = thresholds.to_dict()
    assert list(report) == [
        "method",
        "settings",
        "largest_hand_speed",
        "entry_speed",
        "noise_floor",
    ]
    assert report["settings"] == {
        "peak_share": 0.25,
        "rest_share": 0.1,
        "valley_share": 0.5,
        "noise_multiple": 5.0,
    }


def test_the_punch_clip_has_the_punch_its_return_and_the_other_hands_swing(
    punch: ClipAnalysis,
) -> None:
    t = punch.paths.t
    right = [s for s in punch.segments if s.hand == "right_hand"]
    left = [s for s in punch.segments if s.hand == "left_hand"]
    assert len(right) == 2 and len(left) == 1
    strike, back = right
    assert 0.5 <= t[strike.start] <= 0.65 and 0.8 <= t[strike.stop] <= 0.95
    assert strike.peak_speed > 4.0  # m/s in the pelvis frame
    assert t[back.start] > 1.4 and back.truncated  # the clip ends before the hand is at rest
    assert left[0].start <= strike.peak <= left[0].stop  # the counter-swing, simultaneous
