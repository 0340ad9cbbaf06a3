"""The strict stack-of-tasks controller on Talos with both feet fixed."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from taskrec.control.controller import (
    SolverSettings,
    StackOfTasks,
    damped_inverse_bound,
    damped_inverse_singular_values,
    solve_hierarchy,
)
from taskrec.control.simulate import simulate, task_errors
from taskrec.control.stackfile import contact_tasks
from taskrec.robot import Robot, position_limits
from taskrec.tasks import ComTask, PositionTask, PostureTask, Task

CONTACT_GAIN = 50.0


def feet_fixed(robot: Robot, q0: np.ndarray) -> list[Task]:
    data = robot.compute_kinematics(q0, robot.model.createData())
    return list(contact_tasks(robot, data, ["left_foot", "right_foot"], CONTACT_GAIN))


def hand_task(robot: Robot, q0: np.ndarray, frame: str, offset, gain: float) -> PositionTask:
    data = robot.compute_kinematics(q0, robot.model.createData())
    start = data.oMf[robot.frame_id(frame)].translation
    return PositionTask(robot, frame, start + np.asarray(offset), gain, name=frame)


def eq3_reference(jacobians, references):
    """Eq. (3)-(4) of the paper, literally, with the full projector and numpy's pinv."""
    n = jacobians[0].shape[1]
    qdot, projector = np.zeros(n), np.eye(n)
    for jac, ref in zip(jacobians, references, strict=True):
        jp_pinv = np.linalg.pinv(jac @ projector)
        qdot = qdot + jp_pinv @ (ref - jac @ qdot)
        projector = projector - jp_pinv @ (jac @ projector)
    return qdot


def test_solver_equals_the_papers_recursion_on_regular_tasks() -> None:
    rng = np.random.default_rng(3)
    for _ in range(20):
        jacobians = [rng.normal(size=(m, 12)) for m in (3, 4, 2)]
        references = [rng.normal(size=j.shape[0]) for j in jacobians]
        qdot, basis = solve_hierarchy(jacobians, references, SolverSettings(damping=0.0))
        np.testing.assert_allclose(qdot, eq3_reference(jacobians, references), atol=1e-9)
        assert basis.shape == (12, 3)
        for jac in jacobians:
            np.testing.assert_allclose(jac @ basis, 0.0, atol=1e-10)


@pytest.mark.parametrize(("damping", "threshold"), [(0.05, 0.05), (0.01, 0.05), (0.05, 0.01)])
def test_damped_inverse_is_exact_above_threshold_and_bounded_below(damping, threshold) -> None:
    sigma = np.array([0.0, 1e-6, 1e-3, 5e-3, 1e-2, 0.05, 0.1, 2.0])
    inv = damped_inverse_singular_values(sigma, damping, threshold)
    above = sigma >= threshold
    np.testing.assert_allclose(inv[above], 1.0 / sigma[above])
    assert inv[0] == 0.0
    fine = np.linspace(0, 2 * threshold, 20001)
    curve = damped_inverse_singular_values(fine, damping, threshold)
    bound = damped_inverse_bound(damping, threshold)
    assert curve.max() <= bound * (1 + 1e-9)
    assert curve.max() >= bound * (1 - 1e-3)  # and the bound is tight
    assert np.max(np.abs(np.diff(curve))) < 0.05 * curve.max()  # continuous


@pytest.mark.parametrize("dt", [0.01, 0.005])
def test_unhindered_task_decays_as_one_minus_gain_dt_per_step(talos: Robot, dt: float) -> None:
    q0 = talos.posture()
    gain = 2.0
    hand = hand_task(talos, q0, "right_hand", [0.2, -0.05, 0.15], gain)
    stack = StackOfTasks(talos, [*feet_fixed(talos, q0), hand])
    motion = simulate(talos, q0, stack, dt, 2.0)
    err = task_errors(talos, motion, stack)["right_hand"]
    k = np.arange(len(motion.t))[:, None]
    expected = err[0] * (1 - gain * dt) ** k
    deviation = np.abs(err - expected).max() / np.linalg.norm(err[0])
    assert deviation < 0.01
    # Halving dt halves (roughly) the O(dt) curvature error accumulated over the motion.
    finer = simulate(talos, q0, stack, dt / 2, 2.0)
    err_fine = task_errors(talos, finer, stack)["right_hand"]
    k_fine = np.arange(len(finer.t))[:, None]
    dev_fine = np.abs(err_fine - err_fine[0] * (1 - gain * dt / 2) ** k_fine).max()
    assert dev_fine < 0.7 * deviation * np.linalg.norm(err[0])


def _higher_task_velocity(robot, q, high, low, settings):
    """Velocities of all the higher tasks (contacts and hand), with and without the lower ones."""
    data = robot.compute_kinematics(q, robot.model.createData())
    j_high = np.vstack([task.jacobian(robot, data) for task in high])
    alone = StackOfTasks(robot, high, settings).velocity(q, 0.005, robot.model.createData())
    full = StackOfTasks(robot, [*high, *low], settings).velocity(q, 0.005, robot.model.createData())
    return j_high @ alone, j_high @ full, full


def test_lower_priority_never_disturbs_a_higher_one(talos: Robot) -> None:
    rng = np.random.default_rng(7)
    q0 = talos.posture()
    for _ in range(5):
        q = q0.copy()
        q[7:] += rng.normal(scale=0.05, size=talos.nq - 7)
        lo, hi = position_limits(talos.model)
        q = np.clip(q, lo + 0.05, hi - 0.05)
        high = [*feet_fixed(talos, q0), hand_task(talos, q, "right_hand", [0.3, 0.0, 0.2], 2.0)]
        low = [
            hand_task(
                talos, q, "left_hand", [0.4, -0.3, 0.3], 3.0
            ),  # pulls the chest the other way
            ComTask(talos, [0.3, -0.2], 2.0, dims=[0, 1]),
        ]
        v_alone, v_full, qdot = _higher_task_velocity(talos, q, high, low, SolverSettings())
        assert np.abs(qdot).max() > 1e-3  # the lower tasks do move the robot
        np.testing.assert_allclose(v_full, v_alone, atol=1e-6)


def test_conflicting_low_priority_task_degrades_gracefully(talos: Robot) -> None:
    q0 = talos.posture()
    right = hand_task(talos, q0, "right_hand", [0.5, -0.1, 0.3], 2.0)
    # The left hand is pulled far to the left, out of reach, dragging the chest away from the
    # right hand's target: the two tasks conflict, and the lower one passes singularities.
    left = hand_task(talos, q0, "left_hand", [-0.2, 1.2, 0.3], 5.0)
    stack = StackOfTasks(talos, [*feet_fixed(talos, q0), right, left])
    motion = simulate(talos, q0, stack, 0.005, 3.0)
    qdot = np.array(
        [
            pin.difference(talos.model, a, b) / 0.005
            for a, b in zip(motion.q[:-1], motion.q[1:], strict=True)
        ]
    )
    assert np.all(np.isfinite(qdot))
    assert np.abs(qdot).max() < 10.0  # rad/s: bounded, no blow-up
    assert np.abs(qdot[-100:]).max() < 0.1  # and no chattering once the conflict has settled
    errors = task_errors(talos, motion, stack)
    # The higher task still decays as if alone: 0.59 m x exp(-2 x 3 s) = 1.5 mm.
    assert np.linalg.norm(errors["right_hand"][-1]) < 2e-3
    assert np.linalg.norm(errors["left_hand"][-1]) > 0.05  # the lower one cannot be


def _peak_velocity(robot: Robot, settings: SolverSettings) -> float:
    q0 = robot.posture()
    far = hand_task(robot, q0, "right_hand", [2.0, -1.0, 0.5], 2.0)
    stack = StackOfTasks(robot, [*feet_fixed(robot, q0), far], settings)
    motion = simulate(robot, q0, stack, 0.005, 3.0)
    assert np.all(np.isfinite(motion.q))
    steps = zip(motion.q[:-1], motion.q[1:], strict=True)
    return max(np.abs(pin.difference(robot.model, a, b)).max() / 0.005 for a, b in steps)


def test_singular_target_out_of_reach_keeps_velocity_bounded(talos: Robot) -> None:
    # The arm stretches to its singularity; the task asks |ė*| = 2 x 2.3 m/s at the start.
    settings = SolverSettings()
    peak = _peak_velocity(talos, settings)
    bound = damped_inverse_bound(settings.damping, settings.damping_threshold) * 2.0 * 2.3
    assert peak < bound
    undamped = _peak_velocity(talos, SolverSettings(damping=0.0, damping_threshold=0.0))
    assert undamped > 3 * peak  # what the damping prevents


def _sole_drift(robot: Robot, motion) -> float:
    data = robot.model.createData()
    ids = [robot.frame_id(f) for f in ("left_foot", "right_foot")]
    start = [robot.compute_kinematics(motion.q[0], data).oMf[i].translation.copy() for i in ids]
    drift = 0.0
    for q in motion.q:
        robot.compute_kinematics(q, data)
        drift = max(
            drift,
            *(np.linalg.norm(data.oMf[i].translation - s) for i, s in zip(ids, start, strict=True)),
        )
    return drift


def test_feet_stay_fixed_and_joint_limits_hold_on_a_far_reach(talos: Robot) -> None:
    q0 = talos.posture()
    reach = hand_task(talos, q0, "right_hand", [0.7, -0.2, 0.35], 2.0)
    stack = StackOfTasks(talos, [*feet_fixed(talos, q0), reach])
    motion = simulate(talos, q0, stack, 0.005, 4.0)
    assert _sole_drift(talos, motion) < 1e-5
    lo, hi = position_limits(talos.model)
    violation = max(np.max(lo - motion.q), np.max(motion.q - hi))
    assert violation <= 1e-12
    # The reach is far enough that the chest pitch ends on its limit: enforcement was exercised.
    torso = talos.model.joints[talos.joint_id("torso_2_joint")].idx_q
    assert np.isclose(motion.q[:, torso].min(), lo[torso], atol=1e-9)


def test_posture_target_beyond_a_limit_stops_on_the_limit(talos: Robot) -> None:
    q0 = talos.posture()
    joint = "arm_right_4_joint"
    idx = talos.model.joints[talos.joint_id(joint)].idx_q
    _, hi = position_limits(talos.model)
    push = PostureTask(talos, [joint], [hi[idx] + 0.5], 3.0)
    stack = StackOfTasks(talos, [*feet_fixed(talos, q0), push])
    motion = simulate(talos, q0, stack, 0.005, 3.0)
    assert motion.q[:, idx].max() <= hi[idx] + 1e-12
    assert np.isclose(motion.q[-1, idx], hi[idx], atol=1e-9)
    unconstrained = StackOfTasks(
        talos, [*feet_fixed(talos, q0), push], SolverSettings(joint_limits=False)
    )
    free = simulate(talos, q0, unconstrained, 0.005, 3.0)
    assert free.q[:, idx].max() > hi[idx] + 0.3  # without enforcement the limit is crossed


def test_free_flyer_noise_is_separate_from_joint_noise(talos: Robot) -> None:
    from taskrec.control.simulate import EncoderNoise, add_encoder_noise
    from taskrec.motion import Motion

    q = np.tile(talos.posture(), (2000, 1))
    motion = Motion(np.arange(2000) * 0.005, q, talos.name, talos.joint_names)
    noisy = add_encoder_noise(talos, motion, EncoderNoise(joints=0.0, free_flyer=1e-3, seed=3))
    np.testing.assert_array_equal(noisy.q[:, 7:], q[:, 7:])  # joints untouched
    assert np.std(noisy.q[:, 0] - q[:, 0]) == pytest.approx(1e-3, rel=0.1)
    np.testing.assert_allclose(np.linalg.norm(noisy.q[:, 3:7], axis=1), 1.0, atol=1e-12)
    joints = add_encoder_noise(talos, motion, EncoderNoise(joints=2e-3, seed=3))
    np.testing.assert_array_equal(joints.q[:, :7], q[:, :7])
    assert np.std(joints.q[:, 7:] - q[:, 7:]) == pytest.approx(2e-3, rel=0.05)


def test_initial_configuration_outside_the_limits_is_refused() -> None:
    from taskrec.errors import TaskrecError
    from taskrec.robots import load_robot

    icub = load_robot("icub")
    q0 = icub.posture("neutral")  # the neutral posture has the elbows below their range
    stack = StackOfTasks(icub, [PositionTask(icub, "right_hand", [0.2, -0.2, 0.5], 1.0)])
    with pytest.raises(TaskrecError, match="outside the joint limits"):
        simulate(icub, q0, stack, 0.01, 1.0)
