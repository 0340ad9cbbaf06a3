"""Segmentation: segments of scheduled motions, their stacks, and ``taskrec segment``."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import taskrec
from taskrec.apps.cli import main
from taskrec.control.simulate import EncoderNoise, add_encoder_noise
from taskrec.control.stackfile import load_stack_file
from taskrec.errors import MotionError
from taskrec.motion import Motion, save_motion
from taskrec.recognition.settings import RecognitionSettings, settings_from_dict
from taskrec.sequence.segmentation import remaining_speed, segment
from taskrec.sequence.settings import SegmentationSettings

STACKS = Path(taskrec.__file__).parent / "data" / "stacks"
FEET = ["left_foot", "right_foot"]


@pytest.fixture(scope="module")
def reach_hold_return():
    scenario = load_stack_file(STACKS / "reach_hold_return.yaml")
    return scenario, scenario.simulate()


@pytest.mark.parametrize("sigma", [0.0, 1e-3])
def test_reach_hold_return_is_cut_at_its_two_events(reach_hold_return, sigma) -> None:
    scenario, motion = reach_hold_return
    if sigma:
        motion = add_encoder_noise(scenario.robot, motion, EncoderNoise(sigma, 0.0, 3))
    result = segment(scenario.robot, motion, contacts=FEET)
    times = [e.time for e in scenario.events]
    found = result.switch_times
    tolerance = 0.1 if sigma else 0.05
    assert all(min(abs(f - t) for f in found) <= tolerance for t in times)
    if sigma == 0:
        assert len(found) == len(times)
    first, last = result.segments[0], result.segments[-1]
    assert "position:right_hand" in first.task_names
    assert "position:right_hand" in last.task_names
    # The return's gain, changed by the event, is recognized in the last segment.
    assert last.result.task("position:right_hand").gain == pytest.approx(3.0, rel=0.05)
    # Contiguous, in time order, covering the motion.
    assert result.segments[0].start == motion.t[0] and result.segments[-1].end == motion.t[-1]
    for a, b in zip(result.segments[:-1], result.segments[1:], strict=True):
        assert a.end == b.start


def test_a_motion_without_switch_is_one_segment(talos) -> None:
    scenario = load_stack_file(STACKS / "paper_scale_test.yaml")
    motion = taskrec.simulate(scenario.robot, scenario.q0, scenario.stack, 0.005, 2.5)
    result = segment(scenario.robot, motion, contacts=["left_foot"])
    assert len(result.segments) == 1
    assert not any(d.kept for d in result.switches)


def test_remaining_speed_is_small_where_the_stack_is_recognized(reach_hold_return) -> None:
    scenario, motion = reach_hold_return
    result = segment(scenario.robot, motion, contacts=FEET)
    left = remaining_speed(scenario.robot, motion, result)
    speed = np.linalg.norm(taskrec.velocity.joint_velocities(scenario.robot, motion).v, axis=1)
    assert left.shape == speed.shape
    k = slice(20, round(1.1 / motion.dt))  # inside the first segment
    assert np.max(left[k]) < 1e-2 * np.max(speed[k])


def test_segment_refuses_a_too_short_motion(talos) -> None:
    q = np.tile(talos.posture(), (5, 1))
    motion = Motion(np.arange(5) * 0.01, q, talos.name, talos.joint_names)
    with pytest.raises(MotionError, match="too few samples"):
        segment(talos, motion)


def test_cli_segment_writes_json_and_timeline(tmp_path, reach_hold_return, capsys) -> None:
    scenario, motion = reach_hold_return
    path = tmp_path / "m.npz"
    save_motion(motion, path, robot=scenario.robot)
    out, png = tmp_path / "s.json", tmp_path / "s.png"
    code = main(
        [
            "segment",
            str(path),
            "--contacts",
            "left_foot,right_foot",
            "--json",
            str(out),
            "--plot",
            str(png),
        ]
    )
    assert code == 0
    content = json.loads(out.read_text())
    segments = content["segments"]
    assert len(segments) == 3
    assert [s["start"] for s in segments[1:]] == [s["end"] for s in segments[:-1]]
    task = segments[0]["tasks"][0]
    assert {"name", "kind", "frames", "dims", "gain", "target", "moving", "priority"} <= set(task)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    printed = capsys.readouterr().out
    assert "3 segment(s)" in printed
    # Nothing is overwritten unless asked.
    before = out.read_bytes()
    assert main(["segment", str(path), "--json", str(out)]) == 2
    assert out.read_bytes() == before
    assert "exists" in capsys.readouterr().err


def test_random_scheduled_motions_are_reproducible_and_every_segment_moves(talos) -> None:
    from taskrec.experiments.scheduled_scenarios import approaches_limit, random_scheduled

    a = random_scheduled(talos, np.random.default_rng([5, 1]))
    b = random_scheduled(talos, np.random.default_rng([5, 1]))
    assert a.content == b.content
    np.testing.assert_array_equal(a.motion.q, b.motion.q)
    assert len(a.switches) >= 2 and a.switches == sorted(a.switches)
    assert all(seg.moving for seg in a.segments)
    assert not approaches_limit(talos, a.motion)


def test_a_relative_position_look_alike_makes_no_switch() -> None:
    """After the right hand is re-targeted, a short stretch is recognized through the hands'
    relative position while the whole segment is the two hands: the relative position's misfit
    is no law break (it is left out when both hands are tested), so no switch is added there."""
    from taskrec.experiments.scheduled_scenarios import random_scheduled

    robot = taskrec.load_robot("talos")
    drawn = random_scheduled(robot, np.random.default_rng([0, 20]))
    result = segment(robot, drawn.motion, contacts=FEET)
    assert len(result.switch_times) == len(drawn.switches)
    np.testing.assert_allclose(result.switch_times, drawn.switches, atol=0.05)
    last = {t.name for t in result.segments[-1].result.moving}
    assert last == {"position:left_hand", "position:right_hand"}


def test_a_re_target_under_heavy_noise_is_kept() -> None:
    """σ = 1e-3 rad: a hand re-targeted while the other converges; over 0.05 s the hand's rate
    varies less than three times its noise (no evidence either side), over the law window of
    0.1 s it follows its law after the switch, and the switch is kept."""
    from taskrec.experiments.scheduled_scenarios import random_scheduled

    robot = taskrec.load_robot("talos")
    drawn = random_scheduled(robot, np.random.default_rng([0, 0]))
    noise = EncoderNoise(joints=1e-3, free_flyer=0.0, seed=2)
    result = segment(robot, add_encoder_noise(robot, drawn.motion, noise), contacts=FEET)
    assert len(result.switch_times) == len(drawn.switches)
    np.testing.assert_allclose(result.switch_times, drawn.switches, atol=0.1)


def test_the_json_records_every_setting_the_recognition_ones_included() -> None:
    scenario = load_stack_file(STACKS / "paper_scale_test.yaml")
    motion = taskrec.simulate(scenario.robot, scenario.q0, scenario.stack, 0.005, 1.0)
    settings = SegmentationSettings(min_segment=0.25, recognition=RecognitionSettings(floor=3e-3))
    result = segment(scenario.robot, motion, contacts=["left_foot"], settings=settings)
    recorded = json.loads(result.to_json())["info"]["settings"]
    assert recorded["min_segment"] == 0.25
    assert settings_from_dict(recorded["recognition"], "json") == settings.recognition
