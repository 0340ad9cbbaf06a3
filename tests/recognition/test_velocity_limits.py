"""A joint braked by its velocity limit is a prior constraint where it is, not a task."""

from __future__ import annotations

import numpy as np
import pytest

import taskrec
from taskrec.control.controller import SolverSettings
from taskrec.control.simulate import simulate
from taskrec.experiments.scenario_checks import build_stack
from taskrec.recognition.observation import velocity_limit_samples
from taskrec.velocity import joint_velocities

GAIN = 6.0


def _saturated_neck() -> taskrec.Motion:
    """The neck driven 0.6 rad with gain 6 1/s under our SoT with velocity limits on: it
    starts at 3.6 rad/s, above the head joints' limit, so they run at it first."""
    robot = taskrec.load_robot("talos")
    q0 = robot.posture()
    entry = {"name": "posture:neck", "kind": "posture", "joints": ["head_1_joint", "head_2_joint"]}
    entries = [entry | {"gain": GAIN, "offset": [0.6, -0.4]}]
    stack = build_stack(robot, entries, q0, 0.005)
    stack.settings = SolverSettings(velocity_limits=True)
    return simulate(robot, q0, stack, 0.005, 3.0)


def test_the_saturated_samples_are_flagged() -> None:
    robot = taskrec.load_robot("talos")
    motion = _saturated_neck()
    flags = velocity_limit_samples(robot, joint_velocities(robot, motion))
    assert set(flags) >= {"head_1_joint"}
    assert 0 < int(flags["head_1_joint"].sum()) < len(motion) // 2


def test_a_joint_faster_than_its_limit_is_not_saturated() -> None:
    """The same neck task without the velocity clamp runs the head joints above their limit:
    no bound was enforced, so no sample is a constraint."""
    robot = taskrec.load_robot("talos")
    q0 = robot.posture()
    entry = {"name": "posture:neck", "kind": "posture", "joints": ["head_1_joint", "head_2_joint"]}
    stack = build_stack(robot, [entry | {"gain": GAIN, "offset": [0.6, -0.4]}], q0, 0.005)
    motion = simulate(robot, q0, stack, 0.005, 3.0)
    velocity = joint_velocities(robot, motion)
    iv = robot.model.joints[robot.joint_id("head_1_joint")].idx_v
    assert np.max(np.abs(velocity.v[:, iv])) > 1.2 * robot.model.velocityLimit[iv]
    assert "head_1_joint" not in velocity_limit_samples(robot, velocity)


def test_the_gain_is_found_beside_the_saturation() -> None:
    robot = taskrec.load_robot("talos")
    limit = robot.model.velocityLimit[robot.model.joints[robot.joint_id("head_1_joint")].idx_v]
    assert GAIN * 0.6 > limit  # the scenario does saturate
    result = taskrec.recognize(robot, _saturated_neck())
    moving = [t for t in result.tasks if t.moving]
    assert [t.name for t in moving] == ["posture:neck"]
    assert moving[0].gain == pytest.approx(GAIN, rel=0.02)
    assert "head_1_joint" in result.info["saturated_joints"]
    assert np.asarray(moving[0].target) == pytest.approx(
        robot.posture()[
            [robot.model.joints[robot.joint_id(n)].idx_q for n in ("head_1_joint", "head_2_joint")]
        ]
        + [0.6, -0.4],
        abs=2e-3,
    )
