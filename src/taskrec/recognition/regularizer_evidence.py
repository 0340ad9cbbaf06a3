"""A second-order task's evidence from the law of the controller around it: with it, the motion
left follows an inverse-dynamics QP's posture regularizer (:mod:`taskrec.recognition.
pd_regularizer`), and without it, it does not.

A task of TSID's weighted level is realized to the weights' ratio only: the regularizer pulls
it, and its PD fit leaves ``1 - R²`` of 1e-5 to 1e-4 (a CoM, an elbow's position, a hand's
pose), above :data:`~taskrec.recognition.evidence.SCORE_FLOOR`, so it has no evidence by its
model, and the second-order selection, which pushes only candidates with evidence, stops without
it. The controller's law still tells: below the true stack the joints the tasks leave free
follow the regularizer's PD law exactly, and with a moving task missing its motion is in those
directions and breaks the law. So when the law fails below the tasks selected so far, a PD
candidate below which (with them, and with the holds the selection would push next: a feature
the task's motion drags along unless held) it holds, with a damping the motion needs
(:attr:`~taskrec.recognition.pd_regularizer.PDLawTest.damped`: else a joint's undamped slow
oscillation, which a task left out gives it, would pass for the pull), is pushed, with the
controller's law as its evidence (``law_at_selection``, as a first-order task that follows the
stack of tasks' law below the tasks before it); among several, the simplest, then the one whose
residual is the smallest share of its allowance. Not when a kinematic QP's invariant holds with
it: a first-order regularizer leaves the free joints still, so its motion follows any PD law
towards ``q_0`` as well (on pink's dev draws at σ = 0, a hand's decoupled pose was pushed so in
place of its orientation).

When no single candidate restores the law, two or more tasks may be missing at once: each one's
motion breaks the law in its own directions, so none of them alone mends it (on TSID's dev draw
21 noise-free, the torso's position, the left elbow and the held right hand: the law holds
below the three, with the regularizer's gains 1.007 and 1.97 s⁻² and s⁻¹ against TSID's 1 and
2, and below no one or two of them). The group is searched as a stepwise regression
(:func:`_completing_group`): forward, the candidate below which the law's residual is smallest
is added, until the law holds or :data:`GROUP_SIZE` are in; then backward, each one the law
holds without is taken out again (the forward steps follow the residual, which a wrong task can
lower on the way: TSID's draw 21 took the torso's orientation first). The group must hold the
law as a single candidate must (damping needed, no kinematic invariant), and its first member
in the order above is pushed; the next step of the selection finds the rest, alone or as a
group again.
"""

from __future__ import annotations

from collections.abc import Callable

from taskrec.recognition import projection as proj
from taskrec.recognition.evidence import CandidateState
from taskrec.recognition.problem import Problem
from taskrec.recognition.regularizer import regularizer_test
from taskrec.recognition.second_order import is_second_order

#: Most candidates a group may hold (:func:`_completing_group`): each forward step tests every
#: candidate, so the search costs this many times one of the single search.
GROUP_SIZE = 4


def completing_candidate(
    problem: Problem,
    basis: proj.NullSpace,
    eligible: list[tuple[CandidateState, float]],
    holds: list[CandidateState],
    rank: Callable[[CandidateState], int],
    then: Callable[[proj.NullSpace, CandidateState], proj.NullSpace],
) -> tuple[CandidateState, float] | None:
    """The hold of ``holds`` (still features not selected) or the eligible ``(candidate,
    explained energy)`` with a PD fit below which, with the tasks of ``basis``, the motion left
    follows the PD law of the posture regularizer, when below ``basis`` alone it does not
    (module doc; sets a moving one's ``law_at_selection``); None otherwise. A hold explains no
    motion, so the selection never finds it eligible unless a task's motion drags its feature;
    its evidence here is the law: the regularizer would have moved the feature, and it stayed.
    ``then(b, c)`` is the null space ``b`` once the candidates with evidence that the selection
    would push next, with ``c`` pushed, are in (a hold the task's motion makes eligible: it
    blocks directions the regularizer would have moved). Among several, holds first (no
    parameters), then the simplest by ``rank`` (Occam, as the selection), with the fewest
    components, and the one whose residual is the smallest share of its allowance. When no
    single one restores the law, the first by that order of a group that does
    (:func:`_completing_group`)."""
    if problem.regularizer is None:
        return None
    now = regularizer_test(problem, problem.regularizer, basis, second_order=True)
    if now is None or now.follows:
        return None
    tried = [(cand, 0.0) for cand in holds if not cand.moving]
    tried += [item for item in eligible if is_second_order(item[0])]
    found = []
    for index, (cand, _) in enumerate(tried):
        ratio = _pd_law_ratio(problem, basis, cand, then)
        if ratio is not None:
            found.append((cand.moving, rank(cand), cand.series.dim, ratio, index))
    if not found:
        group = _completing_group(problem, basis, [cand for cand, _ in tried])
        if group is None:
            return None
        members = [i for i, (cand, _) in enumerate(tried) if any(cand is c for c in group)]
        found = [
            (tried[i][0].moving, rank(tried[i][0]), tried[i][0].series.dim, 0.0, i) for i in members
        ]
    best = tried[min(found)[-1]]
    best[0].law_at_selection = best[0].moving
    return best


def _pd_law_ratio(
    problem: Problem,
    basis: proj.NullSpace,
    cand: CandidateState,
    then: Callable[[proj.NullSpace, CandidateState], proj.NullSpace],
) -> float | None:
    """Residual over allowance of the regularizer's PD law once ``cand`` is added to the tasks
    of ``basis``, and those with evidence the selection would push after it (``then``), when
    that law holds there (:func:`_holds_law`); None otherwise."""
    below = then(_below(basis, [cand]), cand)
    return _law_residual(problem, below) if _holds_law(problem, below) else None


def _law_residual(problem: Problem, basis: proj.NullSpace) -> float:
    """Residual over allowance of the regularizer's PD law below ``basis`` (inf without one)."""
    test = regularizer_test(problem, problem.regularizer, basis, second_order=True)
    if test is None or test.gains is None:
        return float("inf")
    return test.residual / max(test.allowance, 1e-300)


def _below(basis: proj.NullSpace, members: list[CandidateState]) -> proj.NullSpace:
    """``basis`` with the row spaces of ``members`` added, in their order."""
    for cand in members:
        basis = proj.reduce(basis, proj.row_space(cand.series.jacobians, basis))
    return basis


def _holds_law(problem: Problem, basis: proj.NullSpace) -> bool:
    """True when below ``basis`` the regularizer's PD law holds, with a damping needed, and a
    kinematic QP's invariant does not (that one would make the stack a first-order one,
    :mod:`taskrec.recognition.regularizer`)."""
    first = regularizer_test(problem, problem.regularizer, basis)
    if first is None or first.follows:
        return False
    second = regularizer_test(problem, problem.regularizer, basis, second_order=True)
    return second is not None and second.gains is not None and second.follows


def _completing_group(
    problem: Problem, basis: proj.NullSpace, tried: list[CandidateState]
) -> list[CandidateState] | None:
    """The group of ``tried`` found by stepwise regression (module doc) below which, with the
    tasks of ``basis``, the regularizer's PD law holds; None when there is none."""
    group: list[CandidateState] = []
    below = basis
    for _ in range(GROUP_SIZE):
        left = [cand for cand in tried if not any(cand is c for c in group)]
        if not left:
            return None
        spaces = [_below(below, [cand]) for cand in left]
        best = min(range(len(left)), key=lambda i: _law_residual(problem, spaces[i]))
        group.append(left[best])
        below = spaces[best]  # the same object: its law test is kept on ``problem``
        if _holds_law(problem, below):
            break
    else:
        return None
    for cand in reversed(list(group)):
        rest = [other for other in group if other is not cand]
        if rest and _holds_law(problem, _below(basis, rest)):
            group = rest
    return group
