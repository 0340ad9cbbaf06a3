"""Which of two conventions of one task the data prefer: a frame's world position or the
translation rows of its local SE(3) error, a relative position in world axes or in the first
frame's, a pose as ``log6`` or decoupled. The two explain the same motion, so what tells them
apart is the paper's rule, the one whose feature its model explains best, when the scores
decide at all (the simplification's look-alike pass,
:func:`taskrec.recognition.simplify.frame_look_alikes`)."""

from __future__ import annotations

import numpy as np

from taskrec.recognition.evidence import SCORE_FLOOR, CandidateState, fit_full

#: Kinds that take their error in world axes, and the pose's ``log6``: a tie with a look-alike
#: in another convention (a frame's own axes, TSID's decoupled pose) goes to them
#: (:func:`better_explained`).
WORLD_KINDS = ("position", "relative_position", "pose")


def better_explained(new: CandidateState, old: CandidateState) -> bool:
    """True when ``new``'s model explains its feature better than ``old``'s does its own
    (smaller ``1 - R²``); a tie (:func:`tied`), which the data cannot break, goes to the one
    in world axes (:data:`WORLD_KINDS`)."""
    if not scores_decide(new, old):
        return new.series.kind in WORLD_KINDS
    new_score, old_score, tie = compared_scores(new, old)
    if new.series.kind in WORLD_KINDS:
        return new_score <= old_score + tie
    return new_score < old_score - tie


def tied(new: CandidateState, old: CandidateState) -> bool:
    """True when the two scores are closer than ``SCORE_FLOOR`` plus how far noise alone moves
    the score of a perfect model of either feature (:func:`noise_spread`): the data cannot
    tell which task the controller ran, and the result lists both (``alternatives``). So are
    two that their models do not explain (:func:`scores_decide`)."""
    if not scores_decide(new, old):
        return True
    new_score, old_score, tie = compared_scores(new, old)
    return abs(new_score - old_score) <= tie


def scores_decide(new: CandidateState, old: CandidateState) -> bool:
    """True when the fit of at least one of the two explains its feature down to the noise
    (:func:`~taskrec.recognition.evidence.fit_full`). The paper's rule picks the task whose
    feature its model explains, since under the true task the feature is the model's; when
    neither is (a task disturbed by tasks above it, or damped, accepted by the controller's
    law), which of two wrong fits is less wrong says nothing of the convention."""
    return fit_full(new) or fit_full(old)


def compared_scores(new: CandidateState, old: CandidateState) -> tuple[float, float, float]:
    """The two candidates' ``1 - R²`` and the margin of a tie between them.

    Both are scored by the same model, the exponential, when both have its fit
    (:func:`first_order_score`): a PD model's two poles also fit a feature bent by the frame's
    rotation, so a second-order fit of the look-alike would beat the true task's exponential by
    its flexibility alone."""
    new_first, old_first = first_order_score(new), first_order_score(old)
    new_score, old_score = new.score, old.score
    if new_first is not None and old_first is not None:
        new_score, old_score = new_first, old_first
    tie = SCORE_FLOOR + max(noise_spread(new), noise_spread(old))
    return float(new_score), float(old_score), tie


#: How many standard deviations of its noise fluctuation two scores must differ by.
SCORE_SIGNIFICANCE = 3.0


def noise_spread(cand: CandidateState) -> float:
    """:data:`SCORE_SIGNIFICANCE` standard deviations of the ``1 - R²`` that noise alone
    leaves to a perfect model of ``cand``'s feature: that score is ``noise_score · χ²_n / n``
    over the feature's ``n`` values, whose relative deviation is ``√(2/n)``."""
    n = max(cand.series.values.size, 1)
    return SCORE_SIGNIFICANCE * cand.noise_score * float(np.sqrt(2.0 / n))


def first_order_score(cand: CandidateState) -> float | None:
    """``1 - R²`` of a candidate's exponential fit (the one a PD fit replaced, or its kept
    fit); None when it has none."""
    if cand.first_order is not None:
        return float(cand.first_order.score)
    if cand.fit is not None and cand.fit.model == "exponential":
        return float(cand.score)
    return None
