"""Warnings on what no robot could have run (:mod:`taskrec.recognition.plausibility`)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import taskrec
from taskrec.experiments.random_splines import SplineDraw, spline_motion, spline_rng
from taskrec.motion import Motion
from taskrec.recognition.plausibility import chain_length, plausibility_warnings
from taskrec.recognition.result import RecognizedTask
from taskrec.robot import position_limits

DT = 0.005


def _still(robot: taskrec.Robot, samples: int = 20) -> Motion:
    q = np.tile(robot.posture(), (samples, 1))
    return Motion(np.arange(samples) * DT, q, robot.name, robot.joint_names)


def _position(target: list[float], gain: float = 2.0, score: float = 1e-6) -> RecognizedTask:
    return RecognizedTask(
        name="position:right_hand",
        kind="position",
        frames=["right_hand"],
        joints=[],
        dims=[0, 1, 2],
        gain=gain,
        target=target,
        point=None,
        score=score,
        moving=True,
        priority=1,
    )


@pytest.mark.parametrize("robot_name", ["talos", "g1"])
def test_no_configuration_puts_a_hand_beyond_its_chain(robot_name: str) -> None:
    """The chain's length bounds the hand's distance from the root at any configuration."""
    robot = taskrec.load_robot(robot_name)
    length = chain_length(robot, "right_hand")
    lower, upper = position_limits(robot.model)
    rng = np.random.default_rng(0)
    data = robot.model.createData()
    for _ in range(50):
        q = robot.posture().copy()
        bounded = np.isfinite(lower)
        q[bounded] = rng.uniform(lower[bounded], upper[bounded])
        pin.framesForwardKinematics(robot.model, data, q)
        hand = data.oMf[robot.frame_id("right_hand")].translation
        assert np.linalg.norm(hand - data.oMi[1].translation) <= length + 1e-9
    assert 0.3 < length < 2.0


def test_a_target_out_of_reach_is_named(talos: taskrec.Robot) -> None:
    motion = _still(talos)
    warnings = plausibility_warnings(talos, motion, [_position([0.3, -3.0, 1.0])], DT)
    assert [(w.kind, w.task) for w in warnings] == [("out_of_reach", "position:right_hand")]
    assert "m from the root of its chain" in warnings[0].message
    assert plausibility_warnings(talos, motion, [_position([0.3, -0.4, 0.9])], DT) == []


def test_gains_no_controller_runs_and_fits_worse_than_a_constant(talos: taskrec.Robot) -> None:
    motion = _still(talos)
    near = [0.3, -0.4, 0.9]
    kinds = [w.kind for w in plausibility_warnings(talos, motion, [_position(near, 250.0)], DT)]
    assert kinds == ["gain_out_of_range"]  # 250/s · 5 ms > 1
    negative = plausibility_warnings(talos, motion, [_position(near, -1.0)], DT)
    assert [w.kind for w in negative] == ["gain_out_of_range"]
    worse = plausibility_warnings(talos, motion, [_position(near, score=1.4)], DT)
    assert [w.kind for w in worse] == ["worse_than_constant"]


def test_an_input_beyond_the_joint_limits_is_named(talos: taskrec.Robot) -> None:
    motion = _still(talos)
    index = talos.model.joints[talos.model.getJointId("arm_right_4_joint")].idx_q
    motion.q[5:, index] = position_limits(talos.model)[1][index] + 0.5
    warnings = plausibility_warnings(talos, motion, [], DT)
    assert [w.kind for w in warnings] == ["beyond_limits"]
    assert "arm_right_4_joint by 0.5" in warnings[0].message


def test_recognition_reports_the_warnings(talos: taskrec.Robot) -> None:
    """A recognition of a motion beyond the limits carries the warning in its result and JSON."""
    motion = spline_motion(talos, spline_rng(0, 1), SplineDraw(duration=1.0))
    index = talos.model.joints[talos.model.getJointId("head_1_joint")].idx_q
    motion.q[:, index] = position_limits(talos.model)[1][index] + 0.2
    result = taskrec.recognize(talos, motion)
    assert "beyond_limits" in [w.kind for w in result.warnings]
    back = taskrec.RecognitionResult.from_dict(result.to_dict())
    assert back.warnings == result.warnings
