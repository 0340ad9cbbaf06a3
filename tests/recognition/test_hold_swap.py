"""Holds that take the place of dragged moving tasks (:mod:`taskrec.recognition.hold_swap`), on a
swing foot's lowering from our own stack of tasks under encoder noise (a dev draw)."""

from __future__ import annotations

import numpy as np
import pytest
from _synthetic import constant, problem, state

import taskrec
from taskrec.control.simulate import EncoderNoise, add_encoder_noise
from taskrec.experiments.stepping_scenarios import random_stepping
from taskrec.motion import Motion
from taskrec.recognition import simplify
from taskrec.recognition.candidates import Candidate, default_candidates
from taskrec.recognition.evidence import CandidateState
from taskrec.recognition.hold_swap import holds_instead, no_more_left
from taskrec.recognition.problem import Problem
from taskrec.robot import Robot

#: The settling time segmentation leaves out after a cut [s]: the piece starts 0.15 s into the
#: lowering, when the foot has already slowed down.
SETTLE = 0.15


@pytest.fixture(scope="module")
def lowering(talos: Robot) -> tuple[Motion, list[str], list[str]]:
    """The right foot's lowering of dev stepping draw 3 at σ = 1e-4 rad (its contact, its true
    moving tasks and its true holds)."""
    drawn = random_stepping(talos, np.random.default_rng([0, 3]))
    noise = EncoderNoise(joints=1e-4, free_flyer=0.0, seed=3001)
    motion = add_encoder_noise(talos, drawn.motion, noise)
    truth = drawn.segments[2]
    assert truth.moving == ["position:right_foot"] and truth.contacts == ["left_foot"]
    first, last = round((truth.start + SETTLE) / motion.dt), round(truth.end / motion.dt)
    t = motion.t[first : last + 1] - motion.t[first]
    piece = Motion(t, motion.q[first : last + 1], motion.robot, list(motion.joint_names))
    return piece, truth.contacts, truth.still


def moving_and_holds(result: taskrec.RecognitionResult) -> tuple[set[str], set[str]]:
    moving = {f"{t.kind}:{','.join(t.frames)}" for t in result.moving}
    holds = {f"{t.kind}:{','.join(t.frames)}" for t in result.tasks if not t.moving}
    return moving, holds


def test_the_feet_orientations_are_default_candidates(talos: Robot) -> None:
    kinds = {(c.kind, c.frames) for c in default_candidates(talos)}
    assert {("orientation", ("left_foot",)), ("orientation", ("right_foot",))} <= kinds


def test_holds_take_the_place_of_the_features_the_foot_drags(
    talos: Robot, lowering: tuple[Motion, list[str], list[str]]
) -> None:
    piece, contacts, still = lowering
    moving, holds = moving_and_holds(taskrec.recognize(talos, piece, contacts=contacts))
    assert moving == {"position:right_foot"}
    assert {"orientation:right_foot", "orientation:torso"} <= holds
    assert {"orientation:right_foot", "orientation:torso"} <= set(still)


def test_without_the_pass_dragged_features_are_reported_as_tasks(
    talos: Robot, lowering: tuple[Motion, list[str], list[str]], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(simplify, "holds_instead", lambda problem, pool, tasks: tasks)
    piece, contacts, _ = lowering
    moving, _ = moving_and_holds(taskrec.recognize(talos, piece, contacts=contacts))
    assert "position:right_foot" in moving and len(moving) > 1


# --- on a problem built by hand (four joints, constant rows): the pass's own rules ------------

E0, E1 = (1, 0, 0, 0), (0, 1, 0, 0)


def dragged_problem() -> tuple[Problem, CandidateState, CandidateState, CandidateState]:
    """Joints 0 and 1 move together: a task on joint 0 (``a``) with a hold of their difference
    (``h``, still) gives that motion, and joint 1 (``d``) is dragged along; the selection took
    ``d`` second, for what ``a`` left (it explains less: the pass tries it first)."""
    run = problem(constant([1.0, 1.0, 0.0, 0.0]))
    a = state(Candidate("position", "a", frames=("a",)), [E0], explained=0.6, selected=1)
    d = state(Candidate("position", "d", frames=("d",)), [E1], explained=0.4, selected=2)
    h = state(Candidate("orientation", "h", frames=("h",)), [(1, -1, 0, 0)], moving=False)
    return run, a, d, h


def test_a_dragged_task_is_replaced_by_the_hold_that_shapes_the_motion() -> None:
    run, a, d, h = dragged_problem()
    kept = holds_instead(run, [a, d, h], [a, d])
    assert [c.name for c in kept] == ["a", "h"] and h.selected == d.selected
    assert holds_instead(run, [a, d], [a, d]) == [a, d]  # no still candidate: nothing changes


def test_holds_with_more_components_than_the_task_do_not_replace_it() -> None:
    run, a, d, _ = dragged_problem()
    wide = state(Candidate("pose", "w", frames=("w",)), [(1, -1, 0, 0), (0, 0, 1, 0)], moving=False)
    assert holds_instead(run, [a, d, wide], [a, d]) == [a, d]


def test_a_swap_must_leave_no_more_motion_than_the_task_did() -> None:
    run, a, d, h = dragged_problem()
    assert no_more_left(run, [a, d], [a, h])  # the hold accounts for all of it
    assert not no_more_left(run, [a, d], [a])  # without it, joint 1's motion is left
