"""A joint that a position limit stops (TSID's viable bounds stop it within a control step, a
hair short of the limit): flagged at the limit at σ = 0, and its stop found at full rate, while
a joint that drifts slowly onto its limit is stopped by nothing."""

from __future__ import annotations

import numpy as np
import pytest

import taskrec
from taskrec.motion import Motion
from taskrec.recognition.observation import observe
from taskrec.recognition.settings import RecognitionSettings

DT, DURATION = 0.005, 2.0
#: When the arm reaches its limit [s], at 0.47 rad/s, and how far short of it it stops [rad].
ARRIVAL, SHORT = 0.6, 4.5e-8


def _stopped_arm(robot: taskrec.Robot) -> Motion:
    """Talos at rest but for ``arm_left_2_joint``, which runs onto its lower limit at 0.47
    rad/s, stops ``SHORT`` of it at ``ARRIVAL`` and leaves it slowly; and the left gripper, which
    leaves its upper limit at 1 mrad/s and drifts back onto it."""
    model, t = robot.model, np.arange(0.0, DURATION, DT)
    q = np.tile(robot.posture(), (len(t), 1))
    arm = model.joints[model.getJointId("arm_left_2_joint")].idx_q
    low = model.lowerPositionLimit[arm]
    q[:, arm] = low + SHORT + np.where(t < ARRIVAL, 0.47 * (ARRIVAL - t), 0.01 * (t - ARRIVAL))
    grip = model.joints[model.getJointId("gripper_left_joint")].idx_q
    q[:, grip] = model.upperPositionLimit[grip] - 1e-3 * np.minimum(t, np.abs(1.6 - t))
    return Motion(t, q, "talos", robot.joint_names)


def test_a_joint_stopped_a_hair_short_of_its_limit_is_at_it(talos: taskrec.Robot) -> None:
    observed = observe(talos, _stopped_arm(talos), RecognitionSettings())
    assert "arm_left_2_joint" in observed.at_limit
    assert observed.stops == pytest.approx([ARRIVAL - DT], abs=1e-9)  # one sample before


def test_without_the_resolution_the_stop_is_not_seen(talos: taskrec.Robot) -> None:
    """And at σ = 0 the gripper's drift of 50 µrad per decision step is motion."""
    observed = observe(talos, _stopped_arm(talos), RecognitionSettings(resolution=0.0))
    assert "arm_left_2_joint" not in observed.at_limit
    assert observed.stops == pytest.approx([1.6 - DT], abs=1e-9)
