"""Human task recognition on DeepMimic clips: segmentation, minimum-jerk fits, recognition."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pybullet")

from taskrec.errors import TaskrecError
from taskrec.human import analysis as human
from taskrec.human.analysis import (
    REACH_R2,
    ClipAnalysis,
    SegmentationSettings,
    analyze_clip,
    body_frame_motion,
    clip_report,
    human_report,
    isotonic,
    monotone_bound,
    movement_intervals,
    straight_line_bound,
)
from taskrec.mocap import load_clip, load_humanoid
from taskrec.models.minimum_jerk import minimum_jerk_profile

PUNCH = "humanoid3d_punch"


@pytest.fixture(scope="module")
def punch() -> ClipAnalysis:
    return analyze_clip(load_humanoid(), load_clip(PUNCH), PUNCH)


def bell(t: np.ndarray, onset: float, duration: float, peak: float) -> np.ndarray:
    """A Flash–Hogan speed profile [m/s] peaking at ``peak``."""
    _, velocity, _, _ = minimum_jerk_profile((t - onset) / duration)
    return peak * velocity / 1.875


# --- segmentation -------------------------------------------------------------------------------


def test_two_movements_separated_by_rest_are_two_segments() -> None:
    t = np.arange(0.0, 3.0, 1 / 30)
    speed = bell(t, 0.3, 0.6, 2.0) + bell(t, 1.8, 0.8, 1.0) + 0.01
    intervals = movement_intervals(speed, floor=0.02, entry=0.5, settings=SegmentationSettings())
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
    assert len(movement_intervals(wobble, 0.01, 0.5, SegmentationSettings())) == 1
    dip = bell(t, 0.2, 0.5, 2.0) + bell(t, 0.6, 0.5, 2.0)  # valley at 20 %: two movements
    first, second = movement_intervals(dip, 0.01, 0.5, SegmentationSettings())
    assert first[2] == second[0]  # they share the valley


def test_slow_bumps_below_the_entry_speed_are_no_movement() -> None:
    t = np.arange(0.0, 2.0, 1 / 30)
    assert movement_intervals(bell(t, 0.5, 0.5, 0.3), 0.01, 0.5, SegmentationSettings()) == []


def test_segmentation_settings_are_checked() -> None:
    with pytest.raises(TaskrecError, match="rest_share"):
        SegmentationSettings(rest_share=1.5)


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


# --- fits and bounds ----------------------------------------------------------------------------


def test_every_reaching_segment_of_the_punch_fits_the_papers_model(punch: ClipAnalysis) -> None:
    reaching = punch.reaching_segments()
    assert [punch.segments[k].hand for k in reaching] == ["right_hand", "right_hand"]
    for k in reaching:
        assert punch.fits[k].fits["jerk_stages"].r2 >= REACH_R2
        assert punch.fits[k].fits["jerk_stages"].residual_rms < 0.02  # m


def test_straight_line_models_below_the_threshold_are_explained_by_the_bound(
    punch: ClipAnalysis,
) -> None:
    """The strike curves (the fist goes out and snaps back along x): no straight-line model
    can reach R² 0.95 on it, and the report says so."""
    strike = punch.reaching_segments()[0]
    fits = punch.fits[strike]
    assert fits.line_bound < REACH_R2
    for key in ("jerk_stages_direction", "flash_hogan"):
        assert fits.fits[key].r2 <= fits.line_bound + 1e-9
    report = clip_report(punch)["segments"][strike]
    assert set(report["below_reach_r2"]) == {"jerk_stages_direction", "flash_hogan"}
    assert "not straight" in report["below_reach_r2"]["flash_hogan"]


def test_no_model_beats_its_bound_on_any_segment(punch: ClipAnalysis) -> None:
    for fits in punch.fits:
        assert fits.fits["jerk_stages"].r2 <= fits.monotone_bound + 1e-6
        assert fits.fits["flash_hogan"].r2 <= min(fits.line_bound, fits.monotone_bound) + 1e-6


def test_bounds_of_simple_paths() -> None:
    s = np.linspace(0.0, 1.0, 50)
    line = np.outer(s, [0.3, -0.2, 0.1])
    assert straight_line_bound(line) == pytest.approx(1.0)
    assert monotone_bound(line) == pytest.approx(1.0)
    there_and_back = np.column_stack([np.sin(np.pi * s), s, 0 * s])
    assert monotone_bound(there_and_back) < 0.9
    assert straight_line_bound(there_and_back) < 0.9


def test_isotonic_regression_matches_brute_force_on_a_small_case() -> None:
    y = np.array([1.0, 3.0, 2.0, 2.0, 5.0, 4.0])
    fit = isotonic(y)
    assert np.all(np.diff(fit) >= 0)
    np.testing.assert_allclose(fit, [1.0, 7 / 3, 7 / 3, 7 / 3, 4.5, 4.5])


# --- recognition --------------------------------------------------------------------------------


def test_recognition_names_the_punching_hand(punch: ClipAnalysis) -> None:
    strike = punch.reaching_segments()[0]
    episode = punch.episodes[punch.episode_of[strike]]
    assert episode.task == "position:right_hand"
    others = [t for t in episode.result.tasks if t.name != "position:right_hand"]
    right = next(t for t in episode.result.tasks if t.name == "position:right_hand")
    assert right.selected == 1
    # It explains more of the motion than the other hand or either foot.
    assert all(right.explained > t.explained for t in others)
    assert 1.0 - right.score >= REACH_R2
    assert clip_report(punch)["tasks"] == ["position:right_hand"]


def test_the_body_frame_motion_holds_the_free_flyer() -> None:
    motion = load_clip(PUNCH)
    seen = body_frame_motion(motion, slice(10, 30))
    assert len(seen) == 20
    assert np.ptp(seen.q[:, :7], axis=0).max() == 0.0
    np.testing.assert_array_equal(seen.q[:, 7:], motion.q[10:30, 7:])


# --- the report ---------------------------------------------------------------------------------


def test_human_report_writes_figures_and_json_and_never_overwrites(
    punch: ClipAnalysis, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(human, "analyze_clip", lambda robot, motion, clip: punch)
    out = tmp_path / "report"
    report = human_report(PUNCH, out)
    files = {key: Path(path) for key, path in report["files"].items()}
    assert all(path.is_file() and path.stat().st_size > 0 for path in files.values())
    assert files["fig8"].read_bytes()[:4] == b"\x89PNG"
    saved = json.loads(files["json"].read_text())
    assert saved["tasks"] == ["position:right_hand"]
    assert saved["reaching_r2_min"]["jerk_stages"] >= REACH_R2
    assert len(saved["segments"]) == 3 and len(saved["episodes"]) == 2
    lines = human.format_human_report(report)
    assert any("task position:right_hand" in line for line in lines)
    with pytest.raises(TaskrecError, match="exists"):
        human_report(PUNCH, out)


def test_a_malformed_clip_is_one_clear_error_line(tmp_path: Path) -> None:
    bad = tmp_path / "broken.txt"
    bad.write_text('{"Loop": "none", "Frames": [[0.03, 1, 2]]}')
    with pytest.raises(TaskrecError) as info:
        human_report(str(bad), tmp_path / "out")
    message = str(info.value)
    assert "\n" not in message and "broken.txt" in message
    assert not (tmp_path / "out").exists()
