"""How well the transition model labels held-out boxing sequences: segment, state and time
accuracies with and without the transitions, and the mislabelled segments."""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import Any

from taskrec.errors import TaskrecError
from taskrec.experiments.boxing.corpus import boxing_corpus
from taskrec.experiments.boxing.labelling import DescribedSequence, describe_sequence, train_model
from taskrec.experiments.boxing.punches import BoxingSettings, label_of
from taskrec.sequence.alignment import time_accuracy
from taskrec.sequence.transitions import DEFAULT_OUTLIER, TransitionModel


@dataclass
class _Tally:
    """What one way of labelling got right over the held-out sequences.

    Attributes:
        labels: Segments whose predicted label is their true label.
        states: Segments whose predicted state is their true state.
        time: Held-out time labelled right [s].
    """

    labels: int = 0
    states: int = 0
    time: float = 0.0


@dataclass
class _Score:
    """The held-out sequences' tallies (``hmm``: Viterbi, ``alone``: each segment alone), counts
    and mislabelled segments (see :func:`boxing_accuracy`)."""

    tallies: dict[str, _Tally] = field(default_factory=lambda: {"hmm": _Tally(), "alone": _Tally()})
    segments: int = 0
    phases: int = 0
    time: float = 0.0
    unseen: int = 0
    mistakes: list[dict[str, Any]] = field(default_factory=list)

    def shares(self) -> dict[str, Any]:
        """The accuracies (shares of the held-out segments, states and time labelled right,
        with and without transitions) and the held-out counts, as :func:`boxing_accuracy`
        reports them."""
        hmm, alone = self.tallies["hmm"], self.tallies["alone"]
        return {
            "accuracy": hmm.labels / self.segments,
            "accuracy_no_transitions": alone.labels / self.segments,
            "state_accuracy": hmm.states / self.segments,
            "state_accuracy_no_transitions": alone.states / self.segments,
            "time_accuracy": hmm.time / self.time,
            "time_accuracy_no_transitions": alone.time / self.time,
            "segments": self.segments,
            "phases": self.phases,
            "unseen_states": self.unseen,
        }


def boxing_accuracy(
    n_train: int = 20,
    n_test: int = 10,
    sigma: float = 0.0,
    seed: int = 0,
    settings: BoxingSettings | None = None,
    outlier: float = DEFAULT_OUTLIER,
) -> dict[str, Any]:
    """Train the transition model on generated sequences and label held-out ones.

    Sequences ``0 .. n_train - 1`` of :func:`taskrec.experiments.boxing.boxing_corpus`
    (``seed``) train, the next ``n_test`` are held out. Each is simulated with encoder noise
    ``sigma`` [rad], segmented, described, and its segments aligned with the true phases
    (:func:`taskrec.experiments.boxing.describe_sequence`).

    Args:
        n_train: Training sequences (>= 1).
        n_test: Held-out sequences (>= 1).
        sigma: Encoder noise [rad] (replaces ``settings.sigma``).
        seed: Corpus seed.
        settings: How sequences are drawn (:class:`taskrec.experiments.boxing.BoxingSettings`).
        outlier: Weight of each state's broad emission component (0: one Gaussian per state).

    Returns:
        ``accuracy`` (share of held-out segments whose Viterbi label is their true label),
        ``accuracy_no_transitions`` (each segment labelled alone,
        :meth:`taskrec.sequence.transitions.TransitionModel.classify`), the same for states
        (``state_accuracy``, ``state_accuracy_no_transitions``: the punch a guard returns from
        must be right too), ``time_accuracy`` and ``time_accuracy_no_transitions`` (share of
        the held-out time labelled right, which also counts segmentation errors), ``segments``
        and ``phases`` (held-out counts: equal when the segmentation found every switch and no
        other), ``seconds`` (wall time), the corpus sizes and settings, ``mistakes`` (each
        held-out segment mislabelled with or without transitions: sequence index in the corpus,
        start and end [s], true state, both predictions, recognized moving tasks) and ``model``
        (the trained model as a dict).
    """
    _check_sizes(n_train, n_test)
    began = time.perf_counter()
    settings = replace(settings or BoxingSettings(), sigma=float(sigma))
    described = [describe_sequence(s) for s in boxing_corpus(n_train + n_test, seed, settings)]
    train, test = described[:n_train], described[n_train:]
    model = train_model(train, outlier=outlier)
    score = _Score()
    for index, item in enumerate(test):
        _score_sequence(score, model, item, n_train + index)
    return {
        **score.shares(),
        "n_train": n_train,
        "n_test": n_test,
        "sigma": float(sigma),
        "seed": seed,
        "punches": settings.punches,
        "dt": settings.dt,
        "outlier": model.outlier,
        "seconds": time.perf_counter() - began,
        "mistakes": score.mistakes,
        "model": model.to_dict(),
    }


def _check_sizes(n_train: int, n_test: int) -> None:
    """Refuse a corpus without a training or a held-out sequence."""
    if n_train < 1 or n_test < 1:
        raise TaskrecError(
            f"need at least one training and one test sequence ({n_train}, {n_test})"
        )


def _score_sequence(
    score: _Score, model: TransitionModel, item: DescribedSequence, index: int
) -> None:
    """Label the segments of held-out ``item`` (sequence ``index`` of the corpus) with and
    without transitions, and add to ``score`` what each got right and the mislabelled ones."""
    known = set(model.states)
    score.unseen += sum(s not in known for s in item.states)
    predictions = {
        "hmm": model.predict(item.descriptors),
        "alone": model.classify(item.descriptors),
    }
    score.segments += len(item.states)
    score.phases += len(item.sequence.phases)
    score.mistakes += _mistakes(item, predictions["hmm"], predictions["alone"], index)
    truth_phases = [(a, b, label_of(s)) for a, b, s in item.phases]
    for key, predicted in predictions.items():
        tally = score.tallies[key]
        tally.labels += sum(
            label_of(p) == label_of(t) for p, t in zip(predicted, item.states, strict=True)
        )
        tally.states += sum(p == t for p, t in zip(predicted, item.states, strict=True))
        right, _ = time_accuracy(item.segments, [label_of(p) for p in predicted], truth_phases)
        tally.time += right
    score.time += sum(seg.end - seg.start for seg in item.segments)


def _mistakes(
    item: DescribedSequence, hmm: list[str], alone: list[str], index: int
) -> list[dict[str, Any]]:
    """The segments of ``item`` whose label is wrong with (``hmm``) or without (``alone``)
    transitions: corpus index, start and end [s], true state, both predictions, moving tasks."""
    mistakes = []
    for seg, truth, with_hmm, by_itself in zip(item.segments, item.states, hmm, alone, strict=True):
        if label_of(with_hmm) != label_of(truth) or label_of(by_itself) != label_of(truth):
            mistakes.append(
                {
                    "sequence": index,
                    "start": seg.start,
                    "end": seg.end,
                    "state": truth,
                    "hmm": with_hmm,
                    "alone": by_itself,
                    "tasks": [t.name for t in seg.result.moving],
                }
            )
    return mistakes
