"""Warnings on a recognized stack that no robot could have run (the end of
:mod:`taskrec.recognition.pipeline`), each naming its task:

* ``out_of_reach``: a position target farther from the root of the frame's kinematic chain
  than that chain is long (the sum of the distances between successive joints from the root
  joint to the frame, at the reference posture; the root where the motion ends). A relative
  position's target is compared with the sum of its two frames' chains; the CoM's with the
  longest chain of the robot.
* ``worse_than_constant``: a temporal model that fits the task's trajectory worse than its mean
  (``1 - R² > 1``).
* ``gain_out_of_range``: a gain a discrete controller at the control period cannot run: not
  positive, or so large that it corrects more than the whole error in one period
  (``λ Δt ≥ 1``).
* ``beyond_limits``: the input itself, a joint outside its position limits by more than
  :data:`LIMIT_TOLERANCE` (the recognized tasks then describe motion no controller of this
  robot produced).
"""

from __future__ import annotations

import itertools

import numpy as np
import pinocchio as pin

from taskrec.motion import Motion
from taskrec.recognition.result import POSE_KINDS, RecognizedTask, ResultWarning
from taskrec.robot import Robot, position_limits

#: How far beyond a position limit [rad or m] a joint may be read (encoder noise, calibration)
#: before the input counts as beyond its limits.
LIMIT_TOLERANCE = 0.01


def plausibility_warnings(
    robot: Robot, motion: Motion, tasks: list[RecognizedTask], control_period: float
) -> list[ResultWarning]:
    """The warnings of the module doc on ``tasks`` recognized from ``motion``."""
    out = limit_warnings(robot, motion)
    root = _root_position(robot, motion.q[-1])
    for task in tasks:
        out += _task_warnings(robot, task, root, control_period)
    return out


def limit_warnings(robot: Robot, motion: Motion) -> list[ResultWarning]:
    """One ``beyond_limits`` warning naming the joints read outside their position limits."""
    lower, upper = position_limits(robot.model)
    excess = np.maximum(motion.q - upper, lower - motion.q)
    worst = np.max(excess, axis=0, initial=-np.inf)
    beyond = np.flatnonzero(worst > LIMIT_TOLERANCE)
    if beyond.size == 0:
        return []
    names = robot.configuration_names()
    listed = ", ".join(f"{names[i]} by {worst[i]:.3g}" for i in beyond[:5])
    more = f" and {beyond.size - 5} more" if beyond.size > 5 else ""
    message = f"the motion is beyond the joint limits ({listed}{more})"
    return [ResultWarning("beyond_limits", None, message)]


def _task_warnings(
    robot: Robot, task: RecognizedTask, root: np.ndarray, period: float
) -> list[ResultWarning]:
    """The warnings on one task (module doc)."""
    out = []
    if task.moving and task.score is not None and task.score > 1.0:
        message = f"its model fits worse than a constant (1 - R² = {task.score:.2f})"
        out.append(ResultWarning("worse_than_constant", task.name, message))
    if task.moving and task.gain is not None and not 0.0 < task.gain * period < 1.0:
        message = (
            f"gain {task.gain:.3g} 1/s cannot run at the control period {period:g} s "
            "(0 < gain·period < 1)"
        )
        out.append(ResultWarning("gain_out_of_range", task.name, message))
    reach = _reach_excess(robot, task, root)
    if reach is not None:
        distance, length = reach
        message = (
            f"its target is {distance:.2f} m from the root of its chain, which is only "
            f"{length:.2f} m long"
        )
        out.append(ResultWarning("out_of_reach", task.name, message))
    return out


def _reach_excess(
    robot: Robot, task: RecognizedTask, root: np.ndarray
) -> tuple[float, float] | None:
    """``(distance, chain length)`` [m] when ``task``'s position target is out of reach."""
    target = task.target
    if target is None or not task.moving:
        return None
    if task.kind in POSE_KINDS:
        target = target["translation"]
    if task.kind in ("position", "com", *POSE_KINDS):
        axes = task.dims if task.kind in ("position", "com") else [0, 1, 2]
        point = np.asarray(target, dtype=float).reshape(-1)
        distance = float(np.linalg.norm(point - root[axes][: point.size]))
        if task.kind == "com":
            length = max(chain_lengths(robot, _body_frames(robot)))
        else:
            length = chain_length(robot, task.frames[0])
    elif task.kind == "relative_position":
        distance = float(np.linalg.norm(np.asarray(target, dtype=float)))
        length = sum(chain_length(robot, f) for f in task.frames)
    else:
        return None
    return (distance, length) if distance > length else None


def _root_position(robot: Robot, q: np.ndarray) -> np.ndarray:
    """World position [m] of the root joint (the free flyer, or the first joint) at ``q``."""
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, q)
    return np.asarray(data.oMi[1].translation).copy()


def chain_length(robot: Robot, frame: str) -> float:
    """Length [m] of the kinematic chain from the root joint to ``frame`` (module doc)."""
    return chain_lengths(robot, [robot.frame_id(frame)])[0]


def chain_lengths(robot: Robot, frame_ids: list[int]) -> list[float]:
    """Lengths [m] of the kinematic chains from the root joint to each frame of ``frame_ids``,
    at the reference posture."""
    model, data = robot.model, robot.model.createData()
    pin.forwardKinematics(model, data, robot.posture())
    pin.updateFramePlacements(model, data)
    out = []
    for frame_id in frame_ids:
        parent = model.frames[frame_id].parentJoint
        path = [j for j in model.supports[parent] if j > 0]
        points = [data.oMi[j].translation for j in path] + [data.oMf[frame_id].translation]
        out.append(float(sum(np.linalg.norm(b - a) for a, b in itertools.pairwise(points))))
    return out


def _body_frames(robot: Robot) -> list[int]:
    """Ids of the robot's body frames (the CoM's reach is the longest of their chains)."""
    return [i for i, f in enumerate(robot.model.frames) if f.type == pin.FrameType.BODY]
