"""Priority order of the recognized tasks and their gains and targets (step 5 of
:mod:`taskrec.recognition.pipeline`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from taskrec.models.base import Fit, ReachParams
from taskrec.models.exponential import ExponentialParams
from taskrec.models.pd import PDParams
from taskrec.recognition import projection as proj
from taskrec.recognition.evidence import CandidateState, fit_full
from taskrec.recognition.law import Consistency, consistency
from taskrec.recognition.problem import Problem
from taskrec.recognition.second_order import is_second_order

#: The ``source`` of a hold's estimate (a task that keeps its initial value).
HOLD = "hold"


@dataclass
class Estimate:
    """A recognized task's place in the stack and its gain and target.

    Attributes:
        priority: 1 for the top group below the contacts, then 2, 3... (one task a level).
        gain: Controller gain [1/s]; None for a hold.
        final: Feature value the task drives to, shape ``(m,)``; None for a hold.
        source: ``fit`` (or the temporal model's name), ``hierarchy`` (the controller-law
            least squares below the higher tasks) or :data:`HOLD`.
    """

    priority: int
    gain: float | None
    final: np.ndarray | None
    source: str


def order(
    problem: Problem, tasks: list[CandidateState]
) -> tuple[list[CandidateState], dict[str, Estimate]]:
    """Priority order and gain/target estimates, by name (pipeline module doc, step 5): the
    holds, then the tasks that follow the law directly below the contacts (priority 1), then
    the others greedily, each at the level where its law residual (relative to its allowance)
    is smallest; one that follows the law at none of those levels is lifted above tasks of
    the top group when that lets it and them follow the law (:func:`_lifted`)."""
    estimates: dict[str, Estimate] = {}
    feasible: list[CandidateState] = []
    others: list[CandidateState] = []
    # A hold is realized exactly while the others move, which it constrains: it goes first.
    for cand in sorted(tasks, key=lambda c: c.moving):
        if not cand.moving:
            feasible.append(cand)
            continue
        top = cand.top is not None and cand.top.consistent
        # A second-order task is one of an inverse-dynamics QP's weighted level, realized to
        # the weights' ratio: the top group too, with its PD fit's gains.
        top = top or is_second_order(cand)
        (feasible if top else others).append(cand)
    for cand in feasible:
        estimates[cand.name] = _top_estimate(cand)
    ordered = list(feasible)
    _, _, basis = problem.remaining(ordered)
    level = 2
    while others:
        trials = [(c, consistency(problem, c.series, basis)) for c in others]
        cand, test = min(trials, key=lambda x: _ratio(x[1]))
        others.remove(cand)
        lifted = None if test.consistent else _lifted(problem, ordered, cand)
        if lifted is not None:
            above, below = lifted
            level = _place_lifted(problem, above, cand, below, estimates)
            ordered = [*above, cand, *below]
            basis = problem.remaining(ordered)[2]
            continue
        if cand.moving and test.gain > 0:
            estimates[cand.name] = Estimate(level, test.gain, test.final, "hierarchy")
        else:
            estimates[cand.name] = _fit_estimate(cand, level)
        ordered.append(cand)
        basis = proj.reduce(basis, proj.row_space(cand.series.jacobians, basis))
        level += 1
    return ordered, estimates


def _ratio(test: Consistency) -> float:
    """A law test's residual in units of its allowance."""
    return test.residual / max(test.allowance, 1e-300)


def _lifted(
    problem: Problem, ordered: list[CandidateState], cand: CandidateState
) -> tuple[list[CandidateState], list[CandidateState]] | None:
    """``(above, below)``: ``ordered`` split so that ``cand`` follows the law below ``above``,
    and each task of ``below`` (moving tasks of the top group, priority 1) follows it below
    ``above``, ``cand`` and the ones of ``below`` before it; None when no such split is found.

    Why: a task of the top group follows the law directly below the contacts, so nothing
    above it disturbs it; that does not place it above the others. A lower task of a
    hierarchy whose higher tasks do not disturb it is one too (a posture below a damped torso
    position), and a task under it in the order takes its rows out of the damped task's free
    directions, which changes the damped inverse's singular values. The tasks of the top group
    are moved below ``cand`` one at a time, each time the one whose move lowers ``cand``'s law
    residual most, while that residual decreases."""
    movable = [c for c in ordered if c.moving and c.top is not None and c.top.consistent]
    above = list(ordered)
    ratio = _ratio(consistency(problem, cand.series, problem.remaining(above)[2]))
    while movable:
        trials = [
            (c, consistency(problem, cand.series, problem.remaining(_without(above, c))[2]))
            for c in movable
        ]
        moved, test = min(trials, key=lambda x: _ratio(x[1]))
        if _ratio(test) >= ratio:
            return None
        above, ratio = _without(above, moved), _ratio(test)
        movable = _without(movable, moved)
        if test.consistent:
            below = [c for c in ordered if not any(c is a for a in above)]
            return (above, below) if _follow_below(problem, [*above, cand], below) else None
    return None


def _without(tasks: list[CandidateState], out: CandidateState) -> list[CandidateState]:
    """``tasks`` without ``out`` itself (by identity: candidates hold arrays)."""
    return [c for c in tasks if c is not out]


def _follow_below(
    problem: Problem, above: list[CandidateState], below: list[CandidateState]
) -> bool:
    """True when each task of ``below`` follows the law below ``above`` and those before it."""
    placed = list(above)
    for cand in below:
        if not consistency(problem, cand.series, problem.remaining(placed)[2]).consistent:
            return False
        placed.append(cand)
    return True


def _place_lifted(
    problem: Problem,
    above: list[CandidateState],
    cand: CandidateState,
    below: list[CandidateState],
    estimates: dict[str, Estimate],
) -> int:
    """Estimates of a lifted ``cand`` (:func:`_lifted`) and of the tasks moved below it, one
    level each after the lowest level of ``above``; returns the next level."""
    level = max((estimates[c.name].priority for c in above), default=0) + 1
    placed = list(above)
    for task in [cand, *below]:
        test = consistency(problem, task.series, problem.remaining(placed)[2])
        if fit_full(task) or test.gain <= 0:
            estimates[task.name] = _fit_estimate(task, level)
        else:
            estimates[task.name] = Estimate(level, test.gain, test.final, "hierarchy")
        placed.append(task)
        level += 1
    return level


def _top_estimate(cand: CandidateState) -> Estimate:
    """Estimate of a task of the top group: its exponential fit when that explains it fully, or
    its PD fit for a second-order task, else (a task the controller damps) the controller-law
    least squares."""
    damped = not fit_full(cand) and not is_second_order(cand)
    if cand.moving and damped and cand.top is not None and cand.top.gain > 0:
        return Estimate(1, cand.top.gain, cand.top.final, "hierarchy")
    return _fit_estimate(cand)


def _fit_estimate(cand: CandidateState, priority: int = 1) -> Estimate:
    """Estimate of a task at ``priority`` from its own temporal fit: gain [1/s] and final value
    from the model (source ``fit``, or the model's name), or a hold when it does not move."""
    if not cand.moving or cand.fit is None:
        return Estimate(priority, None, None, HOLD)
    return estimate_from_fit(cand.fit, priority)


def estimate_from_fit(fit: Fit, priority: int) -> Estimate:
    """Estimate at ``priority`` from a temporal fit: its gain [1/s] and final value (source
    ``fit`` for the exponential, else the model's name)."""
    source = "fit" if fit.model == "exponential" else fit.model
    return Estimate(priority, _model_gain(fit), _model_final(fit), source)


def _model_gain(fit: Fit) -> float | None:
    """The controller gain [1/s] a fit implies: the exponential model's discrete gain, or, for a
    point-to-point model with a ``duration`` (minimum jerk), the gain whose exponential covers
    95 % of the distance in that time (``3 / duration``), or, for a second-order (PD) fit, its
    natural frequency ``√Kp``; None when the model says none of these."""
    if isinstance(fit.params, ExponentialParams):
        return float(fit.params.gain)
    if isinstance(fit.params, PDParams):  # the first-order equivalent: the natural frequency
        return float(fit.params.natural_frequency)
    if isinstance(fit.params, ReachParams):
        _, duration = fit.params.span()
        return 3.0 / duration if duration > 0 else None
    return None


def _model_final(fit: Fit) -> np.ndarray:
    """The feature value a fit ends at: ``target`` (exponential) or ``end`` (minimum jerk)."""
    if isinstance(fit.params, ExponentialParams):
        final = fit.params.target
    elif isinstance(fit.params, PDParams):
        final = fit.params.final
    elif isinstance(fit.params, ReachParams):
        final = fit.params.end
    else:
        return np.asarray(fit.fitted[-1])
    return np.asarray(final, dtype=float).reshape(-1)
