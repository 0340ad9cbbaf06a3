"""Candidate libraries: parsing and validation at the edge
(:mod:`taskrec.recognition.candidates`)."""

from __future__ import annotations

import pytest
from _recognition_cases import look_alike_motions

import taskrec
from taskrec.errors import RobotError, TaskSpecError
from taskrec.motion import Motion
from taskrec.recognition.candidates import (
    Candidate,
    check_candidates,
    default_candidates,
    load_candidates,
)


@pytest.fixture(scope="module")
def look_alike(talos: taskrec.Robot) -> dict[str, Motion]:
    return look_alike_motions(talos)


@pytest.mark.parametrize(
    ("candidates", "message"),
    [
        ([{"kind": "position", "frames": ["nose"]}], "unknown frame 'nose'"),
        ([{"kind": "position", "frames": ["left_hand"], "gain": 2}], "unexpected key"),
        ([{"kind": "teleport", "frames": ["left_hand"]}], "unknown kind"),
        ([], "non-empty list"),
        ([{"kind": "position", "frames": ["left_hand"]}] * 2, "listed twice"),
    ],
)
def test_bad_candidates_are_refused(
    talos: taskrec.Robot, look_alike: dict[str, Motion], candidates: list, message: str
) -> None:
    with pytest.raises((TaskSpecError, RobotError), match=message):
        taskrec.recognize(talos, look_alike["task"], candidates=candidates)


def test_mappings_and_candidates_are_parsed_once_into_the_same_candidates(
    talos: taskrec.Robot,
) -> None:
    """A mapping gets its default name (axes when ``dims`` is a subset, the joints of a
    posture), a single frame may be a string, and a :class:`Candidate` passes as it is."""
    given = Candidate("position", "mine", frames=("right_hand",))
    entries = [
        {"kind": "com", "dims": [0, 1]},
        {"kind": "position", "frames": "left_hand"},
        {"kind": "posture", "joints": ["head_1_joint", "head_2_joint"]},
        given,
    ]
    com, hand, neck, same = check_candidates(talos, entries)
    assert com == Candidate("com", "com[xy]", dims=(0, 1))
    assert hand == Candidate("position", "position:left_hand", frames=("left_hand",))
    assert neck.name == "posture:head_1_joint,head_2_joint"
    assert neck.joints == ("head_1_joint", "head_2_joint")
    assert same is given
    assert hand.to_dict() == {"name": "position:left_hand", "kind": "position"} | {
        "frames": ["left_hand"]
    }
    assert check_candidates(talos, [c.to_dict() for c in (com, hand, neck)]) == [com, hand, neck]


def test_a_candidate_named_twice_is_refused_whatever_its_form(talos: taskrec.Robot) -> None:
    entries = [{"kind": "position", "frames": ["left_hand"]}]
    entries.append(Candidate("orientation", "position:left_hand", frames=("left_hand",)))
    with pytest.raises(TaskSpecError, match="listed twice"):
        check_candidates(talos, entries)
    with pytest.raises(TaskSpecError, match="frames must be a list"):
        check_candidates(talos, [{"kind": "position", "frames": 3}])
    with pytest.raises(TaskSpecError, match="unknown kind 'teleport'"):
        Candidate("teleport", "teleport:left_hand", frames=("left_hand",))


def test_the_default_library_names_every_candidate_once(talos: taskrec.Robot) -> None:
    library = default_candidates(talos)
    names = [c.name for c in library]
    assert len(set(names)) == len(names)
    assert {"position:right_hand", "gaze:head", "com[xy]", "com", "posture:neck"} <= set(names)
    assert next(c for c in library if c.name == "posture:neck").joints == (
        "head_1_joint",
        "head_2_joint",
    )


def test_a_candidate_file_is_read_into_candidates(talos: taskrec.Robot, tmp_path) -> None:
    path = tmp_path / "candidates.yaml"
    path.write_text("- {kind: position, frames: [left_hand]}\n- {kind: com, dims: [0, 1]}\n")
    assert [c.name for c in load_candidates(path, talos)] == ["position:left_hand", "com[xy]"]
    path.write_text("kind: position\n")  # a mapping, not a list
    with pytest.raises(TaskSpecError, match="non-empty list"):
        load_candidates(path, talos)
