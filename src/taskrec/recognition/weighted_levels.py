"""Weighted levels (step 6 of :mod:`taskrec.recognition.pipeline`, before the verdict): a
recognized task and a candidate left out that share one level of a weighted QP.

A weighted QP whose two tasks cannot both be met realizes neither: each misses its
exponential, and the stack of tasks' law (:mod:`taskrec.recognition.law`) holds for neither.
The selection then finds the one its model still fits (a hand's pose, bent by the elbow it
trades with) and stops with the other's motion left, which no candidate explains alone: the
stack is ``partial``. The two tasks follow the QP's optimality condition together
(:mod:`taskrec.recognition.weighted_pair`). When motion is left, each moving task ``A`` of the
stack with evidence is tested with each candidate ``B`` not in it that would leave the
motion explained (below the stack and ``B``, what is left is within the share accepted
unexplained, or keeps a weighted QP's posture regularizer's invariant: the verdict's test,
:func:`~taskrec.recognition.verdict.judge`), on another frame, joint set or the CoM than
``A`` (two conventions of one frame's task are the look-alike pass's question, not a
conflict). A pair the motion supports (:func:`~taskrec.recognition.weighted_pair.
supports_pair`) joins the stack: ``B`` at ``A``'s priority, both with the evidence and the
estimate ``weighted``, the pair's gains and targets, and their weights (``A``'s 1). Of several
pairs supported, the one whose residual uses the least of its allowance; the other ``B`` of
the same ``A`` are its alternatives. A stack with a second-order task is not tested: the law
is first order.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from taskrec.recognition import projection as proj
from taskrec.recognition.evidence import CandidateState
from taskrec.recognition.priority import Estimate
from taskrec.recognition.problem import Problem
from taskrec.recognition.second_order import is_second_order
from taskrec.recognition.simplify import anchors
from taskrec.recognition.verdict import LAW, MODEL, left_explained
from taskrec.recognition.weighted_pair import (
    PairFit,
    fit_alone,
    fit_weighted_pair,
    supports_pair,
)

#: The evidence and the estimate of the tasks of a weighted level.
WEIGHTED = "weighted"


@dataclass(frozen=True)
class WeightedLevel:
    """A task of the stack and a candidate that share a weighted level.

    Attributes:
        first: The task of the stack (``A``, weight 1).
        second: The candidate joining it (``B``).
        fit: The pair's reading (:class:`~taskrec.recognition.weighted_pair.PairFit`).
        alternatives: Other candidates the motion supports with ``first`` as well.
    """

    first: CandidateState
    second: CandidateState
    fit: PairFit
    alternatives: tuple[CandidateState, ...] = ()


def find_weighted_level(
    problem: Problem,
    pool: list[CandidateState],
    ordered: list[CandidateState],
    evidence: dict[str, str],
) -> WeightedLevel | None:
    """The weighted level the module doc finds for the stack ``ordered`` (priority order) with
    its tasks' ``evidence``, among the candidates of ``pool``; None when the stack leaves the
    motion explained, has a second-order task, or no pair is supported."""
    if any(is_second_order(c) for c in ordered) or _explained(problem, ordered):
        return None
    names = {c.name for c in ordered}
    completing = [
        c for c in pool if c.moving and c.name not in names and _explained(problem, [*ordered, c])
    ]
    best: WeightedLevel | None = None
    for first in ordered:
        if not first.moving or evidence.get(first.name) not in (MODEL, LAW):
            continue
        level = _level_of(problem, first, ordered, completing)
        if level is not None and (
            best is None or _used(problem, level.fit) < _used(problem, best.fit)
        ):
            best = level
    return best


def _used(problem: Problem, fit: PairFit) -> float:
    """The share of its allowance a pair's residual uses (``κ_s N + ε E``, as in
    :func:`~taskrec.recognition.weighted_pair.supports_pair`): comparable between pairs read in
    different null spaces."""
    settings = problem.settings
    return fit.residual / (settings.significance * fit.noise + settings.floor * fit.total)


def _level_of(
    problem: Problem,
    first: CandidateState,
    ordered: list[CandidateState],
    completing: list[CandidateState],
) -> WeightedLevel | None:
    """The best supported pair of ``first`` with one of ``completing``, the others supported
    as its alternatives; None when there is none."""
    others = [c for c in ordered if c is not first]
    partners = [c for c in completing if not anchors(c) & anchors(first)]
    if not partners:
        return None
    alone = fit_alone(problem, first, others)
    supported: list[tuple[PairFit, CandidateState]] = []
    for second in partners:
        pair = fit_weighted_pair(problem, first, second, others)
        if supports_pair(problem, alone, pair, second, others, first):
            supported.append((pair, second))
    if not supported:
        return None
    supported.sort(key=lambda item: _used(problem, item[0]))
    (fit, second), rest = supported[0], supported[1:]
    return WeightedLevel(first, second, fit, tuple(cand for _, cand in rest))


def _explained(problem: Problem, tasks: list[CandidateState]) -> bool:
    """The verdict's test (:func:`~taskrec.recognition.verdict.judge`) on the motion left below
    ``tasks``: within the share accepted unexplained, or a weighted QP's regularizer's."""
    energy, _, basis = problem.remaining(tasks)
    noise = proj.noise_energy(problem.weights, basis, problem.sigma_v)
    return left_explained(problem, energy, noise, basis, second=False)


def with_weighted_level(
    level: WeightedLevel,
    ordered: list[CandidateState],
    estimates: dict[str, Estimate],
    evidence: dict[str, str],
) -> tuple[list[CandidateState], dict[str, Estimate], dict[str, str], dict[str, float]]:
    """The stack with ``level``'s candidate after its first task, their estimates and evidence
    from the level's law, and the tasks' weights by name."""
    first, second, fit = level.first, level.second, level.fit
    k = next(i for i, c in enumerate(ordered) if c is first)
    ordered = [*ordered[: k + 1], second, *ordered[k + 1 :]]
    priority = estimates[first.name].priority
    estimates = dict(estimates)
    evidence = dict(evidence)
    for cand, gain, final in zip((first, second), fit.gains, fit.finals, strict=True):
        estimates[cand.name] = Estimate(priority, gain, np.asarray(final), WEIGHTED)
        evidence[cand.name] = WEIGHTED
    second.alternatives = list(level.alternatives)
    return ordered, estimates, evidence, {first.name: 1.0, second.name: fit.weight_ratio}
