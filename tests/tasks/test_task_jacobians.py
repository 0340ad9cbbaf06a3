"""Every task kind's Jacobian equals the finite-difference derivative of its error.

Differences are taken on the manifold: ``(e(q ⊕ εv) - e(q ⊕ -εv)) / 2ε`` with ``pin.integrate``,
for every tangent direction, on several robots and random configurations.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from _configurations import random_configuration

from taskrec.errors import TaskSpecError
from taskrec.kinematics import along_motion, placements_along
from taskrec.robot import Robot
from taskrec.robots import load_robot
from taskrec.tasks import (
    ComTask,
    DecoupledPoseTask,
    GazeTask,
    OrientationTask,
    PoseTask,
    PositionTask,
    PostureTask,
    RelativePositionInATask,
    RelativePositionTask,
    Task,
)

ROBOTS = ["talos", "romeo", "g1", "icub", "human"]


def make_tasks(robot: Robot, q: np.ndarray, rng: np.random.Generator) -> list[Task]:
    """One task of each kind, with targets near the current value (away from log singularities)."""
    data = robot.compute_kinematics(q, robot.model.createData())
    hand = robot.frame_id("right_hand")
    o_m_hand = data.oMf[hand]
    near = pin.SE3(pin.exp3(rng.normal(scale=0.4, size=3)), rng.normal(scale=0.2, size=3))
    head = data.oMf[robot.frame_id("head")]
    point = head.act(np.array([1.5, rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4)]))
    joints = [robot.joint_names[k] for k in (8, 14)]
    return [
        PositionTask(robot, "right_hand", rng.normal(size=3), 1.0),
        PositionTask(robot, "left_hand", rng.normal(size=2), 1.0, dims=[0, 2]),
        OrientationTask(robot, "right_hand", o_m_hand.rotation @ near.rotation, 1.0),
        PoseTask(robot, "left_foot", data.oMf[robot.frame_id("left_foot")] * near, 1.0),
        DecoupledPoseTask(robot, "right_hand", o_m_hand * near, 1.0),
        ComTask(robot, rng.normal(size=3), 1.0),
        ComTask(robot, rng.normal(size=2), 1.0, dims=[0, 1]),
        RelativePositionTask(robot, "left_hand", "right_hand", rng.normal(size=3), 1.0),
        RelativePositionInATask(robot, "left_hand", "right_hand", rng.normal(size=3), 1.0),
        RelativePositionInATask(robot, "left_foot", "right_hand", rng.normal(size=2), 1.0, [1, 2]),
        GazeTask(robot, "head", point, 1.0),
        PostureTask(robot, joints, rng.normal(size=2), 1.0),
    ]


def numerical_jacobian(robot: Robot, task: Task, q: np.ndarray, eps: float = 1e-6) -> np.ndarray:
    data = robot.model.createData()
    columns = []
    for k in range(robot.nv):
        dv = np.zeros(robot.nv)
        dv[k] = eps
        plus = task.error(robot, robot.compute_kinematics(pin.integrate(robot.model, q, dv), data))
        minus = task.error(
            robot, robot.compute_kinematics(pin.integrate(robot.model, q, -dv), data)
        )
        columns.append((plus - minus) / (2 * eps))
    return np.array(columns).T


@pytest.mark.parametrize("robot_name", ROBOTS)
def test_every_task_jacobian_matches_finite_differences(robot_name: str) -> None:
    robot = load_robot(robot_name)
    rng = np.random.default_rng(abs(hash(robot_name)) % 2**32)
    for _ in range(3):
        q = random_configuration(robot, rng, spread=0.5)
        for task in make_tasks(robot, q, rng):
            data = robot.compute_kinematics(q, robot.model.createData())
            analytic = task.jacobian(robot, data)
            assert analytic.shape == (task.dim, robot.nv), task.name
            assert task.error(robot, data).shape == (task.dim,), task.name
            numeric = numerical_jacobian(robot, task, q)
            scale = max(1.0, np.abs(numeric).max())
            np.testing.assert_allclose(
                analytic, numeric, atol=1e-6 * scale, err_msg=f"{robot_name} {task.name}"
            )


def test_errors_vanish_at_their_own_value(talos: Robot) -> None:
    q = talos.posture()
    data = talos.compute_kinematics(q, talos.model.createData())
    rng = np.random.default_rng(0)
    for task in make_tasks(talos, q, rng):
        if isinstance(task, GazeTask):
            continue  # its target is fixed to 0: tested below
        task.set_target_from_value(task.value(talos, data))
        np.testing.assert_allclose(task.error(talos, data), 0.0, atol=1e-12, err_msg=task.name)


def test_gaze_error_is_image_coordinates_of_the_point(talos: Robot) -> None:
    q = talos.posture()
    data = talos.compute_kinematics(q, talos.model.createData())
    head = data.oMf[talos.frame_id("head")]
    on_axis = GazeTask(talos, "head", head.act(np.array([2.0, 0.0, 0.0])), 1.0)
    np.testing.assert_allclose(on_axis.error(talos, data), 0.0, atol=1e-12)
    off_axis = GazeTask(talos, "head", head.act(np.array([2.0, 0.5, -0.2])), 1.0)
    np.testing.assert_allclose(off_axis.error(talos, data), [0.25, -0.1], atol=1e-12)


@pytest.mark.parametrize("robot_name", ["talos", "human"])
def test_errors_along_a_motion_equal_the_per_sample_ones(robot_name: str) -> None:
    """``Task.along`` (kinematics computed once, every sample at once) gives each sample's
    error and Jacobian as the task computes them from that sample's kinematics alone."""
    robot = load_robot(robot_name)
    rng = np.random.default_rng(3)
    q0 = random_configuration(robot, rng, spread=0.5)
    tasks = make_tasks(robot, q0, rng)
    # Near q0, so that the gazed point stays in front of the head.
    steps = rng.normal(scale=0.2, size=(4, robot.nv))
    samples = np.array([pin.integrate(robot.model, q0, dv) for dv in steps])
    frames = {fid for task in tasks for fid in task.frame_ids}
    kinematics = along_motion(robot, samples, frames, with_com=True)
    for task in tasks:
        errors, jacobians = task.along(robot, kinematics)
        reference = Task.along(task, robot, kinematics)  # the per-sample definition
        assert errors.shape == (4, task.dim) and jacobians.shape == (4, task.dim, robot.nv)
        np.testing.assert_allclose(errors, reference[0], atol=1e-12, err_msg=task.name)
        np.testing.assert_allclose(jacobians, reference[1], atol=1e-12, err_msg=task.name)
    head = robot.frame_id("head")
    path = kinematics.frame(head)
    data = robot.compute_kinematics(samples[2], robot.model.createData())
    np.testing.assert_allclose(path.translations[2], data.oMf[head].translation, atol=1e-14)
    np.testing.assert_allclose(kinematics.com[2], data.com[0], atol=1e-14)
    with pytest.raises(TaskSpecError, match="not computed"):
        along_motion(robot, samples, [head], with_com=False).centre_of_mass()


@pytest.mark.parametrize("robot_name", ["talos", "g1"])
def test_values_from_placements_alone_are_the_errors_along_a_motion(robot_name: str) -> None:
    """Each task kind's error from placements alone (no Jacobians, as the full-rate refit
    reads features) equals the error its ``along`` gives with the Jacobians, sample by
    sample, and the placements and CoM are those of the Jacobian pass."""
    robot = load_robot(robot_name)
    rng = np.random.default_rng(7)
    q0 = robot.posture()
    tasks = make_tasks(robot, q0, rng)
    steps = rng.normal(scale=0.2, size=(5, robot.nv))
    samples = np.array([pin.integrate(robot.model, q0, dv) for dv in steps])
    frames = {fid for task in tasks for fid in task.frame_ids}
    full = along_motion(robot, samples, frames, with_com=True)
    bare = placements_along(robot, samples, frames, with_com=True)
    assert bare.com is not None and full.com is not None
    np.testing.assert_allclose(bare.com, full.com, atol=1e-14)
    for fid in frames:
        np.testing.assert_allclose(bare.frame(fid).rotations, full.frame(fid).rotations, atol=0)
        np.testing.assert_allclose(bare.frame(fid).translations, full.frame(fid).translations)
    for task in tasks:
        expected = task.along(robot, full)[0]
        values = task.values_along(robot, bare)
        assert values.shape == (5, task.dim), task.name
        np.testing.assert_allclose(values, expected, atol=1e-12, err_msg=task.name)


def test_gaze_series_is_the_gaze_task_along_a_motion() -> None:
    """The gaze candidate's series (built by the gaze fit for a point) is the gaze task's error
    relative to its first sample, with the task's Jacobian."""
    from taskrec.recognition.gaze_fit import gaze_series

    robot = load_robot("talos")
    rng = np.random.default_rng(4)
    q0 = robot.posture()
    samples = np.array([pin.integrate(robot.model, q0, rng.normal(scale=0.1, size=robot.nv))])
    samples = np.concatenate([q0[None], samples, samples + 0.0])
    head = robot.frame_id("head")
    kinematics = along_motion(robot, samples, [head], with_com=False)
    path = kinematics.frame(head)
    point = path.translations[0] + 1.5 * path.rotations[0][:, 0] + np.array([0.0, 0.2, -0.1])
    series = gaze_series({"name": "gaze:head", "kind": "gaze"}, path, point)
    errors, jacobians = Task.along(GazeTask(robot, "head", point, 1.0), robot, kinematics)
    np.testing.assert_allclose(series.values, errors - errors[0], atol=1e-12)
    np.testing.assert_allclose(series.jacobians, jacobians, atol=1e-12)
