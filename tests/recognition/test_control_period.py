"""Gains at the controller's period: a motion controlled at 1 ms and logged at 5 ms."""

from __future__ import annotations

import numpy as np
import pytest

import taskrec
from taskrec.control.controller import StackOfTasks
from taskrec.control.simulate import simulate
from taskrec.control.stackfile import contact_tasks
from taskrec.models.exponential import continuous_rate, discrete_gain, gain_at_period
from taskrec.motion import Motion
from taskrec.recognition.result import load_result
from taskrec.recognition.settings import RecognitionSettings, settings_from_dict
from taskrec.robot import Robot
from taskrec.tasks import PositionTask

GAIN, CONTROL, LOG = 2.0, 0.001, 0.005


def test_gain_and_rate_conversions_invert_each_other() -> None:
    rate = continuous_rate(GAIN, CONTROL)
    assert rate is not None and rate == pytest.approx(-np.log(1 - GAIN * CONTROL) / CONTROL)
    assert discrete_gain(rate, CONTROL) == pytest.approx(GAIN, rel=1e-12)
    logged = gain_at_period(GAIN, CONTROL, LOG)
    assert logged < GAIN  # one 5 ms sample decays by less than five 1 ms steps at that gain
    assert gain_at_period(logged, LOG, CONTROL) == pytest.approx(GAIN, rel=1e-12)
    assert continuous_rate(300.0, LOG) is None and gain_at_period(300.0, LOG, CONTROL) == 300.0


@pytest.fixture(scope="module")
def logged_reach(talos: Robot) -> Motion:
    """The right hand driven at GAIN by a 1 kHz controller, recorded every 5 ms."""
    q0 = talos.posture()
    data = talos.compute_kinematics(q0, talos.model.createData())
    stack = StackOfTasks(talos, contact_tasks(talos, data, ["left_foot", "right_foot"], 50.0))
    start = data.oMf[talos.frame_id("right_hand")].translation
    stack.push(PositionTask(talos, "right_hand", start + np.array([0.15, 0.0, 0.1]), GAIN))
    full = simulate(talos, q0, stack, CONTROL, 2.0)
    step = round(LOG / CONTROL)
    return Motion(full.t[::step], full.q[::step], full.robot, full.joint_names)


def _hand(result: taskrec.RecognitionResult) -> taskrec.RecognizedTask:
    return next(t for t in result.tasks if t.name == "position:right_hand")


def test_gains_are_reported_at_the_control_period_given(talos: Robot, logged_reach, tmp_path):
    default = _hand(taskrec.recognize(talos, logged_reach))
    settings = RecognitionSettings(control_period=CONTROL)
    result = taskrec.recognize(talos, logged_reach, settings=settings)
    hand = _hand(result)
    assert default.gain is not None and hand.gain is not None
    assert abs(default.gain / GAIN - 1) > 3e-3  # at the 5 ms sampling period: biased
    assert hand.gain == pytest.approx(GAIN, rel=1e-3)
    assert hand.rate == pytest.approx(default.rate)  # the continuous rate does not change
    path = tmp_path / "r.json"
    path.write_text(result.to_json())
    again = load_result(path)
    assert again.settings is not None and again.settings.control_period == CONTROL
    # Replayed at the motion's 5 ms, the gains are converted back: the same replay as default.
    replayed = taskrec.replay(talos, again, logged_reach)
    plain = taskrec.replay(talos, taskrec.recognize(talos, logged_reach), logged_reach)
    assert replayed.joint_rms == pytest.approx(plain.joint_rms, rel=1e-3, abs=1e-7)


def test_control_period_is_checked_in_settings_files() -> None:
    assert settings_from_dict({"control_period": 0.001}, "s.yaml").control_period == 0.001
    assert settings_from_dict({"control_period": None}, "s.yaml").control_period is None
    with pytest.raises(taskrec.SettingsError, match="control_period"):
        settings_from_dict({"control_period": 0.0}, "s.yaml")
