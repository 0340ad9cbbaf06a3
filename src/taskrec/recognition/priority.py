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
from taskrec.recognition.law import consistency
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
    is smallest."""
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
        cand, test = min(trials, key=lambda x: x[1].residual / max(x[1].allowance, 1e-300))
        others.remove(cand)
        if cand.moving and test.gain > 0:
            estimates[cand.name] = Estimate(level, test.gain, test.final, "hierarchy")
        else:
            estimates[cand.name] = _fit_estimate(cand, level)
        ordered.append(cand)
        basis = proj.reduce(basis, proj.row_space(cand.series.jacobians, basis))
        level += 1
    return ordered, estimates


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
    if cand.fit.model != "exponential":
        return Estimate(priority, _model_gain(cand.fit), _model_final(cand.fit), cand.fit.model)
    return Estimate(priority, _model_gain(cand.fit), _model_final(cand.fit), "fit")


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
