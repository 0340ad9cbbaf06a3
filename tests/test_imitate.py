"""Imitation, human to Talos: mapping, execution by the stack of tasks, accuracy and timing."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pybullet")

from taskrec.errors import TaskrecError
from taskrec.human import imitation as imitation
from taskrec.human.analysis import ClipAnalysis, analyze_clip
from taskrec.human.imitation import (
    ImitationResult,
    ImitationSettings,
    Workspace,
    hand_mapping,
    imitate,
    imitate_clip,
    shoulder_joint,
    speed_events,
)
from taskrec.mocap import load_clip, load_humanoid
from taskrec.motion import load_motion
from taskrec.robot import Robot

PUNCH = "humanoid3d_punch"


@pytest.fixture(scope="module")
def human() -> Robot:
    return load_humanoid()


@pytest.fixture(scope="module")
def punch(human: Robot) -> ClipAnalysis:
    return analyze_clip(human, load_clip(PUNCH), PUNCH)


@pytest.fixture(scope="module")
def result(human: Robot, talos: Robot, punch: ClipAnalysis) -> ImitationResult:
    return imitate(load_clip(PUNCH), human, talos, analysis=punch, clip=PUNCH)


# --- the mapping --------------------------------------------------------------------------------


def test_shoulders_are_the_points_the_upper_arms_turn_about(human: Robot, talos: Robot) -> None:
    data = talos.compute_kinematics(talos.posture(), talos.model.createData())
    # Talos: arm_*_1 turns the shoulder about a vertical axis; arm_*_2 and 3 intersect.
    assert talos.model.names[shoulder_joint(talos, "right_hand", data)] == "arm_right_2_joint"
    data = human.compute_kinematics(human.posture(), human.model.createData())
    assert human.model.names[shoulder_joint(human, "left_hand", data)] == "left_shoulder"


def test_the_mapping_scales_by_the_arm_reach(human: Robot, talos: Robot) -> None:
    mapping = hand_mapping(human, talos)
    assert mapping.human.reach == pytest.approx(0.534, abs=2e-3)
    assert mapping.robot.reach == pytest.approx(0.630, abs=2e-3)
    assert mapping.scale == pytest.approx(mapping.robot.reach / mapping.human.reach)
    np.testing.assert_allclose(mapping.axes, np.eye(3), atol=1e-2)
    shoulder = mapping.human.shoulders["right_hand"]
    moved = mapping.apply("right_hand", np.array([shoulder, shoulder + np.array([0.0, 0.0, -0.1])]))
    np.testing.assert_allclose(moved[0], mapping.robot.shoulders["right_hand"])
    assert np.linalg.norm(moved[1] - moved[0]) == pytest.approx(0.1 * mapping.scale, rel=1e-2)


def test_workspace_clamps_targets_radially() -> None:
    ball = Workspace({"right_hand": np.zeros(3)}, {"right_hand": 0.5})
    np.testing.assert_allclose(ball.clamp("right_hand", np.array([1.0, 0.0, 0.0])), [0.5, 0, 0])
    inside = np.array([[0.1, 0.2, 0.0], [0.0, 0.0, -0.3]])
    np.testing.assert_allclose(ball.clamp("right_hand", inside), inside)


def test_speed_events_find_onset_and_peak() -> None:
    t = np.linspace(0.0, 1.0, 1001)
    speed = np.clip(np.sin(np.pi * (t - 0.2) / 0.6), 0.0, None) * ((t > 0.2) & (t < 0.8))
    onset, peak = speed_events(t, speed, 0.1)
    assert peak == pytest.approx(0.5, abs=1e-3)
    assert onset == pytest.approx(0.2 + 0.6 * np.arcsin(0.1) / np.pi, abs=1e-3)


def test_settings_are_checked() -> None:
    with pytest.raises(TaskrecError, match="reference"):
        ImitationSettings(reference="copy")
    with pytest.raises(TaskrecError, match="hand_gain"):
        ImitationSettings(hand_gain=400.0)


# --- execution of the punch ---------------------------------------------------------------------


def test_talos_hands_follow_the_scaled_human_punch(result: ImitationResult) -> None:
    assert result.hands == ["right_hand", "left_hand"]  # the punching hand first
    assert result.rms["right_hand"] <= 0.03  # m, executing the recognized reaches
    assert result.rms["left_hand"] <= 0.03
    assert max(result.tracking_rms.values()) <= 0.01  # the controller itself tracks to 1 cm


def test_feet_stay_fixed_com_stays_over_the_support_and_limits_hold(
    result: ImitationResult, talos: Robot
) -> None:
    assert result.feet_drift < 1e-3  # m
    assert result.com_drift < 0.01  # m
    assert result.within_limits
    assert talos.within_limits(result.motion.q[-1])
    assert result.velocity_limit_share > 1.0  # a human punch, in real time, is fast for Talos


def test_the_robot_moves_when_the_human_does(result: ImitationResult) -> None:
    """Onset and peak-velocity times of every reaching segment within 50 ms of the human's."""
    assert [entry["segment"] for entry in result.timing] == [1, 2]
    for entry in result.timing:
        assert abs(entry["onset_delay_s"]) <= 0.05
        assert abs(entry["peak_delay_s"]) <= 0.05
        assert entry["robot_peak_speed"] > 0.5 * entry["human_peak_speed"]


def test_copying_the_path_tracks_closer_than_the_reaches(
    human: Robot, talos: Robot, punch: ClipAnalysis, result: ImitationResult
) -> None:
    copied = imitate(
        load_clip(PUNCH), human, talos, analysis=punch, settings=ImitationSettings(reference="path")
    )
    assert copied.rms["right_hand"] < 0.01
    assert copied.rms["right_hand"] < result.rms["right_hand"]


# --- the command's entry point ------------------------------------------------------------------


def test_imitate_clip_writes_the_motion_and_the_figure(
    punch: ClipAnalysis, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, talos: Robot
) -> None:
    monkeypatch.setattr(imitation, "analyze_clip", lambda robot, motion, clip: punch)
    out, plot = tmp_path / "punch_talos.npz", tmp_path / "punch_talos.png"
    summary = imitate_clip(PUNCH, "talos", out, plot, overwrite=False)
    assert summary["files"] == [str(out), str(plot)]
    assert plot.read_bytes()[:4] == b"\x89PNG"
    motion = load_motion(out, talos)
    assert motion.robot == "talos" and len(motion) == summary["steps"] + 1
    assert summary["rms_m"]["right_hand"] <= 0.03 and summary["within_limits"]
    lines = imitation.format_imitation_summary(summary)
    assert lines[0].startswith("imitated humanoid3d_punch on talos")
    with pytest.raises(TaskrecError, match="exists"):
        imitate_clip(PUNCH, "talos", out, None, overwrite=False)


def test_imitate_clip_refuses_bad_outputs_and_malformed_clips(tmp_path: Path) -> None:
    with pytest.raises(TaskrecError, match=r"\.npz or \.csv"):
        imitate_clip(PUNCH, "talos", tmp_path / "motion.txt", None, overwrite=False)
    with pytest.raises(TaskrecError, match="does not exist"):
        imitate_clip(PUNCH, "talos", tmp_path / "missing" / "m.npz", None, overwrite=False)
    bad = tmp_path / "bad_clip.txt"
    bad.write_text("not json at all")
    with pytest.raises(TaskrecError) as info:
        imitate_clip(str(bad), "talos", tmp_path / "m.npz", None, overwrite=False)
    assert "\n" not in str(info.value) and "bad_clip.txt" in str(info.value)
    assert not (tmp_path / "m.npz").exists()
