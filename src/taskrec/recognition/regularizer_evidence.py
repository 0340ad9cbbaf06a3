"""A second-order task's evidence from the law of the controller around it: with it, the motion
left follows an inverse-dynamics QP's posture regularizer (:mod:`taskrec.recognition.
pd_regularizer`), and without it, it does not.

A task of TSID's weighted level is realized to the weights' ratio only: the regularizer pulls
it, and its PD fit leaves ``1 - R²`` of 1e-5 to 1e-4 (a CoM, an elbow's position, a hand's
pose), above :data:`~taskrec.recognition.evidence.SCORE_FLOOR`, so it has no evidence by its
model, and the second-order selection, which pushes only candidates with evidence, stops
without it. The controller's law still tells: below the true stack the joints the tasks leave
free follow the regularizer's PD law exactly, and with a moving task missing its motion is in
those directions and breaks the law. So when the law fails below the tasks selected so far, a
PD candidate below which (with them) it holds is pushed, with the controller's law as its
evidence (``law_at_selection``, as a first-order task that follows the stack of tasks' law
below the tasks before it); among several, the one whose residual is the smallest share of its
allowance.
"""

from __future__ import annotations

from taskrec.recognition import projection as proj
from taskrec.recognition.evidence import CandidateState
from taskrec.recognition.problem import Problem
from taskrec.recognition.regularizer import RegularizerTest, regularizer_test
from taskrec.recognition.second_order import is_second_order


def completing_candidate(
    problem: Problem, basis: proj.NullSpace, eligible: list[tuple[CandidateState, float]]
) -> tuple[CandidateState, float] | None:
    """The eligible ``(candidate, explained energy)`` with a PD fit below which, with the tasks
    of ``basis``, the motion left follows the posture regularizer, when below ``basis`` alone it
    does not (module doc; sets its ``law_at_selection``); None otherwise."""
    if problem.regularizer is None:
        return None
    now = regularizer_test(problem, problem.regularizer, basis, second_order=True)
    if now is None or now.follows:
        return None
    best: tuple[CandidateState, float] | None = None
    best_ratio = float("inf")
    for item in eligible:
        if not is_second_order(item[0]):
            continue
        test = _below(problem, basis, item[0])
        if test is None or not test.follows:
            continue
        ratio = test.residual / max(test.allowance, 1e-300)
        if ratio < best_ratio:
            best, best_ratio = item, ratio
    if best is not None:
        best[0].law_at_selection = True
    return best


def _below(problem: Problem, basis: proj.NullSpace, cand: CandidateState) -> RegularizerTest | None:
    """The regularizer's test once ``cand`` is added to the tasks of ``basis``."""
    below = proj.reduce(basis, proj.row_space(cand.series.jacobians, basis))
    return regularizer_test(problem, problem.regularizer, below, second_order=True)
