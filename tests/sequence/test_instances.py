"""Same instance, same stack: the tolerances on gains and targets that tell a switch apart."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pinocchio as pin

from taskrec.recognition.result import RecognitionResult, RecognizedTask
from taskrec.sequence.instances import SAME_GAIN, same_instance, same_stack, union_tasks


def _task(name: str, kind: str = "position", target=(0.3, -0.2, 1.0), **kw) -> RecognizedTask:
    values = dict(
        name=name,
        kind=kind,
        frames=[name.split(":")[1]],
        joints=[],
        dims=[0, 1, 2],
        gain=2.0,
        target=list(target) if kind == "position" else target,
        point=None,
        score=0.01,
        moving=True,
        priority=1,
    )
    values.update(kw)
    return RecognizedTask(**values)


def _stack(*tasks: RecognizedTask) -> RecognitionResult:
    return RecognitionResult("talos", [], list(tasks), [1.0] * (len(tasks) + 1), {})


def test_gains_and_targets_within_tolerance_are_the_same_instance() -> None:
    hand = _task("position:right_hand")
    assert same_instance(hand, replace(hand, gain=2.0 * (1 + 0.9 * SAME_GAIN)))
    assert not same_instance(hand, replace(hand, gain=2.0 * (1 + 1.2 * SAME_GAIN)))
    assert same_instance(hand, replace(hand, target=[0.305, -0.2, 1.0]))  # 5 mm
    assert not same_instance(hand, replace(hand, target=[0.32, -0.2, 1.0]))  # 2 cm
    assert not same_instance(hand, replace(hand, gain=None))


def test_rotations_compare_by_angle() -> None:
    turn = pin.exp3(np.array([0.0, 0.0, 0.04])).tolist()  # 0.04 rad < 0.05
    far = pin.exp3(np.array([0.0, 0.0, 0.08])).tolist()
    head = _task("orientation:head", kind="orientation", target=np.eye(3).tolist(), dims=[])
    assert same_instance(head, replace(head, target=turn))
    assert not same_instance(head, replace(head, target=far))


def test_same_stack_compares_the_moving_tasks_only() -> None:
    hand, head = _task("position:right_hand"), _task("position:head")
    hold = _task("position:left_hand", moving=False, gain=None)
    assert same_stack(_stack(hand, hold), _stack(replace(hand, gain=2.05)))
    assert not same_stack(_stack(hand), _stack(hand, head))
    assert not same_stack(_stack(hand), _stack(replace(hand, target=[0.5, -0.2, 1.0])))
    union = union_tasks([hand, hold], [replace(hand, gain=9.0), head])
    assert [t.name for t in union] == ["position:right_hand", "position:left_hand", "position:head"]
    assert union[0].gain == 2.0
