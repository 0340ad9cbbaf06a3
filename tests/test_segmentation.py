"""Segmentation: candidate switches, the law-break test, and segments of scheduled motions."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.stats import chi2

import taskrec
from taskrec.apps.cli import main
from taskrec.control.simulate import EncoderNoise, add_encoder_noise
from taskrec.control.stackfile import load_stack_file
from taskrec.errors import MotionError
from taskrec.motion import Motion, save_motion
from taskrec.sequence.law_break import chow_test
from taskrec.sequence.segmentation import remaining_speed, segment
from taskrec.sequence.switches import break_statistic, candidate_switches, change_basis, threshold

STACKS = Path(taskrec.__file__).parent / "data" / "stacks"
FEET = ["left_foot", "right_foot"]


def test_change_basis_is_orthonormal_and_blind_to_a_single_line() -> None:
    q = change_basis(6)
    np.testing.assert_allclose(q.T @ q, np.eye(2), atol=1e-12)
    x = np.arange(12.0)
    np.testing.assert_allclose(q.T @ (3.0 - 0.7 * x), 0.0, atol=1e-12)
    kink = np.where(x < 6, 0.0, x - 5.0)
    assert np.linalg.norm(q.T @ kink) > 1.0


def test_break_statistic_is_chi2_under_forward_difference_noise() -> None:
    rng = np.random.default_rng(0)
    sigma, dt = 1e-3, 0.005
    q = sigma * rng.standard_normal((20001, 3))
    v = np.diff(q, axis=0) / dt
    stat = break_statistic(v, np.full(3, np.sqrt(2) * sigma / dt), 8)
    inner = stat.value[8:-8]
    # Mean of a χ² with 6 degrees of freedom, to sampling error; without the lag-one
    # correction it would be off by the filters' response to differenced noise.
    assert abs(inner.mean() - 6.0) < 0.15
    assert np.mean(inner > chi2.isf(1e-3, 6)) < 3e-3


def test_candidates_are_placed_at_a_kink_of_the_velocity() -> None:
    t = np.arange(600) * 0.005
    v = np.column_stack([np.where(t < 1.5, 0.2, 0.2 + 3.0 * (t - 1.5)), np.zeros_like(t)])
    sigma = np.full(2, 1e-3)
    coarse, fine = break_statistic(v, sigma, 12), break_statistic(v, sigma, 4)
    peaks = candidate_switches(coarse, fine, 60)
    assert t[peaks].tolist() == [1.5]
    assert threshold(coarse) >= chi2.isf(1e-6, 4)


def test_chow_test_finds_a_new_target_and_not_a_continuing_law() -> None:
    rng = np.random.default_rng(1)
    t = np.arange(200) * 0.005
    e = np.column_stack([np.exp(-3 * t), 0.5 * np.exp(-3 * t)])
    same = e, -3 * e + 1e-4 * rng.standard_normal(e.shape)
    assert chow_test(*same, 100).p_value > 1e-3
    retarget = e.copy()
    retarget[100:] = e[100:] + np.array([0.2, 0.0])  # target moved at sample 100
    sdot = -3 * (retarget - np.where(np.arange(200)[:, None] >= 100, [0.2, 0.0], 0.0))
    test = chow_test(retarget, sdot + 1e-4 * rng.standard_normal(e.shape), 100)
    assert test.p_value < 1e-12


def test_a_slowly_curving_misfit_gives_no_break() -> None:
    # A feature that does not follow the law at all, but smoothly: correlated residuals.
    t = np.arange(300) * 0.005
    s = np.column_stack([np.sin(2 * t), np.cos(1.3 * t)])
    sdot = np.column_stack([2 * np.cos(2 * t), -1.3 * np.sin(1.3 * t)])
    assert chow_test(s, sdot, 150).p_value > 1e-6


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
