"""The priority order and the gain and target estimates (:func:`taskrec.recognition.priority.order`)
on a problem built by hand: a hold, a task explained at the top by its exponential fit, a task
that follows the controller's law exactly below them, and one that follows no law."""

from __future__ import annotations

import numpy as np
import pytest
from _synthetic import DT, SAMPLES, problem, state

from taskrec.recognition.candidates import Candidate
from taskrec.recognition.evidence import CandidateState
from taskrec.recognition.holds import with_holds
from taskrec.recognition.priority import HOLD, Estimate, order
from taskrec.recognition.settings import RecognitionSettings

GAIN, FINAL = 1.5, 0.2  # the law-following task: ė = -λ (f - x3)


def _stack() -> tuple[dict[str, CandidateState], np.ndarray]:
    """The four candidates (on joints 0..3) and the joint velocity they produce."""
    t = np.arange(SAMPLES) * DT
    law = FINAL * (1.0 - np.exp(-GAIN * t))  # f(0) = 0, f' = -λ (f - x3)
    wander = 0.05 * np.sin(7.0 * t)
    v = np.zeros((SAMPLES, 4))
    v[:, 0] = 0.3
    v[:, 2] = GAIN * (FINAL - law)
    v[:, 3] = 0.35 * np.cos(7.0 * t) + 0.2 * t
    cands = {
        "hold": state(Candidate("orientation", "hold", frames=("t",)), [(0, 1, 0, 0)], False),
        "top": state(Candidate("position", "top", frames=("h",)), [(1, 0, 0, 0)], score=0.0),
        "law": state(
            Candidate("position", "law", frames=("e",)),
            [(0, 0, 1, 0)],
            score=0.5,
            law=False,
            values=law[:, None],
        ),
        "none": state(
            Candidate("position", "none", frames=("x",)),
            [(0, 0, 0, 1)],
            score=0.5,
            law=False,
            values=wander[:, None],
        ),
    }
    return cands, v


def test_holds_then_the_top_group_then_each_task_at_the_level_of_its_best_law_residual() -> None:
    cands, v = _stack()
    pool = [cands["none"], cands["law"], cands["hold"], cands["top"]]
    ordered, estimates = order(problem(v), pool)
    assert [c.name for c in ordered] == ["hold", "top", "law", "none"]
    assert estimates["hold"] == Estimate(1, None, None, HOLD)
    top = estimates["top"]  # explained by its fit: gain and target from the fit
    assert (top.priority, top.gain, top.source) == (1, 2.0, "fit")
    np.testing.assert_allclose(top.final, [0.3])
    law = estimates["law"]  # below the others: the controller-law least squares
    assert (law.priority, law.source) == (2, "hierarchy")
    assert law.gain == pytest.approx(GAIN, rel=1e-9)
    np.testing.assert_allclose(law.final, [FINAL], rtol=1e-9)
    assert estimates["none"].priority == 3


def test_a_moving_task_whose_target_is_its_initial_value_is_reported_as_a_hold() -> None:
    cands, v = _stack()
    ordered, estimates = order(problem(v), list(cands.values()))
    at_start = {**estimates, "law": Estimate(2, GAIN, np.array([1e-7]), "hierarchy")}
    settings = RecognitionSettings()
    held = with_holds(ordered, at_start, settings)
    assert held["law"] == Estimate(2, None, None, HOLD)
    assert with_holds(ordered, estimates, settings)["law"] == estimates["law"]  # 0.2 is far
    assert held["top"] == estimates["top"]
