"""When two recognized stacks, or two recognized tasks, are the same stack-of-tasks instance.

A law break between two stretches of motion is a switch of the stack only when the stacks
recognized on either side differ: other tasks, or the same tasks with other gains or targets.
Batch segmentation (:mod:`taskrec.sequence.segmentation`) and the stream
(:mod:`taskrec.sequence.stream`) both decide so with :func:`same_stack`.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from taskrec.recognition.result import POSE_KINDS, RecognitionResult, RecognizedTask

#: Two recognized moving tasks of the same name are the same instance when their gains agree
#: within this share and their targets within these distances [m, rad, m for a gaze point].
SAME_GAIN = 0.1
SAME_TARGET = {
    "position": 0.01,
    "com": 0.01,
    "relative_position": 0.01,
    "relative_position_in_a": 0.01,
    "pose": 0.01,
    "pose_decoupled": 0.01,
    "orientation": 0.05,
    "posture": 0.05,
    "gaze": 0.05,
}


def same_stack(a: RecognitionResult, b: RecognitionResult) -> bool:
    """True when two recognized stacks have the same moving tasks (those left out without
    evidence included: a segment's evidence is weaker than a whole motion's) with the same
    gains and targets (to :data:`SAME_GAIN` and :data:`SAME_TARGET`): the same stack instance,
    so that a law break between them is not a switch of the stack."""
    moving_a = {t.name: t for t in a.found if t.moving}
    moving_b = {t.name: t for t in b.found if t.moving}
    if set(moving_a) != set(moving_b):
        return False
    return all(same_instance(ta, moving_b[name]) for name, ta in moving_a.items())


def same_instance(a: RecognizedTask, b: RecognizedTask) -> bool:
    """True when two recognized moving tasks of the same kind have gains within
    :data:`SAME_GAIN` and targets within :data:`SAME_TARGET` (a task without a gain estimate
    is no known instance)."""
    if a.gain is None or b.gain is None:
        return False
    if abs(a.gain - b.gain) > SAME_GAIN * max(a.gain, b.gain):
        return False
    return _target_distance(a, b) <= SAME_TARGET.get(a.kind, 0.01)


def _target_distance(a: RecognizedTask, b: RecognizedTask) -> float:
    """Distance between the targets of two recognized tasks of the same kind [m or rad]: points
    and vectors by Euclidean norm, rotations by angle, poses by their translations."""
    if a.kind == "gaze":
        return float(np.linalg.norm(np.subtract(a.point or [], b.point or [])))
    if a.kind == "orientation":
        relative = np.asarray(a.target).T @ np.asarray(b.target)
        return float(np.linalg.norm(pin.log3(relative)))
    if a.kind in POSE_KINDS:
        return float(np.linalg.norm(np.subtract(a.target["translation"], b.target["translation"])))
    return float(np.linalg.norm(np.subtract(a.target, b.target)))


def union_tasks(a: list[RecognizedTask], b: list[RecognizedTask]) -> list[RecognizedTask]:
    """Tasks of ``a`` then those of ``b`` not named in ``a``."""
    names = {t.name for t in a}
    return [*a, *(t for t in b if t.name not in names)]
