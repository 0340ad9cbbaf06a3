"""Acceptance of a drawn scenario (:mod:`taskrec.experiments.scenarios`): is its simulated
motion a fair test of recognition? A draw is rejected when a joint comes within
:data:`LIMIT_MARGIN` of a position limit while moving, a contact drifts, the motion is tiny or
a moving task is blocked, or a hold does not hold or holds nothing (:func:`rejection`); and
optionally when the controller damps a moving task (:func:`damped`,
:func:`task_conditioning`). Also the scenario's controller (:func:`build_stack`)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from taskrec.control.controller import SolverSettings, StackOfTasks
from taskrec.control.simulate import check_gains, simulate, task_errors
from taskrec.control.stackfile import DEFAULT_CONTACT_GAIN, contact_tasks
from taskrec.motion import Motion
from taskrec.robot import Robot, position_limits
from taskrec.tasks import build_task

#: Frames kept fixed on the ground.
CONTACTS = ("left_foot", "right_foot")
#: Closest a moving joint may come to a position limit [rad].
LIMIT_MARGIN = 0.01
#: Largest contact drift: translation [m] and rotation [rad].
CONTACT_DRIFT = 1e-3
#: Least share of its initial error a moving task must remove.
MIN_PROGRESS = 1.0 / 3.0
#: Least travel [rad] of the joint that moves most.
MIN_JOINT_TRAVEL = 0.02
#: Largest error of a hold along the motion (units of its error: m, rad, tangent).
HOLD_TOLERANCE = 1e-3
#: Least error a hold's feature would reach without the hold (same units).
HOLD_EFFECT = 1e-2


def build_stack(
    robot: Robot,
    entries: Sequence[dict[str, Any]],
    q0: np.ndarray,
    dt: float,
    contacts: Sequence[str] = CONTACTS,
) -> StackOfTasks:
    """Contacts held at their placement in ``q0`` (gain ``min(50, 0.5/dt)`` 1/s), then the tasks
    of ``entries`` in order; offsets are relative to their values at ``q0`` (shape ``(nq,)``)."""
    data0 = robot.compute_kinematics(q0, robot.model.createData())
    gain = min(DEFAULT_CONTACT_GAIN, 0.5 / dt)
    stack = StackOfTasks(robot, contact_tasks(robot, data0, list(contacts), gain))
    for entry in entries:
        stack.push(build_task(robot, entry, data0))
    check_gains(stack, dt)
    return stack


def rejection(
    robot: Robot,
    entries: Sequence[dict[str, Any]],
    holds: Sequence[bool],
    stack: StackOfTasks,
    motion: Motion,
    keep_limits: bool = False,
) -> str | None:
    """Why the simulated ``motion`` of ``stack`` (contacts, then ``entries``) is not a fair test
    (module doc), or None when it is; with ``keep_limits`` a motion that reaches a joint limit
    is not rejected for it (it is scored as it comes)."""
    if not keep_limits and _limit_hit(robot, motion):
        return "joint limit"
    errors = task_errors(robot, motion, stack)
    if contact_drift(errors, len(CONTACTS), stack) > CONTACT_DRIFT:
        return "contact drift"
    for entry, hold in zip(entries, holds, strict=True):
        error = errors[entry["name"]]
        if hold and float(np.linalg.norm(error, axis=1).max()) > HOLD_TOLERANCE:
            return "hold does not hold"
        if not hold and _progress(error) < MIN_PROGRESS:
            return "blocked task"
    if _joint_travel(robot, motion) < MIN_JOINT_TRAVEL:
        return "tiny motion"
    for i, hold in enumerate(holds):
        if hold and _hold_effect(robot, entries, i, motion) < HOLD_EFFECT:
            return "hold without effect"
    return None


def _limit_hit(robot: Robot, motion: Motion, margin: float = LIMIT_MARGIN) -> bool:
    """True when a joint comes within ``margin`` [rad, m] of a position limit while it has moved
    from its initial value (a joint resting at a limit, like Talos's grippers, is fine)."""
    lower, upper = position_limits(robot.model)
    bounded = np.isfinite(lower)
    q = motion.q[:, bounded]
    distance = np.minimum(q - lower[bounded], upper[bounded] - q)
    moved = np.abs(q - q[0]) > 1e-6
    return bool(np.any((distance < margin) & moved))


def contact_drift(errors: dict[str, np.ndarray], count: int, stack: StackOfTasks) -> float:
    """Largest error of the first ``count`` tasks of ``stack`` (the contacts' pose tasks), as the
    larger of its translation [m] and rotation [rad] parts."""
    drift = 0.0
    for task in stack.tasks[:count]:
        error = errors[task.name]
        drift = max(
            drift,
            float(np.linalg.norm(error[:, :3], axis=1).max()),
            float(np.linalg.norm(error[:, 3:], axis=1).max()),
        )
    return drift


def _progress(error: np.ndarray) -> float:
    """Share of its initial error a task removed: ``‖e_0 - e_T‖ / ‖e_0‖`` (error ``(T, m)``)."""
    initial = float(np.linalg.norm(error[0]))
    if initial == 0.0:
        return 0.0
    return float(np.linalg.norm(error[0] - error[-1])) / initial


def _joint_travel(robot: Robot, motion: Motion) -> float:
    """Largest displacement [rad, m] of an actuated joint from its initial value."""
    start = 6 if robot.has_free_flyer else 0
    travel = np.array([pin.difference(robot.model, motion.q[0], q)[start:] for q in motion.q])
    return float(np.abs(travel).max())


def _hold_effect(
    robot: Robot, entries: Sequence[dict[str, Any]], index: int, motion: Motion
) -> float:
    """Largest error (its units) the hold ``entries[index]`` would reach if the stack ran
    without it, from the same start and for as long as ``motion``."""
    q0 = motion.q[0]
    others = [e for k, e in enumerate(entries) if k != index]
    stack = build_stack(robot, others, q0, motion.dt)
    without = simulate(robot, q0, stack, motion.dt, motion.t[-1] - motion.t[0])
    hold_only = build_stack(robot, [entries[index]], q0, motion.dt, contacts=())
    error = task_errors(robot, without, hold_only)[entries[index]["name"]]
    return float(np.linalg.norm(error, axis=1).max())


def damped(
    entries: Sequence[dict[str, Any]], holds: Sequence[bool], conditioning: dict[str, float]
) -> list[str]:
    """Names of the moving tasks whose smallest singular value in ``conditioning``
    (:func:`task_conditioning`) is below the controller's damping threshold."""
    threshold = SolverSettings().damping_threshold
    return [
        e["name"]
        for e, hold in zip(entries, holds, strict=True)
        if not hold and conditioning.get(e["name"], np.inf) < threshold
    ]


def task_conditioning(
    robot: Robot, stack: StackOfTasks, motion: Motion, stride: int = 10
) -> dict[str, float]:
    """Per task of ``stack``, the smallest singular value of ``J_i P_{i-1}`` (above the solver's
    rank tolerance) over every ``stride``-th sample of ``motion``; ``inf`` when the task has no
    free direction left."""
    tolerance = SolverSettings().rank_tolerance
    data = robot.model.createData()
    smallest = {task.name: np.inf for task in stack.tasks}
    for q in motion.q[::stride]:
        robot.compute_kinematics(q, data)
        basis = np.eye(robot.nv)
        for task in stack.tasks:
            if basis.shape[1] == 0:
                break
            _, sigma, vt = np.linalg.svd(task.jacobian(robot, data) @ basis, full_matrices=True)
            kept = sigma[sigma > tolerance]
            if kept.size:
                smallest[task.name] = min(smallest[task.name], float(kept.min()))
            basis = basis @ vt[kept.size :].T
    return smallest
