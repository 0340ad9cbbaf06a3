"""How far a recognized stack can be trusted (the end of :mod:`taskrec.recognition.pipeline`):
which of its tasks have evidence, how much of the motion is left that none of those explains,
and where in time.

A task has **evidence** when the data say it is a task, not just a set of directions the motion
happens to move in: a *hold* (its feature stays within its noise while the rest moves), a moving
task its temporal model explains down to the noise (*model*: the paper's evidence,
:func:`~taskrec.recognition.evidence.fit_full`), or one that follows the controller's law below
the tasks before it, or below those the selection tested it under (*law*,
:mod:`taskrec.recognition.law`). A task pushed without either (the paper's last resort, the
best-fitted candidate) has evidence *none*: any ``m`` directions of an arbitrary motion carry
about ``m / n`` of its energy, so explaining a share proves nothing.
A task has **support** when what it alone explains, given the rest of the stack, passes the
selection's significance test (:func:`support` at least 1): without, the rest explains the
motion as well, and the task is charged for nothing it explains. The pipeline leaves tasks
without evidence or support out of the stack.

The motion **left unexplained** is what remains below the tasks with evidence, beyond what its
noise would leave there: ``u = max(0, E - N) / E_0`` (energies of the module doc of the
pipeline). The **verdict**:

* ``explained``: what is left is insignificant by the pipeline's test with the share the user
  accepts unexplained (``RecognitionSettings.unexplained``, ``a``) in place of the floor,
  ``E ≤ κ N + a E_0`` (the estimate of ``N`` is good to a few tens of percent, hence ``κ``), or
  it follows the posture regularizer of a weighted QP (:mod:`taskrec.recognition.regularizer`;
  below a stack with a PD task, the regularizer's PD law, :mod:`taskrec.recognition.
  pd_regularizer`);
* ``partial``: tasks with evidence explain part of the motion, and more than that share is left;
* ``unexplained``: no moving task has evidence, and more than that share is left.

``intervals`` says where in time the unexplained motion is: the runs of decision samples whose
remaining power, beyond ``κ`` times its noise power, exceeds the accepted share of the motion's
mean power (runs closer than two decision samples are joined).
"""

from __future__ import annotations

import numpy as np

from taskrec.control.controller import SolverSettings
from taskrec.recognition import projection as proj
from taskrec.recognition.damping import unsupported
from taskrec.recognition.evidence import CandidateState, fit_full
from taskrec.recognition.problem import Problem
from taskrec.recognition.regularizer import regularizer_test
from taskrec.recognition.result import EXPLAINED, PARTIAL, UNEXPLAINED, Verdict
from taskrec.recognition.second_order import is_second_order

#: The evidence a task can have (module doc).
HOLD, MODEL, LAW, NONE = "hold", "model", "law", "none"


def evidence_of(
    problem: Problem, ordered: list[CandidateState], law: SolverSettings
) -> dict[str, str]:
    """Per task of ``ordered`` (priority order), the evidence it has (module doc). A task the
    selection pushed because it follows the law below some of the tasks selected before it
    has that evidence, even where the final priority order puts it below others."""
    missing = {id(c) for c in unsupported(problem, ordered, law) if not c.law_at_selection}
    out = {}
    for cand in ordered:
        if not cand.moving:
            out[cand.name] = HOLD
        elif id(cand) in missing:
            out[cand.name] = NONE
        else:
            out[cand.name] = MODEL if fit_full(cand) else LAW
    return out


def support(problem: Problem, ordered: list[CandidateState], cand: CandidateState) -> float:
    """What ``cand`` alone explains of the motion, given the rest of the stack ``ordered``,
    over that share's significance threshold: ``(E_without - E_with) / (κ (N_without - N_with)
    + ε E_0)`` (:mod:`taskrec.recognition.confidence`)."""
    energy, threshold, _ = problem.remaining(ordered)
    energy_without, threshold_without, _ = problem.remaining([c for c in ordered if c is not cand])
    floor = problem.settings.floor * problem.total
    return max(energy_without - energy, 0.0) / (threshold_without - threshold + floor)


def judge(
    problem: Problem,
    ordered: list[CandidateState],
    evidence: dict[str, str],
    times: np.ndarray,
    left_out: list[str] | None = None,
) -> Verdict:
    """The verdict on the stack ``ordered`` with its tasks' ``evidence`` (:func:`evidence_of`);
    ``times`` [s] are the decision samples', and ``left_out`` names tasks left out of the stack
    without evidence (besides those of ``ordered`` without)."""
    accepted = problem.settings.unexplained
    supported = [c for c in ordered if evidence[c.name] != NONE]
    basis = problem.remaining(supported)[2]
    power = np.sum(proj.coordinates(basis, problem.v) ** 2, axis=1)
    noise = proj.noise_power(basis, problem.sigma_v)
    energy, noise_energy = (
        float(np.sum(problem.weights * power)),
        float(np.sum(problem.weights * noise)),
    )
    left = max(0.0, energy - noise_energy) / problem.total
    names = [c.name for c in ordered if evidence[c.name] == NONE] + list(left_out or [])
    second = any(is_second_order(c) for c in supported)
    if left_explained(problem, energy, noise_energy, basis, second):
        return Verdict(EXPLAINED, left, accepted, [], names)
    excess = power - problem.settings.significance * noise
    mean_power = problem.total / float(np.sum(problem.weights))
    spans = _runs(excess > accepted * mean_power, times)
    moving = any(evidence[c.name] in (MODEL, LAW) for c in ordered)
    return Verdict(PARTIAL if moving else UNEXPLAINED, left, accepted, spans, names)


def left_explained(
    problem: Problem, energy: float, noise: float, basis: proj.NullSpace, second: bool
) -> bool:
    """The verdict's test (module doc) on the motion left below ``basis``, of energy
    ``energy`` of which noise alone gives ``noise`` [rad²/s]: within the share accepted
    unexplained, or following a posture regularizer (its PD law below a ``second``-order
    stack)."""
    accepted = problem.settings.unexplained * problem.total
    if energy - problem.settings.significance * noise <= accepted:
        return True
    regularized = regularizer_test(problem, problem.regularizer, basis, second)
    return regularized is not None and regularized.follows


def _runs(flags: np.ndarray, times: np.ndarray) -> list[list[float]]:
    """``[start, end]`` times of the runs of True in ``flags``; runs with at most one False
    sample between them are joined."""
    spans: list[list[int]] = []
    for k in np.flatnonzero(flags).tolist():
        if spans and k - spans[-1][1] <= 2:
            spans[-1][1] = k
        else:
            spans.append([k, k])
    return [[float(times[a]), float(times[b])] for a, b in spans]
