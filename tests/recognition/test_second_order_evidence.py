"""A second-order motion with motion left that no candidate explains (an inverse-dynamics
controller's slow posture regularizer): recognized as the second-order tasks that have
evidence, partial, rather than as a complete stack of invented first-order tasks."""

from __future__ import annotations

import numpy as np
import pytest

import taskrec
from taskrec.motion import Motion
from taskrec.recognition.selection import NO_EVIDENCE

DT, DURATION = 0.005, 3.0
#: The neck's critically damped PD task: natural frequency [1/s] and joint offsets [rad].
RATE, OFFSET = 4.0, np.array([0.3, -0.2])
#: A slow drift of the left arm's first joint [rad], that no candidate's law describes.
DRIFT, DRIFT_PERIOD = 0.08, 6.0


def _motion(robot: taskrec.Robot) -> Motion:
    """The neck reaching its offset as ``e(t) = e_0 (1 + λ t) e^{-λ t}`` (a PD law from rest,
    Kp = λ², Kd = 2λ), the left arm's first joint drifting as a slow sine, all else still."""
    t = np.arange(0.0, DURATION + DT / 2, DT)
    q = np.tile(robot.posture("half_sitting"), (len(t), 1))
    neck = [
        robot.model.joints[robot.model.getJointId(n)].idx_q
        for n in ("head_1_joint", "head_2_joint")
    ]
    shape = 1.0 - (1.0 + RATE * t) * np.exp(-RATE * t)  # from 0 to 1
    q[:, neck] += shape[:, None] * OFFSET
    arm = robot.model.joints[robot.model.getJointId("arm_left_1_joint")].idx_q
    q[:, arm] += DRIFT * np.sin(2.0 * np.pi * t / DRIFT_PERIOD)
    return Motion(t, q, robot.name, robot.joint_names)


@pytest.fixture(scope="module")
def result(talos: taskrec.Robot) -> taskrec.RecognitionResult:
    return taskrec.recognize(talos, _motion(talos))


def test_the_neck_is_found_second_order(result: taskrec.RecognitionResult) -> None:
    neck = result.task("posture:neck")
    assert neck.moving and neck.estimate == "pd"
    assert neck.rate == pytest.approx(RATE, rel=0.01)
    assert neck.damping_ratio == pytest.approx(1.0, abs=0.01)


def test_the_drift_is_left_unexplained_not_read_as_tasks(
    result: taskrec.RecognitionResult,
) -> None:
    assert [t.name for t in result.moving] == ["posture:neck"]
    assert not result.complete
    assert result.stop["criterion"] == NO_EVIDENCE
    assert result.stop["value"] > result.stop["threshold"]
