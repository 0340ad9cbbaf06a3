"""Saving and restoring what a recognition run writes on its candidates
(:mod:`taskrec.recognition.bookkeeping`)."""

from __future__ import annotations

import dataclasses

import numpy as np
from _synthetic import constant, problem, state

from taskrec.control.controller import SolverSettings
from taskrec.recognition import bookkeeping
from taskrec.recognition.candidates import Candidate
from taskrec.recognition.evidence import CandidateState
from taskrec.recognition.law import Consistency

HAND = Candidate("position", ("right_hand",))
ELBOW = Candidate("position", ("right_elbow",))
GAZE = Candidate("gaze", ("head",))


def _written(cand: CandidateState) -> dict[str, object]:
    fields = {name: getattr(cand, name) for name in bookkeeping.WRITTEN}
    return fields | {"alternatives": [id(c) for c in cand.alternatives]}


def test_restore_puts_back_every_written_field_and_the_law() -> None:
    pb = problem(constant([0.1, 0.2, 0.0]))
    hand = state(HAND, [[1.0, 0.0, 0.0]], score=1e-6, explained=0.7, selected=1)
    elbow = state(ELBOW, [[0.0, 1.0, 0.0]], score=1e-6, explained=0.2, selected=2)
    variant = state(GAZE, [[0.0, 0.0, 1.0]], score=1e-6)  # outside the pool: an alternative
    hand.alternatives = [variant]
    hand.law_at_selection = True
    before = {id(c): _written(c) for c in (hand, elbow, variant)}
    alternatives = list(hand.alternatives)
    law = pb.law
    kept = bookkeeping.save(pb, [hand, elbow])
    hand.alternatives.append(hand)  # in place: the saved list must be a copy
    for cand in (hand, elbow, variant):  # what a second run overwrites
        cand.fit, cand.first_order = None, cand.fit
        cand.explained, cand.selected, cand.law_at_selection = 0.0, 9, False
        cand.top = Consistency(1.0, 0.0, 5.0, np.zeros(1))
        cand.alternatives = [elbow]
    pb.law = SolverSettings(damping=0.3, damping_threshold=0.1)
    bookkeeping.restore(pb, kept)
    assert pb.law == law
    for cand in (hand, elbow, variant):
        assert _written(cand) == before[id(cand)]
    assert hand.alternatives == alternatives == [variant]


def test_every_field_a_run_writes_is_saved() -> None:
    """The fields not saved are those fixed when the candidate is fitted (a new field of the
    state must be added to one list or the other)."""
    names = {f.name for f in dataclasses.fields(CandidateState)}
    fixed_at_fit = {"series", "moving", "noise_score", "second_order"}
    assert names - set(bookkeeping.WRITTEN) == fixed_at_fit
    assert set(bookkeeping.WRITTEN) <= names
