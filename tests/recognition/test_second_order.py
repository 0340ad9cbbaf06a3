"""Second-order (PD) tasks: fitted where evidence prefers them, gains reported as Kp and Kd."""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest

import taskrec
from taskrec.apps.commands.recognize import print_result
from taskrec.apps.report import build_report
from taskrec.models.pd import pd_response
from taskrec.motion import Motion
from taskrec.robot import Robot

NECK = ("head_1_joint", "head_2_joint")


@cache
def _talos() -> Robot:
    return taskrec.load_robot("talos")


def _neck_motion(stiffness: float, damping: float) -> Motion:
    """The neck joints driven from rest by ``q̈ = -Kp (q - q*) - Kd q̇`` (a TSID posture task
    alone), everything else still; 4 s at 5 ms."""
    robot = _talos()
    t = np.arange(801) * 0.005
    q0 = robot.posture()
    q = np.tile(q0, (len(t), 1))
    index = [robot.model.joints[robot.joint_id(n)].idx_q for n in NECK]
    start = q0[index]
    response = pd_response(t, stiffness, damping, start, np.zeros(2), start + np.array([0.3, -0.2]))
    q[:, index] = response[:, 0, :]
    return Motion(t, q, robot.name, robot.joint_names)


@pytest.mark.parametrize(("stiffness", "damping"), [(25.0, 10.0), (16.0, 4.0)])
def test_a_pd_task_is_reported_with_its_gains(stiffness: float, damping: float) -> None:
    result = taskrec.recognize(_talos(), _neck_motion(stiffness, damping))
    moving = [t for t in result.tasks if t.moving]
    assert [t.name for t in moving] == ["posture:neck"]
    task = moving[0]
    assert task.estimate == "pd"
    assert task.stiffness is not None and task.damping is not None
    # At the sampling period: the discrete controller with the same sampled response, which a
    # continuous law matches within its discretization (about Kd·dt/2).
    assert task.stiffness == pytest.approx(stiffness, rel=0.05)
    assert task.damping == pytest.approx(damping, rel=0.05)
    assert task.rate == pytest.approx(np.sqrt(stiffness), rel=1e-6)
    # The continuous law, whatever the period: Kd = 2 ζ √Kp.
    assert task.damping_ratio is not None
    assert 2.0 * task.damping_ratio * task.rate == pytest.approx(damping, rel=1e-4)
    robot = _talos()
    index = [robot.model.joints[robot.joint_id(n)].idx_q for n in NECK]
    expected = robot.posture()[index] + [0.3, -0.2]
    assert np.asarray(task.target, dtype=float) == pytest.approx(expected, abs=1e-3)


def test_a_first_order_task_stays_first_order() -> None:
    robot = _talos()
    t = np.arange(801) * 0.005
    q = np.tile(robot.posture(), (len(t), 1))
    index = [robot.model.joints[robot.joint_id(n)].idx_q for n in NECK]
    q[:, index] += np.outer(1.0 - np.exp(-3.0 * t), [0.3, -0.2])
    result = taskrec.recognize(robot, Motion(t, q, robot.name, robot.joint_names))
    task = next(t for t in result.tasks if t.moving)
    assert task.estimate == "fit" and task.stiffness is None


def _noisy(motion: Motion, sigma: float, seed: int) -> Motion:
    return taskrec.add_encoder_noise(
        _talos(), motion, taskrec.EncoderNoise(joints=sigma, seed=seed)
    )


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_a_critically_damped_task_under_noise_is_fitted_with_one_gain(seed: int) -> None:
    # Kd = 2√Kp: the PD law with ζ = 1 imposed fits as well as the free one, with one parameter
    # less, so BIC keeps it, and Kd follows Kp instead of being fitted to the noise.
    result = taskrec.recognize(_talos(), _noisy(_neck_motion(25.0, 10.0), 1e-3, seed))
    task = next(t for t in result.tasks if t.moving)
    assert task.estimate == "pd"
    assert task.damping_ratio == 1.0
    assert task.rate == pytest.approx(5.0, rel=0.02)


def test_an_underdamped_task_under_noise_keeps_its_own_damping() -> None:
    # ζ = 0.5: imposing ζ = 1 leaves far more than the noise, and the free law is kept.
    result = taskrec.recognize(_talos(), _noisy(_neck_motion(16.0, 4.0), 1e-3, 1))
    task = next(t for t in result.tasks if t.moving)
    assert task.estimate == "pd"
    assert task.damping_ratio == pytest.approx(0.5, rel=0.05)


def test_the_table_and_the_report_show_a_pd_task_s_gains(capsys: pytest.CaptureFixture) -> None:
    motion = _neck_motion(16.0, 4.0)
    result = taskrec.recognize(_talos(), motion)
    task = next(t for t in result.tasks if t.moving)
    assert task.stiffness is not None and task.damping is not None
    law = f"Kp {task.stiffness:.4g} Kd {task.damping:.4g} ζ 0.50"
    assert task.pd_text() == law
    print_result(result)
    row = next(line for line in capsys.readouterr().out.splitlines() if "posture:neck" in line)
    assert row.endswith(f"({law})")
    assert f"pd ({law})" in build_report(_talos(), result, motion)
