"""Imitation, human to Talos: execution of the punch by the stack of tasks, accuracy and timing,
and the command's entry point."""

from __future__ import annotations

from pathlib import Path

import pytest

from taskrec.errors import TaskrecError
from taskrec.human import imitation as imitation_module
from taskrec.human.analysis import ClipAnalysis
from taskrec.human.execution import ImitationSettings
from taskrec.human.imitation import format_imitation_summary, imitate, imitate_clip
from taskrec.human.imitation_result import ImitationResult
from taskrec.importers.load import load_motion
from taskrec.robot import Robot

PUNCH = "humanoid3d_punch"


def test_talos_hands_follow_the_scaled_human_punch(imitation: ImitationResult) -> None:
    assert imitation.hands == ["right_hand", "left_hand"]  # the punching hand first
    assert imitation.rms["right_hand"] <= 0.03  # m, executing the recognized reaches
    assert imitation.rms["left_hand"] <= 0.03
    assert max(imitation.tracking_rms.values()) <= 0.01  # the controller itself tracks to 1 cm
    assert imitation.reference == "reach" and imitation.summary()["reference"] == "reach"


def test_feet_stay_fixed_com_stays_over_the_support_and_limits_hold(
    imitation: ImitationResult, talos: Robot
) -> None:
    assert imitation.feet_drift < 1e-3  # m
    assert imitation.com_drift < 0.01  # m
    assert imitation.within_limits
    assert talos.within_limits(imitation.motion.q[-1])
    assert imitation.velocity_limit_share > 1.0  # a human punch, in real time, is fast for Talos


def test_the_robot_moves_when_the_human_does(imitation: ImitationResult) -> None:
    """Onset and peak-velocity times of every reaching segment within 50 ms of the human's."""
    assert [entry.segment for entry in imitation.timing] == [1, 2]
    for entry in imitation.timing:
        assert abs(entry.delays.onset_delay_s) <= 0.05
        assert abs(entry.delays.peak_delay_s) <= 0.05
        assert entry.delays.robot_peak_speed > 0.5 * entry.delays.human_peak_speed
    summary = imitation.summary()["timing"][0]
    assert list(summary)[:3] == ["segment", "hand", "human_onset_s"]
    assert summary["onset_delay_s"] == imitation.timing[0].delays.onset_delay_s


def test_copying_the_path_tracks_closer_than_the_reaches(
    humanoid: Robot, talos: Robot, punch: ClipAnalysis, imitation: ImitationResult
) -> None:
    from taskrec.mocap import load_clip

    copied = imitate(
        load_clip(PUNCH),
        humanoid,
        talos,
        analysis=punch,
        settings=ImitationSettings(reference="path"),
    )
    assert copied.rms["right_hand"] < 0.01
    assert copied.rms["right_hand"] < imitation.rms["right_hand"]


def test_imitate_clip_writes_the_motion_and_the_figure(
    punch: ClipAnalysis, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, talos: Robot
) -> None:
    monkeypatch.setattr(imitation_module, "analyze_clip", lambda robot, motion, clip: punch)
    out, plot = tmp_path / "punch_talos.npz", tmp_path / "punch_talos.png"
    summary = imitate_clip(PUNCH, "talos", out, plot, overwrite=False)
    assert summary["files"] == [str(out), str(plot)]
    assert plot.read_bytes()[:4] == b"\x89PNG"
    motion = load_motion(out, talos)
    assert motion.robot == "talos" and len(motion) == summary["steps"] + 1
    assert summary["rms_m"]["right_hand"] <= 0.03 and summary["within_limits"]
    lines = format_imitation_summary(summary)
    assert lines[0].startswith("imitated humanoid3d_punch on talos")
    assert lines[-1] == f"wrote {out} and {plot}"
    with pytest.raises(TaskrecError, match="exists"):
        imitate_clip(PUNCH, "talos", out, None, overwrite=False)


def test_imitate_clip_refuses_bad_outputs_and_malformed_clips(tmp_path: Path) -> None:
    pytest.importorskip("pybullet")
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
