"""The choice among eligible candidates (:func:`taskrec.recognition.selection.best_candidate`)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

import taskrec
from taskrec.control.stackfile import scenario_from_dict
from taskrec.recognition.candidates import Candidate
from taskrec.recognition.evidence import CandidateState
from taskrec.recognition.features import FeatureSeries
from taskrec.recognition.selection import TIE, best_candidate


def hold(name: str, kind: str = "orientation") -> CandidateState:
    series = FeatureSeries(Candidate(kind, name), np.zeros((4, 3)), np.zeros((4, 3, 5)), 0)
    return CandidateState(series, None, False)


def test_equal_shares_go_to_the_candidate_listed_first() -> None:
    """Two candidates that explain the same motion, up to rounding, tie: the library's order
    decides, whichever rounding is larger; a share larger beyond the tie still wins."""
    problem = SimpleNamespace(total=2.0)
    head, torso = hold("orientation:head"), hold("orientation:torso")
    share = 0.278
    for rounding in (3e-13, -3e-13):
        eligible = [(head, share), (torso, share + rounding)]
        assert best_candidate(problem, [], eligible)[0] is head
        assert best_candidate(problem, [], eligible[::-1])[0] is torso
    assert best_candidate(problem, [], [(head, share), (torso, share + 10 * TIE)])[0] is torso
    pose = hold("pose:head", "pose")  # a combined feature ranks after a single one
    assert best_candidate(problem, [], [(pose, 2 * share), (torso, share)])[0] is torso


def moving(name: str, score: float, noise_score: float = 1e-4) -> CandidateState:
    """A moving candidate whose fit leaves ``score`` (1 - R²), not known to follow any law."""
    series = FeatureSeries(Candidate("position", name), np.zeros((4, 3)), np.zeros((4, 3, 5)), 0)
    fit = SimpleNamespace(score=score, model="pd")
    return CandidateState(series, fit, True, noise_score=noise_score)


def test_without_evidence_the_paper_rule_is_the_last_resort_unless_evidence_only() -> None:
    """No eligible candidate is explained down to the noise: the best-fitted one is pushed (the
    paper's rule), or nothing when only candidates with evidence may be; one explained down to
    the noise is pushed either way."""
    basis0 = object()
    problem = SimpleNamespace(total=2.0, basis0=basis0, evidence_only=False)
    elbow, torso = moving("position:elbow", 5e-3), moving("position:torso", 2e-3)
    eligible = [(elbow, 0.3), (torso, 0.1)]
    assert best_candidate(problem, [basis0], eligible)[0] is torso
    problem.evidence_only = True
    assert best_candidate(problem, [basis0], eligible) is None
    hand = moving("position:hand", 1e-4)  # within NOISE_SCORE_MARGIN × its noise score
    assert best_candidate(problem, [basis0], [*eligible, (hand, 0.05)])[0] is hand


def _elbow_and_still_neck(sigma: float) -> tuple[taskrec.Motion, list[dict[str, object]]]:
    """The right elbow driven alone (encoder noise ``sigma``), and a library with its posture,
    its posture with a neck joint that nothing moves, and the left hand's position."""
    stack: dict[str, object] = {
        "robot": "talos",
        "dt": 0.005,
        "duration": 2.0,
        "contacts": ["left_foot", "right_foot"],
        "tasks": [
            {"kind": "posture", "joints": ["arm_right_4_joint"], "gain": 2.0, "offset": [-0.4]}
        ],
    }
    if sigma > 0:
        stack["noise"] = {"joints": sigma, "seed": 0}
    candidates: list[dict[str, object]] = [
        {"name": "elbow", "kind": "posture", "joints": ["arm_right_4_joint"]},
        {
            "name": "elbow_and_neck",
            "kind": "posture",
            "joints": ["arm_right_4_joint", "head_2_joint"],
        },
        {"kind": "position", "frames": ["left_hand"]},
    ]
    return scenario_from_dict(stack).simulate(), candidates


def test_candidates_explaining_the_same_motion_are_listed_as_alternatives(
    talos: taskrec.Robot,
) -> None:
    """The elbow alone and the elbow with a neck joint that does not move explain the same
    motion equally well: the result names one and lists the other beside it, and each gets
    half of the confidence."""
    motion, candidates = _elbow_and_still_neck(0.0)
    result = taskrec.recognize(talos, motion, candidates=candidates)
    (task,) = result.moving
    assert task.name == "elbow" and task.alternatives == ["elbow_and_neck"]
    assert task.confidence is not None and 0.4 < task.confidence <= 0.5
    alone = taskrec.recognize(talos, motion, candidates=[candidates[0], candidates[2]])
    assert alone.moving[0].alternatives == [] and alone.moving[0].confidence > 0.8


def test_a_tie_stays_reported_when_the_smaller_look_alike_takes_the_larger_ones_place(
    talos: taskrec.Robot,
) -> None:
    """With encoder noise, the neck's noise gives the elbow-and-neck posture the larger share
    and the selection pushes it, the elbow alone tied beside it; the simplification then puts
    the elbow alone in its place (fewer components), and the tie is still reported: the elbow
    named, the elbow-and-neck posture its alternative, as without noise."""
    motion, candidates = _elbow_and_still_neck(1e-4)
    (task,) = taskrec.recognize(talos, motion, candidates=candidates).moving
    assert task.name == "elbow" and task.alternatives == ["elbow_and_neck"]
