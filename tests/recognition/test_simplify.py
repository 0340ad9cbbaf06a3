"""The four passes of the simplification (:mod:`taskrec.recognition.simplify`), each on a small
problem built by hand: four joints, constant Jacobian rows, a constant velocity."""

from __future__ import annotations

from _synthetic import constant, problem, state

from taskrec.recognition.candidates import Candidate
from taskrec.recognition.evidence import CandidateState
from taskrec.recognition.simplify import (
    anchors,
    better_fits,
    drop_redundant,
    frame_look_alikes,
    merge_pairs,
    shrink,
    simplify,
)

E0, E1, E2, E3 = (1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0), (0, 0, 0, 1)


def _names(tasks: list[CandidateState]) -> list[str]:
    return [c.name for c in tasks]


def test_anchors_are_frames_joints_or_the_centre_of_mass() -> None:
    hand = state(Candidate("position", "position:h", frames=("h",)), [E0])
    neck = state(Candidate("posture", "posture:neck", joints=("j1", "j2")), [E0, E1])
    com = state(Candidate("com", "com[xy]", dims=(0, 1)), [E0, E1])
    assert anchors(hand) == {"frame:h"}
    assert anchors(neck) == {"joint:j1", "joint:j2"}
    assert anchors(com) == {"com"}


def test_a_task_the_others_explain_is_dropped_and_the_others_kept() -> None:
    """The velocity moves joints 0 and 1: a task along their sum adds nothing to the two that
    explain each; it is tried first (it explains least) and dropped; the others stay."""
    run = problem(constant([1.0, 1.0, 0.0, 0.0]))
    a = state(Candidate("position", "a", frames=("a",)), [E0], explained=0.5)
    b = state(Candidate("position", "b", frames=("b",)), [E1], explained=0.5)
    both = state(Candidate("position", "ab", frames=("c",)), [(1, 1, 0, 0)], explained=0.1)
    kept = drop_redundant(run, [a, b, both])
    assert kept == [a, b] and kept[0] is a
    assert drop_redundant(run, [a, b]) == [a, b]  # nothing redundant: nothing dropped


def test_a_task_is_dropped_once_another_is_swapped_for_its_variant() -> None:
    """With a task along joints 1 and 2, the task on joint 1 (tried first: it explains least)
    still explains motion; once the former is swapped for its variant on joint 1 alone, it does
    not: it goes, and the variant takes the swapped task's bookkeeping. Without variants the
    loose task is the one dropped (the other two explain it)."""
    run = problem(constant([1.0, 1.0, 0.0, 0.0]))
    a = state(Candidate("position", "a", frames=("a",)), [E0], explained=0.4)
    loose = state(Candidate("gaze", "g", frames=("h",)), [(0, 1, 1, 0)], explained=0.5, selected=1)
    variant = state(Candidate("gaze", "g", frames=("h",)), [E1])
    b = state(Candidate("position", "b", frames=("b",)), [E1], explained=0.1)

    def variants(cand: CandidateState) -> list[CandidateState]:
        return [variant] if cand is loose else []

    assert drop_redundant(run, [a, loose, b]) == [a, b]
    kept = drop_redundant(run, [a, loose, b], variants)
    assert kept == [a, variant]
    assert (variant.explained, variant.selected) == (0.5, 1)


def test_two_tasks_on_one_frame_merge_into_the_candidate_that_explains_both() -> None:
    """A position and an orientation of the same frame are replaced by its pose, which
    explains both and gets their shares and the earlier selection; a candidate on another
    frame, or larger than both together, is not a merge."""
    run = problem(constant([1.0, 1.0, 0.0, 0.0]))
    position = state(Candidate("position", "p", frames=("h",)), [E0], explained=0.3, selected=2)
    orientation = state(
        Candidate("orientation", "o", frames=("h",)), [E1], explained=0.6, selected=1
    )
    other_frame = state(Candidate("pose", "pose:x", frames=("x",)), [E0, E1])
    too_large = state(Candidate("pose", "pose:big", frames=("h",)), [E0, E1, E2])
    pose = state(Candidate("pose", "pose:h", frames=("h",)), [E0, E1])
    pool = [position, orientation, other_frame, too_large]
    assert merge_pairs(run, pool, [position, orientation]) == [position, orientation]
    merged = merge_pairs(run, [*pool, pose], [position, orientation])
    assert merged == [pose]
    assert (pose.explained, pose.selected) == (0.3 + 0.6, 1)


def test_a_task_is_replaced_by_a_smaller_one_on_its_frame_when_that_explains_as_much() -> None:
    """Only joint 0 moves: a pose of the frame is replaced by the frame's position (one row);
    when joint 1 moves too, the position does not explain as much and the pose stays."""
    pose = state(Candidate("pose", "pose:h", frames=("h",)), [E0, E1], explained=0.9)
    position = state(Candidate("position", "position:h", frames=("h",)), [E0])
    elsewhere = state(Candidate("position", "position:x", frames=("x",)), [E0])
    pool = [pose, elsewhere, position]
    smaller = shrink(problem(constant([1.0, 0.0, 0.0, 0.0])), pool, [pose])
    assert smaller == [position] and position.explained == 0.9
    assert shrink(problem(constant([1.0, 1.0, 0.0, 0.0])), pool, [pose]) == [pose]


def test_a_look_alike_fitted_far_better_replaces_a_task_with_only_the_holds_it_needs() -> None:
    """Joint 0 moves. The posture on it fits poorly; a gaze along joints 0 and 1 fits 10⁴
    times better but explains it only while joint 1 is held: the gaze and that hold replace
    the posture, and the hold on joint 3, not needed, is left out."""
    run = problem(constant([1.0, 0.0, 0.0, 0.0]))
    neck = state(
        Candidate("posture", "posture:neck", joints=("j0",)),
        [E0],
        score=1e-2,
        law=False,
        explained=0.8,
        selected=1,
    )
    gaze = state(Candidate("gaze", "gaze:head", frames=("head",)), [(1, 1, 0, 0)], score=1e-6)
    hold = state(Candidate("orientation", "orientation:torso", frames=("t",)), [E1], False)
    spare = state(Candidate("position", "position:x", frames=("x",)), [E3], False)
    replaced = better_fits(run, [neck, gaze, hold, spare], [neck])
    assert replaced == [hold, gaze]
    assert (gaze.explained, gaze.selected, hold.selected) == (0.8, 1, 1)
    assert spare.selected == 0
    # A look-alike fitted only 10 times better does not replace it.
    close = state(Candidate("gaze", "gaze:head", frames=("head",)), [(1, 1, 0, 0)], score=1e-3)
    assert better_fits(run, [neck, close, hold, spare], [neck]) == [neck]


def test_simplify_runs_the_passes_in_order() -> None:
    """A redundant elbow is dropped, then the hand's position and orientation merge into its
    pose."""
    run = problem(constant([1.0, 1.0, 0.0, 0.0]))
    position = state(Candidate("position", "p", frames=("h",)), [E0], explained=0.4, selected=1)
    orientation = state(
        Candidate("orientation", "o", frames=("h",)), [E1], explained=0.4, selected=2
    )
    elbow = state(Candidate("position", "e", frames=("e",)), [(1, 1, 0, 0)], explained=0.1)
    pose = state(Candidate("pose", "pose:h", frames=("h",)), [E0, E1])
    pool = [position, orientation, elbow, pose]
    assert simplify(run, pool, [position, orientation, elbow]) == [pose]


def _look_alikes(world: float, local: float) -> tuple[CandidateState, CandidateState]:
    """A frame's world position and its local translation error (``frame:h[012]``), both on
    joint 0 (so either explains the motion in the other's place), fitted with these scores;
    the world one selected."""
    position = state(Candidate("position", "position:h", frames=("h",)), [E0], score=world)
    frame = Candidate("frame", "frame:h[012]", frames=("h",), dims=(0, 1, 2))
    position.selected = 1
    return position, state(frame, [E0], score=local)


def test_the_look_alike_its_model_explains_takes_the_place_of_one_it_does_not() -> None:
    """The local error fits an exponential (1 - R² 1e-9) and the world position does not
    (1e-3): the local one replaces it, with its bookkeeping, and no alternative."""
    run = problem(constant([1.0, 0.0, 0.0, 0.0]))
    position, frame = _look_alikes(1e-3, 1e-9)
    kept = frame_look_alikes(run, [position, frame], [position])
    assert kept == [frame] and frame.selected == 1 and frame.alternatives == []


def test_look_alikes_the_scores_cannot_tell_apart_are_alternatives() -> None:
    """Scores within the floor of each other (2e-6 and 1e-6), or two fits neither of which
    explains its feature (4e-3 and 3e-3: both accepted by the controller's law only, as tasks
    disturbed by the ones above are): the world position stays and lists the local error as
    its alternative; which of two wrong fits is less wrong decides nothing."""
    run = problem(constant([1.0, 0.0, 0.0, 0.0]))
    for world, local in ((2e-6, 1e-6), (4e-3, 3e-3)):
        position, frame = _look_alikes(world, local)
        kept = frame_look_alikes(run, [position, frame], [position])
        assert kept == [position]
        assert [c.name for c in position.alternatives] == ["frame:h[012]"]
