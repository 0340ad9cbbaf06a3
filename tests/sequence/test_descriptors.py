"""Segment descriptors: where a replayed recognized stack takes the frames."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from taskrec.motion import Motion
from taskrec.recognition.result import RecognitionResult, RecognizedTask
from taskrec.robot import Robot
from taskrec.sequence.descriptors import segment_descriptors
from taskrec.sequence.segments import Segment


def test_descriptors_replay_a_stack_whose_fitted_gain_the_loop_cannot_run(talos: Robot) -> None:
    """A noisy fit can give a gain x dt >= 1 (a com gain of 153 1/s at dt = 10 ms); the
    replay caps it instead of refusing, and the hand it moves ends at its target."""
    q0 = talos.posture("half_sitting")
    data = talos.compute_kinematics(q0)
    hand = data.oMf[talos.frame_id("right_hand")].translation
    com = pin.centerOfMass(talos.model, data, q0)
    tasks = [
        RecognizedTask("com", "com", [], [], [0, 1, 2], 153.0, com.tolist(), None, 0.0, True, 1),
        RecognizedTask(
            "position:right_hand",
            "position",
            ["right_hand"],
            [],
            [0, 1, 2],
            20.0,
            (hand + np.array([0.1, 0.0, 0.05])).tolist(),
            None,
            0.0,
            True,
            2,
        ),
    ]
    result = RecognitionResult("talos", ["left_foot", "right_foot"], tasks, [1.0, 0.5, 0.0], {})
    t = np.arange(101) * 0.01
    motion = Motion(t, np.repeat(q0[None], len(t), axis=0), "talos", talos.joint_names)
    x = segment_descriptors(talos, motion, [Segment(0.0, 1.0, result, 0, 100)], ["right_hand"])
    np.testing.assert_allclose(x[0], [0.1, 0.0, 0.05], atol=2e-3)
