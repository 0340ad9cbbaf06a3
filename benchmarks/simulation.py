"""Simulation speed and controller robustness on Talos.

Run: ``python benchmarks/simulation.py``. Prints

* the time of one control step (kinematics + all tasks + hierarchical solve + integration) with
  the paper's scale-test stack: 5 tasks (feet distance, CoM, right hand, left hand, head gaze)
  below a fixed-foot contact; median of several runs, and the share spent in the kinematics;
* robustness: the peak joint velocity when a hand is driven out of reach (through the arm's
  singularity) with and without damping, and with a conflicting lower task; the worst foot drift
  and the worst joint-limit violation over those runs.
"""

from __future__ import annotations

import statistics
import time

import numpy as np
import pinocchio as pin

from taskrec.control.controller import SolverSettings, StackOfTasks
from taskrec.control.examples import example_stack
from taskrec.control.simulate import simulate, task_errors
from taskrec.control.stackfile import contact_tasks, load_stack_file
from taskrec.robot import Robot, position_limits
from taskrec.tasks import PoseTask, PositionTask


def step_time(runs: int = 5) -> None:
    sc = load_stack_file(example_stack("paper_scale_test.yaml"))
    steps = round(sc.duration / sc.dt)
    per_step = []
    for _ in range(runs):
        started = time.perf_counter()
        simulate(sc.robot, sc.q0, sc.stack, sc.dt, sc.duration)
        per_step.append((time.perf_counter() - started) / steps)
    data = sc.robot.model.createData()
    started = time.perf_counter()
    for _ in range(steps):
        sc.robot.compute_kinematics(sc.q0, data)
    kinematics = (time.perf_counter() - started) / steps
    median = statistics.median(per_step)
    print(f"Talos, {len(sc.stack) - 1} tasks + 1 contact, {steps} steps of {sc.dt * 1e3:g} ms:")
    print(
        f"  control step: {median * 1e3:.3f} ms (median of {runs} runs; "
        f"min {min(per_step) * 1e3:.3f}, max {max(per_step) * 1e3:.3f})"
    )
    print(f"  of which kinematics (FK, joint Jacobians, CoM): {kinematics * 1e3:.3f} ms")
    print(f"  real-time factor at {1 / sc.dt:g} Hz: {sc.dt / median:.1f}x")


def _contacts(robot: Robot, q0: np.ndarray) -> list[PoseTask]:
    data = robot.compute_kinematics(q0, robot.model.createData())
    return contact_tasks(robot, data, ["left_foot", "right_foot"], 50.0)


def _hand(robot: Robot, q0: np.ndarray, frame: str, offset, gain: float) -> PositionTask:
    data = robot.compute_kinematics(q0, robot.model.createData())
    p = data.oMf[robot.frame_id(frame)].translation + np.asarray(offset)
    return PositionTask(robot, frame, p, gain, name=frame)


def _measure(robot: Robot, stack: StackOfTasks, q0: np.ndarray, label: str) -> None:
    dt = 0.005
    motion = simulate(robot, q0, stack, dt, 3.0)
    qdot = np.array(
        [
            pin.difference(robot.model, a, b) / dt
            for a, b in zip(motion.q[:-1], motion.q[1:], strict=True)
        ]
    )
    errors = task_errors(robot, motion, stack)
    drift = max(
        np.linalg.norm(errors[f][:, :3], axis=1).max()
        for f in ("contact:left_foot", "contact:right_foot")
    )
    lo, hi = position_limits(robot.model)
    violation = max(0.0, float(np.max(lo - motion.q)), float(np.max(motion.q - hi)))
    tail = np.abs(qdot[-100:]).max()
    print(
        f"  {label:<44} peak |q̇| {np.abs(qdot).max():7.2f} rad/s, last 0.5 s {tail:6.3f}, "
        f"foot drift {drift:.1e} m, limit violation {violation:.1e} rad"
    )


def robustness() -> None:
    from taskrec.robots import load_robot

    robot = load_robot("talos")
    q0 = robot.posture()
    print("Robustness (Talos, both feet fixed, dt = 5 ms, 3 s):")
    for label, settings in (
        ("hand out of reach, damped (default)", SolverSettings()),
        ("hand out of reach, undamped", SolverSettings(0.0, 0.0, 0.0)),
    ):
        far = _hand(robot, q0, "right_hand", [2.0, -1.0, 0.5], 2.0)
        _measure(robot, StackOfTasks(robot, [*_contacts(robot, q0), far], settings), q0, label)
    right = _hand(robot, q0, "right_hand", [0.5, -0.1, 0.3], 2.0)
    left = _hand(robot, q0, "left_hand", [-0.2, 1.2, 0.3], 5.0)
    _measure(
        robot,
        StackOfTasks(robot, [*_contacts(robot, q0), right, left]),
        q0,
        "conflicting lower task (left hand, out of reach)",
    )


if __name__ == "__main__":
    step_time()
    robustness()
