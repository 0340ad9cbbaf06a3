"""Scoring held-out boxing sequences (:mod:`taskrec.experiments.boxing.accuracy`): what each way
of labelling got right, and the mislabelled segments."""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any, cast

import numpy as np
import pytest

from taskrec.errors import TaskrecError
from taskrec.experiments.boxing import BoxingSequence, DescribedSequence, Phase, boxing_accuracy
from taskrec.experiments.boxing.accuracy import _Score, _score_sequence
from taskrec.sequence.transitions import TransitionModel


class _FixedModel:
    """A stand-in for the transition model that predicts given states."""

    def __init__(self, states: list[str], hmm: list[str], alone: list[str]) -> None:
        self.states = states
        self._hmm, self._alone = hmm, alone

    def predict(self, descriptors: np.ndarray) -> list[str]:
        return self._hmm

    def classify(self, descriptors: np.ndarray) -> list[str]:
        return self._alone


def _segment(start: float, end: float) -> Any:
    moving = [SimpleNamespace(name="left_hand")]
    return SimpleNamespace(start=start, end=end, result=SimpleNamespace(moving=moving))


def _described() -> DescribedSequence:
    """Three phases (guard:start 0-1 s, jab 1-2 s, guard:jab 2-3 s) found as three segments,
    the last one ending 0.5 s early."""
    phases = [
        Phase("guard", "guard:start", 0.0, 1.0, "both", (0.0, 0.0, 0.0)),
        Phase("jab", "jab", 1.0, 2.0, "left_hand", (0.0, 0.0, 0.0)),
        Phase("guard", "guard:jab", 2.0, 3.0, "left_hand", (0.0, 0.0, 0.0)),
    ]
    sequence = BoxingSequence({"duration": 3.0}, phases)
    segments = [_segment(0.0, 1.0), _segment(1.0, 2.0), _segment(2.0, 2.5)]
    states = ["guard:start", "jab", "guard:jab"]
    return DescribedSequence(sequence, segments, np.zeros((3, 6)), states)


def test_labels_states_and_time_are_tallied_and_mistakes_listed() -> None:
    item = _described()
    # hmm: the return's punch wrong (label right, state wrong); alone: the jab called a cross.
    model = _FixedModel(
        ["guard:start", "jab"],
        hmm=["guard:start", "jab", "guard:cross"],
        alone=["guard:start", "cross", "guard:jab"],
    )
    score = _Score()
    _score_sequence(score, cast(TransitionModel, model), item, 7)
    hmm, alone = score.tallies["hmm"], score.tallies["alone"]
    assert (hmm.labels, hmm.states, hmm.time) == (3, 2, pytest.approx(2.5))
    assert (alone.labels, alone.states, alone.time) == (2, 2, pytest.approx(1.5))
    assert (score.segments, score.phases, score.unseen) == (3, 3, 1)  # guard:jab never trained
    assert score.time == pytest.approx(2.5)
    assert score.mistakes == [
        {
            "sequence": 7,
            "start": 1.0,
            "end": 2.0,
            "state": "jab",
            "hmm": "jab",
            "alone": "cross",
            "tasks": ["left_hand"],
        }
    ]
    shares = score.shares()
    assert shares["accuracy"] == 1.0 and shares["accuracy_no_transitions"] == pytest.approx(2 / 3)
    assert shares["state_accuracy"] == pytest.approx(2 / 3)
    assert shares["time_accuracy"] == pytest.approx(1.0)
    assert shares["time_accuracy_no_transitions"] == pytest.approx(0.6)


@pytest.mark.parametrize(("n_train", "n_test"), [(0, 1), (1, 0)])
def test_a_corpus_without_training_or_held_out_sequences_is_refused(
    n_train: int, n_test: int
) -> None:
    with pytest.raises(TaskrecError, match="at least one training and one test sequence"):
        boxing_accuracy(n_train, n_test)
