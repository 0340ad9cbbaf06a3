"""Replay of a recognized stack (:mod:`taskrec.recognition.replay`)."""

from __future__ import annotations

import numpy as np
import pytest
from _recognition_cases import look_alike_motions

import taskrec
from taskrec.motion import Motion


@pytest.fixture(scope="module")
def look_alike(talos: taskrec.Robot) -> dict[str, Motion]:
    return look_alike_motions(talos)


def test_replay_re_executes_the_recognized_stack(
    talos: taskrec.Robot, look_alike: dict[str, Motion]
) -> None:
    motion = look_alike["task"]
    report = taskrec.replay(talos, taskrec.recognize(talos, motion), motion)
    assert report.joint_rms < 1e-3 and report.base_rms < 1e-3
    assert set(report.task_rms) == {"position:right_hand", "position:left_hand"}
    assert max(report.task_rms.values()) < 1e-3
    assert np.array_equal(report.motion.t, motion.t)


def test_replay_of_a_wrong_stack_does_not_reproduce_the_motion(
    talos: taskrec.Robot, look_alike: dict[str, Motion]
) -> None:
    motion = look_alike["task"]
    right = taskrec.replay(talos, taskrec.recognize(talos, motion), motion)
    wrong = taskrec.recognize(talos, look_alike["no_task"])  # the right hand only
    report = taskrec.replay(talos, wrong, motion)
    assert report.joint_rms > 20 * right.joint_rms
