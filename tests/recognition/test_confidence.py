"""The confidence of a recognized task (:mod:`taskrec.recognition.confidence`)."""

from __future__ import annotations

import pytest

from taskrec.recognition.confidence import WEIGHTS, confidence, decades, numbers
from taskrec.recognition.evidence import SCORE_FLOOR


def test_the_evidence_numbers_are_ratios_to_the_noise() -> None:
    moving = numbers("model", 2e-4, 1e-4, 30.0)
    assert moving.fit == pytest.approx(2e-4 / (1e-4 + 0.5 * SCORE_FLOOR))
    assert moving.signal == pytest.approx(1e4) and moving.support == 30.0
    hold = numbers("hold", None, 0.0, 12.0)
    assert (hold.fit, hold.signal, hold.support) == (None, None, 12.0)
    assert decades(1e9) == 6.0 and decades(1e-9) == -6.0 and decades(None) == 0.0


def test_more_support_and_a_closer_fit_mean_more_confidence() -> None:
    """The fitted weights keep the directions the evidence has: what a task alone explains
    raises its confidence, a fit far above the noise lowers it, and a task without evidence
    is less likely than one its model explains."""
    base = confidence(numbers("model", 1e-4, 1e-4, 30.0))
    assert 0.0 < base < 1.0
    assert confidence(numbers("model", 1e-4, 1e-4, 300.0)) > base
    assert confidence(numbers("model", 1e-1, 1e-4, 30.0)) < base
    assert confidence(numbers("none", 1e-4, 1e-4, 30.0)) < base
    assert WEIGHTS["support"] > 0.0 and WEIGHTS["fit"] < 0.0


def test_weights_can_be_given() -> None:
    flat = dict.fromkeys(WEIGHTS, 0.0)
    assert confidence(numbers("law", 1e-2, 1e-4, 5.0), flat) == pytest.approx(0.5)
