"""Moving tasks that holds account for (pass 1b of :mod:`taskrec.recognition.simplify`).

A stack of tasks moves every feature it does not hold: when a swing foot is moved, the elbows,
the hands and the torso are dragged along, each exponentially with the foot's own rate, so
each fits the temporal model down to the noise as well as the foot does. The greedy selection
pushes at each step the candidate that explains the most of the motion left, and a dragged
feature may explain a little more than the hold that really shaped the motion (the torso's
orientation kept level while the foot moves): it is pushed first, and the hold is never needed
after it.

A hold has no parameters (no gain, no target): a stack in which holds of features that stay
still take the place of a moving task describes the motion with fewer parameters, and is the
one a criterion that charges for each parameter (issue of the parsimonious stop) prefers. So
a moving task is replaced by holds of candidates that do not move when, with them in place,
it explains nothing significant (:func:`taskrec.recognition.simplify.redundant`), when the
holds have no more components than the task had, so that the stack claims no more of the
motion's directions than before, and when the stack with them leaves no significant motion
more than the stack with the task (:func:`no_more_left`): parsimony chooses among stacks that
explain the motion as well; holds that would leave part of a weighted QP's conflict
unexplained are no simpler description of it.
"""

from __future__ import annotations

import numpy as np

from taskrec.recognition import projection as proj
from taskrec.recognition.energy_shares import shares
from taskrec.recognition.evidence import CandidateState
from taskrec.recognition.problem import Problem
from taskrec.recognition.selection import conventions_only


def holds_instead(
    problem: Problem, pool: list[CandidateState], tasks: list[CandidateState]
) -> list[CandidateState]:
    """``tasks`` with moving tasks replaced by holds of ``pool``'s still candidates that account
    for them (module doc), the least explaining first, until none is: a replacement may let
    holds account for a task they did not before."""
    tasks = list(tasks)
    while (replaced := _replace_once(problem, pool, tasks)) is not None:
        tasks = replaced
    return tasks


def _replace_once(
    problem: Problem, pool: list[CandidateState], tasks: list[CandidateState]
) -> list[CandidateState] | None:
    """``tasks`` with the least explaining moving task that holds account for replaced by
    them, when that leaves no more motion (:func:`no_more_left`), or None when there is none."""
    for cand in sorted((c for c in tasks if c.moving), key=lambda c: c.explained):
        rest = [c for c in tasks if c is not cand]
        holds = holds_accounting_for(problem, pool, cand, rest) if rest else None
        if holds is not None and no_more_left(problem, tasks, [*rest, *holds]):
            for hold in holds:
                hold.explained, hold.selected = 0.0, cand.selected
            return rest + holds
    return None


def holds_accounting_for(
    problem: Problem,
    pool: list[CandidateState],
    cand: CandidateState,
    rest: list[CandidateState],
) -> list[CandidateState] | None:
    """The holds of ``pool``'s still candidates that, added to ``rest``, leave ``cand`` nothing
    significant to explain: pushed greedily, the one explaining the most of the motion left
    first, with no more components in all than ``cand`` has; None when there are none such.
    Candidates the selection never pushes (a convention of another candidate,
    :func:`taskrec.recognition.selection.conventions_only`) are not holds here either."""
    names = {c.name for c in rest} | {cand.name} | conventions_only(pool)
    still = [c for c in pool if not c.moving and c.name not in names]
    added: list[CandidateState] = []
    budget = cand.series.dim
    while problem.explains(cand, problem.remaining([*rest, *added])[2]):
        left = [c for c in still if all(c is not a for a in added)]
        best = _best_hold(problem, [*rest, *added], left)
        if best is None or best.series.dim > budget:
            return None
        added.append(best)
        budget -= best.series.dim
    return added


def no_more_left(
    problem: Problem, before: list[CandidateState], after: list[CandidateState]
) -> bool:
    """True when the stack ``after`` leaves no significant motion more than ``before``: the
    difference of the energies they leave [rad²/s] within the significance threshold of the
    difference of what noise alone leaves them (:meth:`Problem.threshold`)."""
    left_before, _, basis_before = problem.remaining(before)
    left_after, _, basis_after = problem.remaining(after)
    noise_before = proj.noise_energy(problem.weights, basis_before, problem.sigma_v)
    noise_after = proj.noise_energy(problem.weights, basis_after, problem.sigma_v)
    return left_after - left_before <= problem.threshold(abs(noise_after - noise_before))


def _best_hold(
    problem: Problem, tasks: list[CandidateState], holds: list[CandidateState]
) -> CandidateState | None:
    """The hold of ``holds`` that explains the most of the motion ``tasks`` leave, when that
    share is significant; None otherwise."""
    if not holds:
        return None
    basis = problem.remaining(tasks)[2]
    u = proj.coordinates(basis, problem.v)
    gains, noises = shares(
        problem.weights, basis, u, [c.series.jacobians for c in holds], problem.sigma_v
    )
    k = int(np.argmax(gains))
    return holds[k] if gains[k] > problem.threshold(float(noises[k])) else None
