"""Measures of an execution: speed-profile events, interpolation, drift and limits."""

from __future__ import annotations

import numpy as np
import pytest

from taskrec.human.evaluation import frame_drift, interpolate_path, speed_events, within_limits
from taskrec.motion import Motion
from taskrec.robot import Robot


def test_speed_events_find_onset_and_peak() -> None:
    t = np.linspace(0.0, 1.0, 1001)
    speed = np.clip(np.sin(np.pi * (t - 0.2) / 0.6), 0.0, None) * ((t > 0.2) & (t < 0.8))
    onset, peak = speed_events(t, speed, 0.1)
    assert peak == pytest.approx(0.5, abs=1e-3)
    assert onset == pytest.approx(0.2 + 0.6 * np.arcsin(0.1) / np.pi, abs=1e-3)


def test_interpolate_path_is_exact_on_a_line() -> None:
    t = np.array([0.0, 1.0, 2.0])
    direction = [1.0, -2.0, 0.5]
    at = np.array([0.5, 1.25])
    moved = interpolate_path(t, np.outer(t, direction), at)
    np.testing.assert_allclose(moved, np.outer(at, direction), atol=1e-15)


def test_a_still_robot_does_not_drift_and_a_joint_past_its_limit_is_seen(talos: Robot) -> None:
    q = talos.posture()
    still = Motion(np.array([0.0, 0.1]), np.array([q, q]), talos.name, talos.joint_names)
    assert frame_drift(talos, still, "left_foot") == 0.0
    assert within_limits(talos, still)
    bent = q.copy()
    bent[talos.model.joints[talos.joint_id("arm_right_2_joint")].idx_q] = 10.0  # rad
    assert not within_limits(
        talos, Motion(still.t, np.array([q, bent]), talos.name, talos.joint_names)
    )
