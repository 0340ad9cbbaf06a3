"""Boxing sequences as labelled segments: the transition model's training
(:mod:`taskrec.experiments.boxing.labelling`)."""

from __future__ import annotations

import numpy as np
import pytest

from taskrec.errors import TaskrecError
from taskrec.experiments.boxing import (
    FEATURES,
    BoxingSettings,
    DescribedSequence,
    boxing_sequence,
    train_model,
)
from taskrec.robot import Robot


def test_transitions_are_counted_on_the_true_phases_emissions_on_the_segments(
    talos: Robot,
) -> None:
    """A missed switch merges a return into the next punch's segment: its transitions come
    from the true phases; a phase with no segment anywhere falls back to the segments."""
    settings = BoxingSettings(punches=2)
    only_jab = (1.0, 0.0, 0.0, 0.0)
    jabs = BoxingSettings(punches=2, start=only_jab, transitions=(only_jab,) * 4)
    first = boxing_sequence(1, jabs, talos)  # guard:start, jab, guard:jab, jab, guard:jab
    second = boxing_sequence(2, settings, talos)
    merged = [s for k, s in enumerate(first.states) if k != 2]  # guard:jab missed once
    items = [
        DescribedSequence(first, [], np.zeros((len(merged), 6)), merged),
        DescribedSequence(second, [], np.ones((len(second.states), 6)), second.states),
    ]
    model = train_model(items, prior=1e-9)
    jab, back = model.states.index("jab"), model.states.index("guard:jab")
    assert model.transitions[jab, jab] < 1e-6  # jab→jab only in the merged segments
    assert model.transitions[jab, back] == pytest.approx(1.0)
    # Without any guard:jab segment, the first sequence's chain is its segments' states.
    alone = [s for s in first.states if s != "guard:jab"]
    items = [DescribedSequence(first, [], np.zeros((len(alone), 6)), alone)]
    model = train_model(items, prior=1e-9)
    jab = model.states.index("jab")
    assert model.transitions[jab, jab] == pytest.approx(1.0)


def test_an_empty_training_set_is_refused() -> None:
    with pytest.raises(TaskrecError, match="no training sequences"):
        train_model([])


def test_the_model_describes_segments_by_both_hands_displacements(talos: Robot) -> None:
    assert FEATURES == (
        "left_hand.x",
        "left_hand.y",
        "left_hand.z",
        "right_hand.x",
        "right_hand.y",
        "right_hand.z",
    )
    sequence = boxing_sequence(4, BoxingSettings(punches=2), talos)
    rng = np.random.default_rng(0)
    item = DescribedSequence(
        sequence, [], rng.normal(size=(len(sequence.states), 6)), sequence.states
    )
    model = train_model([item], prior=1e-9)
    assert list(model.features) == list(FEATURES)
    assert set(model.states) == set(sequence.states)
