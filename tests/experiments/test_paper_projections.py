"""Projections of the paper's motions (:mod:`taskrec.experiments.paper.projections`): when joints
reach a position limit, and the selection order of recognized tasks."""

from __future__ import annotations

from types import SimpleNamespace
from typing import cast

import numpy as np
import pytest

from taskrec.experiments.paper.projections import limit_arrivals, selection_order
from taskrec.motion import Motion
from taskrec.recognition.result import RecognitionResult
from taskrec.robot import Robot, position_limits


def test_a_joint_reaching_its_limit_is_reported_with_the_time_from_the_start(
    talos: Robot,
) -> None:
    _, upper = position_limits(talos.model)
    q0 = talos.posture("half_sitting")
    joint = talos.model.joints[talos.model.getJointId("torso_2_joint")]
    q = np.repeat(q0[None], 5, axis=0)
    q[:, joint.idx_q] = np.linspace(q0[joint.idx_q], upper[joint.idx_q], 5)
    q[4, joint.idx_q] = upper[joint.idx_q]
    t = 10.0 + 0.01 * np.arange(5)  # the motion's own clock need not start at 0
    arrivals = limit_arrivals(talos, Motion(t, q, talos.name, talos.joint_names))
    assert "torso_2_joint" in arrivals
    assert arrivals["torso_2_joint"] == pytest.approx(0.04)
    # Nothing arrives in a still motion, not even the grippers that sit on a limit throughout.
    q_still = np.repeat(q0[None], 5, axis=0)
    assert limit_arrivals(talos, Motion(t, q_still, talos.name, talos.joint_names)) == {}


def test_selection_order_sorts_by_when_the_selection_loop_pushed_each_task() -> None:
    tasks = [SimpleNamespace(name=n, selected=k) for n, k in (("a", 2), ("b", 0), ("c", 1))]
    result = cast(RecognitionResult, SimpleNamespace(tasks=tasks))
    assert [task.name for task in selection_order(result)] == ["b", "c", "a"]
