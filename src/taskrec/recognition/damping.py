"""The controller's damping law, estimated from the recognized stack.

Recognition's law test (:mod:`taskrec.recognition.law`) needs the damped inverse the
controller used: a task at level ``i`` realizes ``ė* = -λ e`` only through
``R = U diag(σ_j d(σ_j)) Uᵀ`` of ``J_i P_{i-1}``. Nothing tells recognition which controller
made a motion, so it assumes no damping first (every QP-based IK realizes feasible tasks
exactly), then asks which damped least-squares law best explains the stack it found
(:func:`estimate_law`), among the family of :func:`taskrec.control.controller.
damped_inverse_singular_values`: damping ``μ0`` below a threshold ``ε`` (variable damping,
as taskrec's SoT), or ``ε = ∞`` (a constant damped least squares, ``d = σ / (σ² + μ0²)``).

The measure of a law is the stack's total law residual, each task tested below the tasks
before it, in units of that test's own allowance (what noise and the Lie-group nonlinearity
may leave, :attr:`taskrec.recognition.law.Consistency.allowance`), so tasks of different
units add up. A damped law is adopted only when it lowers that total by more than one
allowance: a smaller change would not turn any task's test from failed to passed, so the data
cannot tell it from no damping.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from taskrec.control.controller import SolverSettings
from taskrec.recognition import projection as proj
from taskrec.recognition.evidence import CandidateState, fit_full
from taskrec.recognition.law import consistency
from taskrec.recognition.problem import Problem
from taskrec.recognition.second_order import is_second_order

#: Damping ``μ0`` values tried (in the task's units per rad).
DAMPINGS = (0.01, 0.02, 0.03, 0.05, 0.1, 0.2, 0.3, 0.5)
#: Thresholds ``ε`` tried; ``inf`` is a constant damped least squares.
THRESHOLDS = (0.05, 0.1, 0.2, 0.5, 1.0, math.inf)
#: Laws always tried when the undamped stack does not follow the law: spread over the family
#: (μ0 a decade and a half apart, variable damping below ε = 0.1 or a constant damped least
#: squares), so that one of them is near any controller's law; a stack recognized with a
#: wrong law can have tasks no law explains, and ranking laws on it alone can miss.
SPREAD_LAWS = tuple(
    SolverSettings(damping=mu, damping_threshold=eps)
    for eps in (0.1, math.inf)
    for mu in (0.03, 0.1, 0.3)
)
#: Laws that best explain the undamped stack, also tried.
RANKED_LAWS = 2
#: A law must lower the stack's residual by more than this many allowances to be adopted.
ADOPTION_MARGIN = 1.0


@dataclass(frozen=True)
class LawEstimate:
    """The damping law that best explains a recognized stack.

    Attributes:
        law: The best law of the family (module doc).
        residual: The stack's law residual under it, in allowances.
        undamped: The same under the law the stack was recognized under (no damping at first).
        adopted: True when ``law`` beats that one by more than :data:`ADOPTION_MARGIN`.
    """

    law: SolverSettings
    residual: float
    undamped: float
    adopted: bool

    def to_dict(self) -> dict[str, float | bool | None]:
        """JSON-able form (a constant damped least squares has threshold ``null``)."""
        threshold = self.law.damping_threshold
        return {
            "damping": self.law.damping,
            "damping_threshold": None if math.isinf(threshold) else threshold,
            "residual": self.residual,
            "undamped_residual": self.undamped,
            "adopted": self.adopted,
        }


def candidate_laws() -> list[SolverSettings]:
    """The laws tried: every ``(μ0, ε)`` of :data:`DAMPINGS` × :data:`THRESHOLDS`."""
    return [
        SolverSettings(damping=mu, damping_threshold=eps) for eps in THRESHOLDS for mu in DAMPINGS
    ]


def _levels(
    problem: Problem, ordered: list[CandidateState]
) -> list[tuple[CandidateState, proj.NullSpace]]:
    """Each moving task of ``ordered`` with the null space of the tasks before it."""
    bases = problem.levels(ordered)
    # A PD task follows no first-order law.
    return [
        (cand, basis)
        for cand, basis in zip(ordered, bases[:-1], strict=True)
        if cand.moving and not is_second_order(cand)
    ]


def unsupported(
    problem: Problem, ordered: list[CandidateState], law: SolverSettings
) -> list[CandidateState]:
    """The moving tasks of ``ordered`` without evidence: a second-order one that its PD fit does
    not explain down to the noise, a first-order one that neither its model explains down to
    the noise nor follows ``law`` below the tasks before it."""
    missing = [c for c in ordered if is_second_order(c) and not fit_full(c)]
    for cand, basis in _levels(problem, ordered):
        if not fit_full(cand) and not consistency(problem, cand.series, basis, law).consistent:
            missing.append(cand)
    return missing


def stack_law_residual(
    problem: Problem, ordered: list[CandidateState], law: SolverSettings
) -> float:
    """The law residual of the stack ``ordered`` under ``law``, in allowances (module doc)."""
    return stack_residual(problem, _levels(problem, ordered), law)


def stack_residual(
    problem: Problem, levels: list[tuple[CandidateState, proj.NullSpace]], law: SolverSettings
) -> float:
    """Σ over the tasks of their law residual under ``law`` divided by its allowance."""
    total = 0.0
    for cand, basis in levels:
        test = consistency(problem, cand.series, basis, law)
        total += test.residual / max(test.allowance, 1e-300)
    return total


def ranked_laws(
    problem: Problem, ordered: list[CandidateState], count: int
) -> list[tuple[SolverSettings, float]]:
    """The ``count`` laws of the family (module doc) under which the stack ``ordered``
    (priority order, holds included) best follows the controller's law, best first, with the
    stack's residual under each (in allowances)."""
    levels = _levels(problem, ordered)
    if not levels:
        return []
    laws = candidate_laws()
    residuals = [stack_residual(problem, levels, law) for law in laws]
    best = np.argsort(residuals, kind="stable")[:count]
    return [(laws[k], float(residuals[k])) for k in best]


def hypotheses(problem: Problem, ordered: list[CandidateState]) -> list[SolverSettings]:
    """The laws to recognize the motion again under: the :data:`RANKED_LAWS` that best explain
    the stack ``ordered``, then :data:`SPREAD_LAWS`, without repeats."""
    ranked = [law for law, _ in ranked_laws(problem, ordered, RANKED_LAWS)]
    return list(dict.fromkeys([*ranked, *SPREAD_LAWS]))


def all_consistent(problem: Problem, ordered: list[CandidateState], law: SolverSettings) -> bool:
    """True when every moving task of ``ordered`` follows ``law`` below the tasks before it:
    the data then give no evidence of another law."""
    return all(
        consistency(problem, cand.series, basis, law).consistent
        for cand, basis in _levels(problem, ordered)
    )


def refresh_top_tests(problem: Problem, pool: list[CandidateState]) -> None:
    """Test every moving candidate of ``pool`` again against the law directly below the prior
    constraints, under the problem's (newly estimated) law (in place)."""
    for cand in pool:
        if cand.moving:
            cand.top = consistency(problem, cand.series, problem.basis0)
