"""The recognition result from the ordered tasks (the end of
:mod:`taskrec.recognition.pipeline`): each task's kind, gain, target and bookkeeping, and the
share of the motion left after the contacts and each task in turn."""

from __future__ import annotations

import numpy as np

from taskrec.models.base import Fit
from taskrec.models.exponential import ExponentialParams, gain_at_period
from taskrec.models.pd import PDParams, discrete_gains
from taskrec.recognition import projection as proj
from taskrec.recognition.confidence import confidence, numbers
from taskrec.recognition.evidence import CandidateState
from taskrec.recognition.features import target_from_final, target_json
from taskrec.recognition.priority import HOLD, Estimate
from taskrec.recognition.problem import Problem
from taskrec.recognition.result import RecognizedTask
from taskrec.recognition.verdict import HOLD as HOLD_EVIDENCE
from taskrec.recognition.verdict import NONE as NO_EVIDENCE
from taskrec.recognition.verdict import support

#: Kinds whose ``dims`` the result reports (all three axes, or the translation rows of a frame's
#: ``log6``, when the candidate names none).
_DIMS_KINDS = ("position", "com", "relative_position", "relative_position_in_a", "frame")


def recognized_task(
    cand: CandidateState,
    estimate: Estimate,
    periods: tuple[float, float] | None = None,
    fit: Fit | None = None,
) -> RecognizedTask:
    """The result entry of a task: its candidate, its estimate, its fit and bookkeeping; a
    task is moving unless its estimate is a hold (:mod:`taskrec.recognition.holds`).
    ``periods`` = (sampling period, control period) [s]: the estimate's discrete gain, at the
    sampling period, is reported at the control period (the same continuous rate). ``fit``,
    when given, is the task's fit at every sample (:mod:`taskrec.recognition.full_rate`),
    whose law the entry reports; its score stays the candidate's own."""
    series, candidate = cand.series, cand.series.candidate
    kind = series.kind
    if estimate.final is None:
        target = series.initial
    else:
        target = target_from_final(series, np.asarray(estimate.final))
    point = series.point
    dims: list[int] = []
    if kind in _DIMS_KINDS:
        dims = list(candidate.dims) if candidate.dims is not None else [0, 1, 2]
    fitted = fit if fit is not None else cand.fit
    params = fitted.params if fitted is not None else None
    rate = params.rate if isinstance(params, ExponentialParams) else None
    stiffness, damping, ratio = None, None, None
    if isinstance(params, PDParams) and estimate.source == "pd":  # gains from the PD fit
        rate, ratio = params.natural_frequency, float(params.damping_ratio)
        stiffness, damping = _reported_pd(params, periods)
    return RecognizedTask(
        name=series.name,
        kind=kind,
        frames=list(candidate.frames),
        joints=list(candidate.joints),
        dims=dims,
        gain=_reported_gain(estimate.gain, periods),
        target=None if kind == "gaze" else target_json(kind, target),
        point=None if point is None else np.asarray(point).tolist(),
        score=None if cand.fit is None else float(cand.fit.score),
        moving=cand.moving and estimate.source != HOLD,
        priority=estimate.priority,
        rate=None if rate is None else float(rate),
        explained=float(cand.explained),
        selected=cand.selected,
        estimate=estimate.source,
        stiffness=stiffness,
        damping=damping,
        damping_ratio=ratio,
        alternatives=[other.name for other in cand.alternatives],
    )


def rated_tasks(
    problem: Problem,
    ordered: list[CandidateState],
    estimates: dict[str, Estimate],
    evidence: dict[str, str],
    shares: list[float],
    periods: tuple[float, float],
    fits: dict[str, Fit] | None = None,
    weights: dict[str, float] | None = None,
) -> list[RecognizedTask]:
    """The result entries of the stack ``ordered`` (:func:`recognized_task`, with the tasks'
    fits at every sample, ``fits``) with their evidence, support and confidence
    (:mod:`taskrec.recognition.confidence`), as ``explained`` the drop of the
    remaining-motion curve ``shares`` at each, and the ``weights`` of the tasks of a weighted
    level (:mod:`taskrec.recognition.weighted_levels`), by name."""
    fits, weights = fits or {}, weights or {}
    tasks = [recognized_task(c, estimates[c.name], periods, fits.get(c.name)) for c in ordered]
    for k, (task, cand) in enumerate(zip(tasks, ordered, strict=True)):
        kind = HOLD_EVIDENCE if not task.moving else evidence[task.name]
        _rate(task, kind, cand, support(problem, ordered, cand))
        task.explained = shares[k] - shares[k + 1]
        task.weight = weights.get(task.name)
    return tasks


def unsupported_tasks(
    problem: Problem,
    ordered: list[CandidateState],
    dropped: list[tuple[CandidateState, Estimate]],
    periods: tuple[float, float],
) -> list[RecognizedTask]:
    """The result entries of the tasks left out of the stack ``ordered`` without evidence,
    each with its support beside the stack."""
    tasks = [recognized_task(c, estimate, periods) for c, estimate in dropped]
    for task, (cand, _) in zip(tasks, dropped, strict=True):
        _rate(task, NO_EVIDENCE, cand, support(problem, [*ordered, cand], cand))
    return tasks


def _rate(task: RecognizedTask, evidence: str, cand: CandidateState, share: float) -> None:
    """Set ``task``'s evidence, noise score, ``support`` and confidence; indistinguishable
    alternatives share the probability of being the true one."""
    task.evidence, task.noise_score, task.support = evidence, cand.noise_score, share
    score = task.score if task.moving else None
    alike = 1 + len(task.alternatives)
    task.confidence = confidence(numbers(evidence, score, cand.noise_score, share)) / alike


def _reported_pd(params: PDParams, periods: tuple[float, float] | None) -> tuple[float, float]:
    """``(Kp, Kd)`` of a PD fit at the control period (the discrete controller with the same
    sampled response), or at the sampling period when none is given."""
    if periods is None or periods[1] == periods[0]:
        return float(params.controller_stiffness), float(params.controller_damping)
    kp, kd = discrete_gains(params.stiffness, params.damping, periods[1], params.scheme)
    return float(kp), float(kd)


def _reported_gain(gain: float | None, periods: tuple[float, float] | None) -> float | None:
    """``gain`` [1/s] at the sampling period, converted to the control period."""
    if gain is None or periods is None:
        return gain
    return gain_at_period(gain, *periods)


def remaining_history(problem: Problem, ordered: list[CandidateState]) -> list[float]:
    """``∫‖P q̇‖² dt / ∫‖q̇‖² dt`` after the prior constraints and after each task of
    ``ordered`` in turn (``len(ordered) + 1`` shares)."""
    return [
        proj.energy(problem.weights, proj.coordinates(basis, problem.v)) / problem.total
        for basis in problem.levels(ordered)
    ]
