"""The shipped paper scenarios do what their comments say."""

from __future__ import annotations

import numpy as np

from taskrec.control.examples import example_stack
from taskrec.control.simulate import simulate, task_errors
from taskrec.control.stackfile import load_stack_file
from taskrec.robot import position_limits


def _final_frame_position(scenario, motion, frame: str) -> np.ndarray:
    data = scenario.robot.compute_kinematics(motion.q[-1], scenario.robot.model.createData())
    return data.oMf[scenario.robot.frame_id(frame)].translation.copy()


def test_task_motion_drives_the_left_hand_to_where_the_no_task_motion_dragged_it() -> None:
    no_task = load_stack_file(example_stack("paper_reach_no_task.yaml"))
    with_task = load_stack_file(example_stack("paper_reach_task.yaml"))
    m_no = simulate(no_task.robot, no_task.q0, no_task.stack, no_task.dt, no_task.duration)
    m_task = simulate(
        with_task.robot, with_task.q0, with_task.stack, with_task.dt, with_task.duration
    )
    end_no = _final_frame_position(no_task, m_no, "left_hand")
    np.testing.assert_allclose(with_task.stack["left_hand"].target, end_no, atol=2e-4)
    # The left hand is dragged several centimetres by the chest in the "no task" motion ...
    data0 = no_task.robot.compute_kinematics(no_task.q0, no_task.robot.model.createData())
    start = data0.oMf[no_task.robot.frame_id("left_hand")].translation
    assert np.linalg.norm(end_no - start) > 0.04
    # ... and both motions end with the left hand at the same place: they look alike.
    end_task = _final_frame_position(with_task, m_task, "left_hand")
    assert np.linalg.norm(end_task - end_no) < 2e-3
    # The chest does move, and on both the right hand reaches its target.
    for sc, m in ((no_task, m_no), (with_task, m_task)):
        assert np.linalg.norm(task_errors(sc.robot, m, sc.stack)["right_hand"][-1]) < 1e-3


def test_scale_test_reaches_every_target_within_limits() -> None:
    sc = load_stack_file(example_stack("paper_scale_test.yaml"))
    motion = simulate(sc.robot, sc.q0, sc.stack, sc.dt, sc.duration)
    errors = task_errors(sc.robot, motion, sc.stack)
    for task in sc.stack.tasks:
        initial = max(np.linalg.norm(errors[task.name][0]), 1e-3)
        assert np.linalg.norm(errors[task.name][-1]) < 0.01 * initial, task.name
    lo, hi = position_limits(sc.robot.model)
    assert np.all(motion.q >= lo) and np.all(motion.q <= hi)
