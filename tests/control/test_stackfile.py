"""Stack files: what they build, and the one-line errors of bad ones."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from taskrec.control.stackfile import load_stack_file, scenario_from_dict
from taskrec.errors import StackFileError
from taskrec.tasks import GazeTask, OrientationTask, PoseTask, PositionTask

BASE = {
    "robot": "talos",
    "dt": 0.01,
    "duration": 1.0,
    "contacts": ["left_foot", "right_foot"],
}


def scenario(*tasks, **top):
    return scenario_from_dict({**BASE, **top, "tasks": list(tasks)})


def test_contacts_come_first_as_pose_tasks_at_their_initial_placement() -> None:
    sc = scenario({"kind": "com", "dims": [0, 1], "gain": 1.0})
    first, second, third = sc.stack.tasks
    assert isinstance(first, PoseTask) and first.name == "contact:left_foot"
    assert isinstance(second, PoseTask) and second.name == "contact:right_foot"
    data = sc.robot.compute_kinematics(sc.q0)
    np.testing.assert_allclose(first.error(sc.robot, data), 0.0, atol=1e-12)
    np.testing.assert_allclose(third.error(sc.robot, data), 0.0, atol=1e-12)  # a hold


def test_offsets_are_relative_to_the_initial_value_and_targets_absolute() -> None:
    sc = scenario(
        {
            "name": "rh",
            "kind": "position",
            "frames": ["right_hand"],
            "gain": 2,
            "offset": [0.1, 0, 0],
        },
        {
            "name": "lh",
            "kind": "position",
            "frames": ["left_hand"],
            "gain": 2,
            "target": [0.3, 0.4, 0.9],
        },
        {"name": "or", "kind": "orientation", "frames": ["head"], "gain": 1, "offset": [0, 0, 0.2]},
        {"name": "gz", "kind": "gaze", "frames": ["head"], "gain": 1, "point": [2, 0, 1.6]},
    )
    data = sc.robot.compute_kinematics(sc.q0)
    rh, lh, ori, gaze = (sc.stack[n] for n in ("rh", "lh", "or", "gz"))
    np.testing.assert_allclose(rh.error(sc.robot, data), [-0.1, 0, 0], atol=1e-12)
    np.testing.assert_allclose(lh.target, [0.3, 0.4, 0.9])
    assert isinstance(ori, OrientationTask) and isinstance(gaze, GazeTask)
    head = data.oMf[sc.robot.frame_id("head")].rotation
    np.testing.assert_allclose(ori.target, pin.exp3(np.array([0, 0, 0.2])) @ head, atol=1e-12)
    assert isinstance(rh, PositionTask) and rh.spec()["target"] == rh.target.tolist()


def test_shipped_examples_load(tmp_path: Path) -> None:
    from taskrec.control.examples import example_stack

    for name in ("paper_reach_no_task.yaml", "paper_reach_task.yaml", "paper_scale_test.yaml"):
        sc = load_stack_file(example_stack(name))
        assert sc.robot.name == "talos" and len(sc.stack) >= 3


def test_json_stack_files_work_too(tmp_path: Path) -> None:
    path = tmp_path / "s.json"
    path.write_text(json.dumps({**BASE, "tasks": [{"kind": "com", "gain": 1}]}))
    assert len(load_stack_file(path).stack) == 3


BAD = [
    ("robot: talos\ntasks: [\n", "invalid YAML at line"),
    ("- just\n- a list\n", "must be a mapping"),
    ("duration: 1\ntasks: []\n", "non-empty list"),
    ("tasks: [{kind: com, gain: 1}]\n", "missing 'duration'"),
    ("robot: asimo\nduration: 1\ntasks: [{kind: com, gain: 1}]\n", "unknown robot 'asimo'"),
    ("duration: -1\ntasks: [{kind: com, gain: 1}]\n", "'duration' must be a positive"),
    ("duration: 1\ndt: 2\ntasks: [{kind: com, gain: 1}]\n", "shorter than one step"),
    ("duration: 1\nspeed: 3\ntasks: [{kind: com, gain: 1}]\n", "unknown key(s): speed"),
    ("duration: 1\ntasks: [{kind: jump, gain: 1}]\n", "unknown kind 'jump'"),
    ("duration: 1\ntasks: [{kind: com}]\n", "missing 'gain'"),
    ("duration: 1\ntasks: [{kind: com, gain: -2}]\n", "gain must be finite and >= 0"),
    ("duration: 1\ntasks: [{kind: com, gain: 1, dims: [5]}]\n", "dims must be"),
    ("duration: 1\ntasks: [{kind: com, gain: 1, target: [1, 2, 3, 4]}]\n", "must have 3 values"),
    ("duration: 1\ntasks: [{kind: position, frames: [left_hnad], gain: 1}]\n", "unknown frame"),
    ("duration: 1\ntasks: [{kind: position, gain: 1}]\n", "needs 'frames' with 1"),
    ("duration: 1\ntasks: [{kind: position, frames: [head], gain: 1, frame: x}]\n", "unknown key"),
    ("duration: 1\ntasks: [{kind: gaze, frames: [head], gain: 1}]\n", "needs 'point"),
    ("duration: 1\ntasks: [{kind: posture, joints: [elbow], gain: 1}]\n", "unknown joint 'elbow'"),
    (
        "duration: 1\ntasks: [{kind: orientation, frames: [head], gain: 1,"
        " target: [[2,0,0],[0,1,0],[0,0,1]]}]\n",
        "not a rotation",
    ),
    (
        "duration: 1\ncontacts: [left_foot, left_foot]\ntasks: [{kind: com, gain: 1}]\n",
        "already has a task",
    ),
    ("duration: 1\nnoise: {joints: -1}\ntasks: [{kind: com, gain: 1}]\n", "noise 'joints'"),
    ("duration: 1\ntasks: [{kind: com, gain: 1, target: [.nan, 0, 0]}]\n", "NaN"),
    ("duration: 1\ntasks: [{kind: com, gain: 1, dims: [2, 0], target: [1, 0.2]}]\n", "increasing"),
    ("duration: 1\ntasks: [{kind: [position], gain: 1}]\n", "unknown kind"),
    ("duration: 1\ntasks: [{kind: com, gain: 1, 1: 2, foo: 3}]\n", "unknown key(s) 1, foo"),
    ("duration: 1\nposture: [a]\ntasks: [{kind: com, gain: 1}]\n", "given by name"),
    ("duration: 1\ntasks: [{kind: posture, joints: [1], gain: 1}]\n", "must be a string"),
    ("duration: 1\ntasks: [{kind: posture, joints: [universe], gain: 1}]\n", "unknown joint"),
    ("duration: 1\nnoise: {seed: -1}\ntasks: [{kind: com, gain: 1}]\n", "'seed' must be"),
    ("duration: 1\nnoise: {seed: 1.5}\ntasks: [{kind: com, gain: 1}]\n", "'seed' must be"),
    ("duration: 1\ndt: 0.01\ntasks: [{kind: com, gain: 150}]\n", "gain x dt"),
    (
        "duration: 1\ntasks: [{kind: gaze, frames: [head], gain: 1, point: [-3, 0, 1.6]}]\n",
        "behind",
    ),
    ("duration: 1\nrobot: {a: 1}\ntasks: [{kind: com, gain: 1}]\n", "'robot' must be"),
    ("[" * 3000 + "]" * 3000, "nested too deeply"),
]


@pytest.mark.parametrize(("text", "fragment"), BAD)
def test_bad_stack_files_give_one_line_naming_the_problem(
    tmp_path: Path, text: str, fragment: str
) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(StackFileError) as info:
        load_stack_file(path)
    message = str(info.value)
    assert fragment in message
    assert message.startswith(str(path))
    assert "\n" not in message


def test_dims_keep_their_order_with_the_target(tmp_path: Path) -> None:
    sc = scenario({"name": "c", "kind": "com", "dims": [0, 2], "gain": 1, "target": [0.2, 1.0]})
    data = sc.robot.compute_kinematics(sc.q0)
    com = data.com[0]
    np.testing.assert_allclose(sc.stack["c"].error(sc.robot, data), [com[0] - 0.2, com[2] - 1.0])


def test_coarse_dt_gets_a_contact_gain_the_loop_can_follow() -> None:
    sc = scenario({"kind": "com", "gain": 1}, dt=0.05, duration=2.0)
    assert sc.stack.tasks[0].gain * sc.dt <= 0.5


def test_a_relative_urdf_path_is_taken_from_the_stack_files_folder(tmp_path: Path) -> None:
    import shutil

    from taskrec.robots import robots_directory

    (tmp_path / "sub").mkdir()
    shutil.copy(robots_directory() / "ur_description/urdf/ur5_robot.urdf", tmp_path / "sub")
    stack = tmp_path / "sub" / "arm.yaml"
    stack.write_text(
        "robot: ur5_robot.urdf\nduration: 1\n"
        "tasks: [{kind: position, frames: [tool0], gain: 1, offset: [0, 0, 0.05]}]\n"
    )
    assert load_stack_file(stack).robot.nv == 12


def test_a_rotation_given_to_four_decimals_is_accepted_and_made_exact() -> None:
    c = 0.7071
    sc = scenario(
        {
            "name": "o",
            "kind": "orientation",
            "frames": ["head"],
            "gain": 1,
            "target": [[c, -c, 0], [c, c, 0], [0, 0, 1]],
        }
    )
    rot = sc.stack["o"].target
    np.testing.assert_allclose(rot.T @ rot, np.eye(3), atol=1e-12)


def test_missing_and_empty_stack_files(tmp_path: Path) -> None:
    with pytest.raises(StackFileError, match="not found"):
        load_stack_file(tmp_path / "none.yaml")
    empty = tmp_path / "empty.yaml"
    empty.write_text("")
    with pytest.raises(StackFileError, match="must be a mapping"):
        load_stack_file(empty)
