"""Our SoT run under other settings (:mod:`taskrec.experiments.controller_variants`)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from taskrec.control.simulate import simulate, task_errors
from taskrec.errors import TaskrecError
from taskrec.experiments.controller_variants import (
    ControllerVariant,
    continuous_rate,
    logged_gain,
    simulate_variant,
    subsample,
)
from taskrec.experiments.scenario_checks import build_stack, task_conditioning
from taskrec.experiments.scenarios import POSTURE, RandomScenario
from taskrec.robot import Robot

DURATION = 0.3


def _scenario(robot: Robot, entries: list[dict[str, Any]]) -> RandomScenario:
    """A hand-made scenario (no draw): ``entries`` below both feet, 5 ms, 0.3 s."""
    q0 = robot.posture(POSTURE)
    motion = simulate(robot, q0, build_stack(robot, entries, q0, 0.005), 0.005, DURATION)
    return RandomScenario(
        entries=entries,
        holds=[False] * len(entries),
        targets=[],
        q0=q0,
        dt=0.005,
        duration=DURATION,
        motion=motion,
    )


HAND = {
    "name": "position:right_hand",
    "kind": "position",
    "frames": ["right_hand"],
    "gain": 5.0,
    "offset": [0.05, -0.03, 0.04],
}
ELBOW_JOINT = {
    "name": "posture:arm_right_4_joint",
    "kind": "posture",
    "joints": ["arm_right_4_joint"],
    "gain": 8.0,
    "offset": [-0.2],
}


def test_the_default_variant_reproduces_the_scenario(talos: Robot) -> None:
    scenario = _scenario(talos, [HAND])
    variant = ControllerVariant()
    assert variant.is_default
    motion = simulate_variant(talos, scenario, variant)
    np.testing.assert_array_equal(motion.q, scenario.motion.q)
    np.testing.assert_array_equal(motion.t, scenario.motion.t)


def test_a_fast_loop_is_subsampled_to_the_log_period(talos: Robot) -> None:
    scenario = _scenario(talos, [HAND])
    variant = ControllerVariant(control_period=0.001, log_period=0.005)
    assert variant.periods(scenario.dt) == (0.001, 0.005, 5)
    motion = simulate_variant(talos, scenario, variant)
    fine = simulate(talos, scenario.q0, scenario.build_stack(talos, dt=0.001), 0.001, DURATION)
    assert len(fine.t) == 301 and len(motion.t) == 61
    np.testing.assert_array_equal(motion.q, fine.q[::5])
    np.testing.assert_allclose(motion.t, np.arange(61) * 0.005, atol=1e-12)
    # the fast loop is not the 5 ms one: the hand converges faster per logged sample
    assert np.abs(motion.q - scenario.motion.q).max() > 1e-5


def test_the_gain_at_the_log_period_is_the_one_the_errors_show(talos: Robot) -> None:
    """A posture row alone below the feet: its error is multiplied by ``1 - g_log · dt_log``
    per logged sample, with ``g_log`` from :func:`logged_gain`, not by ``1 - λ · dt_log``."""
    scenario = _scenario(talos, [ELBOW_JOINT])
    motion = simulate_variant(
        talos, scenario, ControllerVariant(control_period=0.001, log_period=0.005)
    )
    stack = scenario.build_stack(talos, dt=0.001)
    error = task_errors(talos, motion, stack)["posture:arm_right_4_joint"][:, 0]
    ratio = error[1:] / error[:-1]
    expected = 1.0 - logged_gain(8.0, 0.001, 0.005) * 0.005
    np.testing.assert_allclose(ratio, expected, rtol=1e-9)
    assert 1.0 - logged_gain(8.0, 0.001, 0.005) / 8.0 > 0.01  # λ itself would be 1.6 % off
    assert logged_gain(8.0, 0.005, 0.005) == 8.0
    rate = continuous_rate(8.0, 0.001)
    assert continuous_rate(logged_gain(8.0, 0.001, 0.005), 0.005) == pytest.approx(rate)


def test_damping_changes_the_motion_only_below_the_threshold(talos: Robot) -> None:
    scenario = _scenario(talos, [HAND, ELBOW_JOINT])
    stack = scenario.build_stack(talos)
    smallest = min(task_conditioning(talos, stack, scenario.motion, stride=1).values())
    assert smallest > 0.1  # nothing below the default threshold: damping has no effect
    exact = simulate_variant(talos, scenario, ControllerVariant(damping=0.0))
    damped = simulate_variant(talos, scenario, ControllerVariant(damping=0.2))
    np.testing.assert_allclose(damped.q, exact.q, rtol=0, atol=1e-12)
    above = ControllerVariant(damping=0.2, damping_threshold=2.0 * smallest + 1.0)
    assert np.abs(simulate_variant(talos, scenario, above).q - exact.q).max() > 1e-4


def test_bad_variants_are_refused(talos: Robot) -> None:
    with pytest.raises(TaskrecError, match="damping"):
        ControllerVariant(damping=-0.1)
    with pytest.raises(TaskrecError, match="control_period"):
        ControllerVariant(control_period=0.0)
    with pytest.raises(TaskrecError, match="whole multiple"):
        ControllerVariant(control_period=0.002, log_period=0.005).periods(0.005)
    scenario = _scenario(talos, [HAND])
    with pytest.raises(TaskrecError, match=">= 1"):
        subsample(scenario.motion, 0)


def test_draws_reaching_a_joint_limit_can_be_kept() -> None:
    from taskrec.experiments.scenarios import random_scenario, scenario_rng
    from taskrec.robot import limit_margin
    from taskrec.robots import load_robot

    robot = load_robot("talos")
    rejected = random_scenario(robot, scenario_rng(0, 2))  # dev: its first draws hit limits
    assert rejected.rejections.get("joint limit", 0) >= 1
    kept = random_scenario(robot, scenario_rng(0, 2), keep_limits=True)
    assert kept.attempts < rejected.attempts
    assert "joint limit" not in kept.rejections
    assert limit_margin(robot.model, kept.motion.q) < 0.01


def test_a_variant_can_clamp_velocities() -> None:
    variant = ControllerVariant(velocity_limits=True)
    assert variant.settings().velocity_limits
    assert not variant.is_default
    assert "velocity limits on" in variant.describe(0.005)
