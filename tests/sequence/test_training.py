"""Estimating transitions: counts plus a prior, and refused label sequences."""

from __future__ import annotations

import numpy as np
import pytest

from taskrec.errors import TaskrecError
from taskrec.sequence.training import estimate_transitions


def test_transition_counts_on_a_hand_made_example() -> None:
    sequences = [["a", "b", "b", "c"], ["b", "a", "b", "c"]]
    states, start, matrix = estimate_transitions(sequences, prior=1.0)
    assert states == ["a", "b", "c"]
    # starts: a once, b once, c never; plus 1 each.
    np.testing.assert_allclose(start, [2 / 5, 2 / 5, 1 / 5])
    # a→b twice; b→b once, b→c twice, b→a once; nothing leaves c; plus 1 each.
    np.testing.assert_allclose(
        matrix, [[1 / 5, 3 / 5, 1 / 5], [2 / 7, 2 / 7, 3 / 7], [1 / 3, 1 / 3, 1 / 3]]
    )


def test_given_states_fix_the_order_and_a_tiny_prior_gives_frequencies() -> None:
    states, start, matrix = estimate_transitions([["x", "y", "x", "x"]], ["y", "x", "z"], 1e-9)
    assert states == ["y", "x", "z"]
    np.testing.assert_allclose(start, [0, 1, 0], atol=1e-8)
    np.testing.assert_allclose(matrix[1], [0.5, 0.5, 0], atol=1e-8)  # x→y, x→x
    np.testing.assert_allclose(matrix[0], [0, 1, 0], atol=1e-8)  # y→x
    np.testing.assert_allclose(matrix[2], [1 / 3] * 3)  # z never seen: the prior alone


@pytest.mark.parametrize(
    ("sequences", "states", "prior", "message"),
    [
        ([], None, 0.01, "empty corpus"),
        ([["a"], []], None, 0.01, "empty corpus"),
        ([["a", "q"]], ["a", "b"], 0.01, "unknown state 'q'"),
        ([["a"]], None, 0.0, "positive count"),
    ],
)
def test_bad_label_sequences_are_one_line_errors(
    sequences: list[list[str]], states: list[str] | None, prior: float, message: str
) -> None:
    with pytest.raises(TaskrecError, match=message) as info:
        estimate_transitions(sequences, states, prior)
    assert "\n" not in str(info.value)
