"""Replay goes on where a task's error is undefined (:mod:`taskrec.recognition.replay_run`)."""

from __future__ import annotations

import json

import numpy as np
import pinocchio as pin
import pytest

from taskrec.control.controller import StackOfTasks
from taskrec.control.stackfile import scenario_from_dict
from taskrec.errors import TaskSpecError
from taskrec.motion import Motion
from taskrec.recognition.replay import replay, replay_stack
from taskrec.recognition.replay_run import Phase, run_phases
from taskrec.recognition.result import RecognitionResult, RecognizedTask
from taskrec.robot import Robot
from taskrec.tasks.posture import PostureTask

FEET = ["left_foot", "right_foot"]
DT, DURATION = 0.01, 2.0


@pytest.fixture(scope="module")
def head_forward(talos: Robot) -> tuple[Motion, list[float], np.ndarray]:
    """The head driven 25 cm forward and 10 cm down (feet fixed): the motion, the head task's
    target and the head's path [m], shape ``(T, 3)``."""
    content = {
        "robot": "talos",
        "posture": "half_sitting",
        "dt": DT,
        "duration": DURATION,
        "contacts": FEET,
        "tasks": [
            {
                "name": "position:head",
                "kind": "position",
                "frames": ["head"],
                "gain": 2.0,
                "offset": [0.25, 0.0, -0.1],
            }
        ],
    }
    scenario = scenario_from_dict(content)
    motion = scenario.simulate()
    target = scenario.stack.tasks[-1].spec()["target"]
    data = talos.model.createData()
    frame = talos.frame_id("head")
    path = []
    for q in motion.q:
        talos.compute_kinematics(q, data)
        path.append(data.oMf[frame].translation.copy())
    return motion, target, np.array(path)


def _result(target: list[float], point: list[float]) -> RecognitionResult:
    """The head's position task, then a gaze of the head at ``point`` below it."""
    common = {"frames": ["head"], "joints": [], "score": 1e-6, "moving": True}
    head = RecognizedTask(
        name="position:head",
        kind="position",
        dims=[0, 1, 2],
        gain=2.0,
        target=target,
        point=None,
        priority=1,
        **common,
    )
    gaze = RecognizedTask(
        name="gaze:head",
        kind="gaze",
        dims=[],
        gain=1.0,
        target=None,
        point=point,
        priority=2,
        **common,
    )
    return RecognitionResult("talos", FEET, [head, gaze], [], {})


def test_a_gaze_whose_point_the_head_passes_is_left_out_and_the_replay_finishes(
    talos: Robot, head_forward: tuple[Motion, list[float], np.ndarray]
) -> None:
    """The head's path goes through the gazed point: from there on the point is behind the head,
    the gaze is left out, and the head's task above it is replayed as observed."""
    motion, target, path = head_forward
    crossing = 50
    report = replay(talos, _result(target, path[crossing].tolist()), motion)
    assert len(report.motion) == len(motion)
    assert [item.task for item in report.left_out] == ["gaze:head"]
    (left_out,) = report.left_out
    ((start, end),) = left_out.intervals
    # Out from about where the head comes within 1 cm of the point, to the end.
    near = np.flatnonzero(np.linalg.norm(path - path[crossing], axis=1) < 0.011)
    assert motion.t[near[0]] - 0.1 <= start <= motion.t[crossing]
    assert end == pytest.approx(motion.t[-1])
    assert left_out.duration == pytest.approx(end - start)
    assert "behind the frame 'head'" in left_out.reason
    assert report.task_rms["position:head"] < 1e-3
    content = json.loads(json.dumps(report.to_dict()))
    assert content["left_out"][0]["task"] == "gaze:head"


def test_a_gaze_behind_the_head_from_the_start_is_out_all_along(
    talos: Robot, head_forward: tuple[Motion, list[float], np.ndarray]
) -> None:
    """Built all the same for the replay (the recognition's check stays: ``replay_stack`` without
    ``undefined_ok`` refuses it), out for the whole motion, and the rest replays the motion."""
    motion, target, _ = head_forward
    result = _result(target, [-5.0, 0.0, 1.0])  # behind Talos's head, which faces +x
    with pytest.raises(TaskSpecError, match="behind the frame 'head'"):
        replay_stack(talos, result, motion.q[0], DT)
    report = replay(talos, result, motion)
    (left_out,) = report.left_out
    assert left_out.duration == pytest.approx(DURATION)
    assert np.isnan(report.task_rms["gaze:head"])
    assert report.to_dict()["task_rms"]["gaze:head"] is None
    assert report.joint_rms < 1e-6 < 0.01 < report.still_rms


class _Gated(PostureTask):
    """A posture task whose error is undefined while a frame's height is in ``(low, high)`` [m]."""

    def __init__(
        self, robot: Robot, joint: str, target: float, frame: str, low: float, high: float
    ) -> None:
        super().__init__(robot, [joint], [target], 2.0, name="gated")
        self.frame = robot.frame_id(frame)
        self.low, self.high = low, high

    def error(self, robot: Robot, data: pin.Data) -> np.ndarray:
        height = data.oMf[self.frame].translation[2]
        if self.low < height < self.high:
            raise TaskSpecError(f"task '{self.name}': undefined at height {height:.3f} m")
        return super().error(robot, data)


def _heights(robot: Robot, q: np.ndarray, frame: str) -> np.ndarray:
    """The height [m] of ``frame`` at each configuration of ``q`` ``(T, nq)``, shape ``(T,)``."""
    data = robot.model.createData()
    index = robot.frame_id(frame)
    return np.array([robot.compute_kinematics(c, data).oMf[index].translation[2] for c in q])


def test_a_task_is_taken_back_when_its_error_is_defined_again(talos: Robot) -> None:
    """The left arm is raised through a band of heights; the gated task below it (the right
    elbow) stops while the left hand is in the band, then goes on: one stretch left out, at the
    times of the crossing."""
    q0 = talos.posture()
    names = talos.configuration_names()
    lead, led = names.index("arm_left_2_joint"), names.index("arm_right_4_joint")
    drive = PostureTask(talos, ["arm_left_2_joint"], [q0[lead] + 0.6], 3.0, name="drive")
    steps = round(DURATION / DT)
    times = DT * np.arange(steps + 1)
    alone = run_phases(talos, q0, DT, [Phase(steps, lambda q: StackOfTasks(talos, [drive]))], times)
    heights = _heights(talos, alone.q, "left_hand")
    low, high = sorted((heights[30], heights[60]))
    gated = _Gated(talos, "arm_right_4_joint", q0[led] - 0.6, "left_hand", low, high)
    phase = Phase(steps, lambda q: StackOfTasks(talos, [drive, gated]))
    run = run_phases(talos, q0, DT, [phase], times)
    (left_out,) = run.left_out[0]
    assert left_out.task == "gated" and "undefined at height" in left_out.reason
    ((start, end),) = left_out.intervals
    height = _heights(talos, run.q[:-1], "left_hand")
    inside = np.flatnonzero((height > low) & (height < high))
    assert np.all(np.diff(inside) == 1)
    assert start == pytest.approx(times[inside[0]]) and end == pytest.approx(times[inside[-1] + 1])
    moved = np.abs(np.diff(run.q[:, led]))
    assert np.all(moved[inside] < 1e-9)  # left out: nothing drives that joint
    assert moved[inside[0] - 1] > 1e-4 and moved[inside[-1] + 1] > 1e-4  # driven before, after
    assert abs(run.q[-1, led] - (q0[led] - 0.6)) < 0.1


def test_a_gaze_point_beyond_a_task_entrys_range_is_replayed_on_its_ray(
    talos: Robot, head_forward: tuple[Motion, list[float], np.ndarray]
) -> None:
    """Recognition may fit a gazed point millions of metres away (a gazed direction that barely
    changes), which no task entry can hold (±1000 m): the replay brings it along its ray within
    that range and runs it, as close to a gaze 900 m away on that ray as the head's 27 cm
    displacement allows (about 0.27 m / 900 m of direction)."""
    motion, target, path = head_forward
    ahead = np.array([1.0, 0.0, 0.0])  # Talos's head faces +x
    report = replay(talos, _result(target, (path[0] + 3e6 * ahead).tolist()), motion)
    assert report.left_out == [] and len(report.motion) == len(motion)
    near = replay(talos, _result(target, (path[0] + 900.0 * ahead).tolist()), motion)
    assert np.max(np.abs(report.motion.q - near.motion.q)) < 1e-3
    assert report.task_rms["position:head"] < 1e-3
