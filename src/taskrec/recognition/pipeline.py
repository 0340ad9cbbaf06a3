"""Task recognition: which tasks of a candidate library produced a motion (section III).

The algorithm, with ``q̇`` the motion's joint velocity (:mod:`taskrec.velocity`) and ``P`` the
projector onto the null space of what has been explained so far
(:mod:`taskrec.recognition.projection`); each step is a module of this package:

0. **Velocities** (:mod:`~taskrec.recognition.observation`): ``q̇`` and its noise, from every
   sample, kept on the decision grid.
1. **Prior constraints** (:mod:`~taskrec.recognition.constraints`). Contacts (given, or detected as
   frames that do not move, :mod:`taskrec.recognition.contacts`) and joints sitting at a position
   limit are removed first: ``P`` starts as the projector onto their null space.
2. **Fits** (:mod:`~taskrec.recognition.fits`). Each candidate's feature trajectory
   (:mod:`taskrec.recognition.features`) is fitted once by the temporal model (eq. 5–9,
   :class:`taskrec.models.ExponentialModel` by default); a gaze candidate's point is fitted with it
   (:mod:`taskrec.recognition.gaze_fit`). A candidate whose feature varies by less than
   ``moving_snr`` times its noise σ (plus ``resolution``) does not move: it can only be a *hold*.
3. **Selection** (:mod:`~taskrec.recognition.selection`, the loop of section III.A). While the
   remaining motion ``E = ∫‖P q̇‖² dt`` is significant, every candidate is scored by the remaining
   motion it would explain, ``E_c = E - ∫‖P' q̇‖² dt`` with ``P'`` the projector once it is added.
   Candidates that explain a significant part are eligible. Among them, the acceptable ones are
   holds, moving candidates that their model explains down to the noise, and, after those, moving
   candidates that follow the controller's law below some of the tasks selected so far (a task the
   controller damps low in the stack is no exponential; it follows the law below the tasks truly
   above it, which may leave out one that its own model explains, since such a task's place in the
   order is free and it may be lower); the simplest acceptable candidate that explains the most
   remaining motion is pushed (:func:`~taskrec.recognition.selection.best_candidate`), or, when
   none is acceptable, the moving candidate best explained by its model (smallest ``1 - R²``, the
   paper's rule). Then ``P`` is updated (recursive projector, eq. 4). The loop also stops when
   the motion left is a weighted QP's posture regularizer's (the configuration keeps its
   invariant, :mod:`~taskrec.recognition.regularizer`), which no task of the library explains.
   When the stack found does not hold, the motion is recognized again as second order
   (:mod:`~taskrec.recognition.second_order`), with tasks that have evidence only.
4. **Simplification** (:mod:`~taskrec.recognition.simplify`). The selection is greedy, so a task
   selected early can become redundant (an elbow whose motion the hand's task explains too): each
   task whose removal leaves the remaining motion insignificant (or a weighted QP's posture
   regularizer's) is dropped; two tasks are merged
   into one candidate that explains them both (position + orientation of a frame into its pose, two
   hand positions into their relative position); a task is replaced by a smaller candidate on the
   same frame, joints or CoM (``com`` by ``com[xy]``, a pose by a position, a head orientation by a
   gaze), or by one as large and simpler (a relative position by a hand's position), when that
   explains as well; and a task by a look-alike its model fits far better, with the holds of still
   features that look-alike needs (:func:`~taskrec.recognition.simplify.simplify`).
5. **Priorities** (:mod:`~taskrec.recognition.priority`, the controller-law test in
   :mod:`~taskrec.recognition.law`, holds in :mod:`~taskrec.recognition.holds`). A task at level
   ``i`` realizes ``ė* = -λ e`` exactly in the directions that the levels above leave it (the range
   of ``J_i P_{i-1}``). The tasks that realize it in all their directions directly below the
   contacts are feasible together and share priority 1, in any order; the others are ordered
   greedily, each at the level where that consistency residual is smallest, and their gain and
   target are estimated from it by linear least squares (``Π(J q̇ + λ f - c) = 0`` with
   ``c = λ x3``), since their trajectory departs from a pure exponential where the higher tasks
   block it.
   Holds are realized exactly while they constrain the moving tasks, so they come first in the top
   group. A moving task whose estimated target is its initial value (offset within ``moving_snr``
   noise σ plus ``resolution``, the test of a moving feature) is a hold that higher tasks or the
   controller's damping keep from holding exactly, and is reported as one.

6. **Verdict** (:mod:`~taskrec.recognition.verdict`, :mod:`~taskrec.recognition.confidence`,
   :mod:`~taskrec.recognition.plausibility`). Each task's evidence: a hold, its model explains
   it down to the noise, or it follows the law; tasks without (pushed by the paper's last
   resort) are left out of the stack and listed as ``unsupported``, and the stack is ordered
   again without them. When motion is left, a task and a candidate may share one level of a
   weighted QP, neither met (:mod:`~taskrec.recognition.weighted_levels`): a pair the motion
   supports joins the stack as one level with its weights. The verdict is ``explained`` when
   the tasks with evidence leave no more than the share of the motion the settings accept
   unexplained, else ``partial`` (with how much is left, and when) or ``unexplained``; each
   task gets a confidence, and the result warnings on what no robot could have run.
7. **Gains from every sample** (:mod:`~taskrec.recognition.full_rate`). Steps 2 to 6 work on
   the decision grid; each task whose gain and target come from its temporal model is fitted
   again at every sample, and reports that fit's gain, target and law.

Significance, derived from the data: with ``N`` the energy that the estimated velocity noise
alone would give to the same quantity, a remaining motion is insignificant when
``E ≤ κ N + ε E_0`` and a candidate's share is significant when ``E_c > κ N_c + ε E_0``
(``E_0 = ∫‖q̇‖² dt``; ``κ`` = ``significance`` = 3; ``ε`` = ``floor`` = 2e-3 covers what
kinematics does not model exactly: curvature over a sampling period, contact drift).
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from taskrec.arguments import require, require_items, require_names, require_optional
from taskrec.errors import MotionError, SettingsError
from taskrec.models.base import TemporalModel
from taskrec.models.exponential import ExponentialModel
from taskrec.motion import Motion
from taskrec.recognition import bookkeeping
from taskrec.recognition.assembly import rated_tasks, remaining_history, unsupported_tasks
from taskrec.recognition.candidates import (
    Candidate,
    CandidateLike,
    check_candidates,
    default_candidates,
)
from taskrec.recognition.constraints import PriorConstraints, constrain
from taskrec.recognition.damping import (
    ADOPTION_MARGIN,
    LawEstimate,
    all_consistent,
    hypotheses,
    refresh_top_tests,
    stack_law_residual,
    unsupported,
)
from taskrec.recognition.evidence import CandidateState, fit_full
from taskrec.recognition.fits import fit_pool, gaze_variants
from taskrec.recognition.full_rate import at_full_rate
from taskrec.recognition.holds import with_holds
from taskrec.recognition.observation import Observation, observe
from taskrec.recognition.plausibility import plausibility_warnings
from taskrec.recognition.priority import HOLD as HOLD_SOURCE
from taskrec.recognition.priority import Estimate, order
from taskrec.recognition.problem import UNDAMPED, Problem
from taskrec.recognition.regularizer import posture_regularizer, regularizer_test
from taskrec.recognition.result import EXPLAINED, RecognitionResult
from taskrec.recognition.second_order import (
    has_second_order,
    is_second_order,
    refit_second_order,
    use_second_order,
)
from taskrec.recognition.selection import Selection, select
from taskrec.recognition.settings import (
    RecognitionSettings,
    settings_from_dict,
    settings_to_dict,
)
from taskrec.recognition.simplify import Variants, simplify
from taskrec.recognition.verdict import HOLD, NONE, evidence_of, judge, support
from taskrec.recognition.weighted_levels import find_weighted_level, with_weighted_level
from taskrec.robot import Robot

#: Fewest samples a motion needs for recognition.
MIN_SAMPLES = 10


def recognize(
    robot: Robot,
    motion: Motion,
    contacts: Sequence[str] | None = None,
    candidates: Sequence[CandidateLike] | None = None,
    model: TemporalModel | None = None,
    settings: RecognitionSettings | None = None,
) -> RecognitionResult:
    """Recognize the stack of tasks that produced ``motion`` (the steps of the module doc).

    Args:
        robot: The robot the motion is of (its joint names must match the motion's).
        motion: The observed motion (configurations sampled in time).
        contacts: Frames held fixed (aliases or names); detected among the feet when None.
        candidates: Candidates (:class:`taskrec.recognition.candidates.Candidate`, or mappings
            ``{kind, frames|joints, dims}``); the robot's default library
            (:func:`taskrec.recognition.candidates.default_candidates`) when None.
        model: Temporal model of a task's trajectory (exponential decay by default).
        settings: Thresholds (:class:`RecognitionSettings`).

    Returns:
        The recognized stack with its verdict, the tasks left out of it, its warnings, and
        the thresholds used (``settings``)."""
    started = time.perf_counter()
    motion, settings = _checked(robot, motion, contacts, candidates, model, settings)
    model = model or ExponentialModel()
    library = _library(robot, candidates)
    observed = observe(robot, motion, settings)  # 0. velocities
    prior = constrain(robot, observed, library, contacts, settings)  # 1. prior constraints
    problem = prior.problem
    problem.regularizer = posture_regularizer(robot, observed)
    pool = fit_pool(robot, library, prior, observed, model)  # 2. fits
    variants = gaze_variants(prior, observed, model)
    second = observed if isinstance(model, ExponentialModel) else None
    law, stack = _first_or_second_order(problem, pool, variants, second)  # 3.-5.
    selection, ordered, estimates, evidence, dropped = _with_evidence(problem, stack, second)
    ordered, estimates, evidence, weights = _weighted(
        problem, pool, ordered, estimates, evidence, second
    )
    shares = remaining_history(problem, ordered)
    stop = _stop(problem, selection, ordered, shares[-1])
    verdict = judge(problem, ordered, evidence, observed.t, [cand.name for cand, _ in dropped])
    info = _info(observed, prior, contacts is not None, len(pool), model)
    info |= {"damping_law": _law_info(problem, law)}
    gain_periods = (period := observed.full_rate.period, settings.control_period or period)
    estimates, fits = at_full_rate(robot, motion, ordered, estimates, model, period)  # 7.
    tasks = rated_tasks(problem, ordered, estimates, evidence, shares, gain_periods, fits, weights)
    left_out = unsupported_tasks(problem, ordered, dropped, gain_periods)
    warnings = plausibility_warnings(robot, motion, [*tasks, *left_out], gain_periods[1])
    info["seconds"] = time.perf_counter() - started
    # fmt: off
    return RecognitionResult(
        robot.name, list(prior.contacts), tasks, shares, stop, verdict.state == EXPLAINED, info,
        settings=settings, verdict=verdict, warnings=warnings, unsupported=left_out,
    )
    # fmt: on


def _weighted(
    problem: Problem,
    pool: list[CandidateState],
    ordered: list[CandidateState],
    estimates: dict[str, Estimate],
    evidence: dict[str, str],
    controller: Observation | None,
) -> tuple[list[CandidateState], dict[str, Estimate], dict[str, str], dict[str, float]]:
    """The stack with a weighted level when one is found (step 6,
    :mod:`~taskrec.recognition.weighted_levels`), and the weights of its tasks by name; only
    with ``controller``, the observation of a motion recognized with the exponential model (a
    controller's, whose tasks follow a controller's law: :func:`_with_evidence`)."""
    level = None if controller is None else find_weighted_level(problem, pool, ordered, evidence)
    if level is None:
        return ordered, estimates, evidence, {}
    return with_weighted_level(level, ordered, estimates, evidence)


def _library(robot: Robot, candidates: Sequence[CandidateLike] | None) -> list[Candidate]:
    """The candidates asked for, checked, or the robot's default library."""
    return default_candidates(robot) if candidates is None else check_candidates(robot, candidates)


def _checked(
    robot: Robot,
    motion: Motion,
    contacts: Sequence[str] | None,
    candidates: Sequence[CandidateLike] | None,
    model: TemporalModel | None,
    settings: RecognitionSettings | None,
) -> tuple[Motion, RecognitionSettings]:
    """The arguments of :func:`recognize` checked (:func:`check_arguments`): ``motion``
    against ``robot``, with enough samples to recognize tasks, and the settings (the default
    ones when None)."""
    motion = check_arguments(robot, motion, contacts, candidates, model)
    if len(motion) < MIN_SAMPLES:
        raise MotionError(f"too few samples to recognize tasks: {len(motion)} (at least 10)")
    require_optional(settings, RecognitionSettings, "settings", _SETTINGS_HINT)
    return motion, checked_settings(settings or RecognitionSettings())


#: What the ``settings`` of :func:`recognize` must be.
_SETTINGS_HINT = "a taskrec RecognitionSettings (taskrec.load_settings)"


def check_arguments(
    robot: Robot,
    motion: Motion,
    contacts: Sequence[str] | None,
    candidates: Sequence[CandidateLike] | None,
    model: TemporalModel | None,
) -> Motion:
    """The arguments :func:`recognize` and :func:`taskrec.segment` share, checked: ``TypeError``
    for a wrong Python type (:mod:`taskrec.arguments`), else ``motion`` checked again (its
    fields may have been changed since it was made) and against ``robot``, in the model's joint
    order; :class:`~taskrec.errors.RobotError` for a contact the robot does not have."""
    require(robot, Robot, "robot", "a taskrec Robot (taskrec.load_robot)")
    require(motion, Motion, "motion", "a taskrec Motion (taskrec.Motion, taskrec.load_motion)")
    motion = Motion(motion.t, motion.q, motion.robot, motion.joint_names).check_robot(robot)
    if contacts is not None:
        for frame in require_names(contacts, "contacts", "frame name"):
            robot.frame_name(frame)
    if candidates is not None:
        require_items(
            candidates,
            (Candidate, Mapping),
            "candidates",
            "a list of candidates",
            "a Candidate or a mapping {kind, frames|joints, dims}",
        )
    require_optional(model, TemporalModel, "model", "a TemporalModel instance (taskrec.models)")
    return motion


def checked_settings(settings: RecognitionSettings) -> RecognitionSettings:
    """``settings`` when every field is of its type and in range, as a settings file's would
    be (:func:`taskrec.recognition.settings.settings_from_dict`), else
    :class:`~taskrec.errors.SettingsError` naming the field; settings whose numbers were
    given as strings come back as read from them."""
    try:
        fields = settings_to_dict(settings)
    except TypeError as exc:  # a field that cannot be copied
        raise SettingsError(f"settings: {exc}") from None
    checked = settings_from_dict(fields, "settings")
    return settings if checked == settings else checked


def _stack(
    problem: Problem, pool: list[CandidateState], variants: Variants
) -> tuple[Selection, list[CandidateState], dict[str, Estimate]]:
    """Steps 3 to 5 under the problem's damping law: selection, simplification, priorities."""
    selection = select(problem, pool)  # 3. selection
    tasks = simplify(problem, pool, selection.tasks, variants)  # 4. simplification
    ordered, estimates = order(problem, tasks)  # 5. priorities (holds after)
    return selection, ordered, estimates


_Stack = tuple[Selection, list[CandidateState], dict[str, "Estimate"]]


def _under_law(
    problem: Problem, pool: list[CandidateState], variants: Variants
) -> tuple[LawEstimate | None, _Stack]:
    """Steps 3 to 5 under the settings' damping law, or under the law estimated with the stack
    when the settings give none (:func:`_with_estimated_law`)."""
    given = problem.settings.controller
    start = given if given is not None else UNDAMPED
    if problem.law != start:  # a law estimated by an earlier run
        problem.law = start
        refresh_top_tests(problem, pool)
    stack = _stack(problem, pool, variants)
    if given is not None:
        return None, stack
    return _with_estimated_law(problem, pool, variants, stack)


def _first_or_second_order(
    problem: Problem,
    pool: list[CandidateState],
    variants: Variants,
    observed: Observation | None,
) -> tuple[LawEstimate | None, _Stack]:
    """The stack recognized first order, or, when that one does not hold, second order
    (:mod:`taskrec.recognition.second_order`: the PD fits of ``observed``'s candidates where
    their evidence prefers them, and only tasks with evidence) when that one holds, or when it
    is a second-order hypothesis (:func:`_second_order_reading`) and, as it will be reported
    (:func:`_reported_left`), leaves less of the motion unexplained than the first-order stack
    as reported, by more than the settings' ``floor`` (what kinematics does not model exactly:
    two readings that both leave less than that explain the motion alike, and the first order,
    the paper's, stays); with its damping law. ``observed`` None (a temporal model other than
    the exponential) keeps the first order. A refused second-order reading puts the first-order
    stack's bookkeeping back (:mod:`taskrec.recognition.bookkeeping`)."""
    first = _under_law(problem, pool, variants)
    if observed is None or _stack_holds(problem, first[1]):
        return first
    refit_second_order(pool, observed.t, observed.full_rate.period)
    if not has_second_order(pool):
        return first
    first_left = _reported_left(problem, first[1], observed)[1]  # its first-order fits
    kept = bookkeeping.save(problem, [*pool, *first[1][1]])
    use_second_order(pool, True)
    problem.evidence_only = True
    try:
        second = _under_law(problem, pool, variants)
    finally:
        problem.evidence_only = False
    if _stack_holds(problem, second[1]):
        return second
    reported, second_left = _reported_left(problem, second[1], observed)
    less = second_left < first_left - problem.settings.floor  # significantly less left
    if _second_order_reading(problem, second[1][1], reported) and less:
        return second
    bookkeeping.restore(problem, kept)  # the first order, as recognized
    return first


def _second_order_reading(
    problem: Problem, selected: list[CandidateState], reported: list[CandidateState]
) -> bool:
    """True when the stack ``selected`` as second order, ``reported`` once its tasks without
    evidence are left out, is a second-order hypothesis (:mod:`~taskrec.recognition.
    second_order`): it has a PD task as reported, and either each of its tasks has evidence as
    selected, or each moving task it reports is a PD one (one controller runs one order; a
    reading that mixes them, where a task without evidence was left out, is the first-order
    hypothesis with a PD fit's flexibility in place of the damping it does not model)."""
    if not any(is_second_order(c) for c in reported):
        return False
    if not unsupported(problem, selected, problem.law):
        return True
    return all(is_second_order(c) for c in reported if c.moving)


def _reported_left(
    problem: Problem, stack: _Stack, observed: Observation
) -> tuple[list[CandidateState], float]:
    """The tasks of ``stack`` as the result reports them, those without evidence or support
    left out (:func:`_with_evidence`), and the share of the motion's energy they leave."""
    ordered = _with_evidence(problem, stack, observed)[1]
    return ordered, problem.remaining(ordered)[0] / problem.total


def _stack_holds(problem: Problem, stack: _Stack) -> bool:
    """True when the selection left no significant motion, each second-order task is
    explained by its PD fit down to the noise, and each first-order task follows the
    controller's law below the tasks before it."""
    selection, ordered, _ = stack
    if not selection.complete:
        return False
    if any(is_second_order(c) and not fit_full(c) for c in ordered):
        return False
    return all_consistent(problem, ordered, problem.law)


def _with_estimated_law(
    problem: Problem, pool: list[CandidateState], variants: Variants, undamped: _Stack
) -> tuple[LawEstimate, _Stack]:
    """The damping law and the stack recognized under it (:mod:`taskrec.recognition.damping`):
    the stack found undamped when each of its tasks follows the law; else the stack again
    under each law of :func:`~taskrec.recognition.damping.hypotheses`, and the law whose own
    stack follows it best, when that beats no damping by more than
    :data:`~taskrec.recognition.damping.ADOPTION_MARGIN` allowances (a law and its stack are
    one hypothesis, judged by how well that stack follows that law)."""
    first = stack_law_residual(problem, undamped[1], problem.law)
    best, residual, stack = problem.law, first, undamped
    if all_consistent(problem, undamped[1], problem.law):
        return LawEstimate(best, residual, first, False), stack
    damped, damped_residual = best, np.inf
    for law in hypotheses(problem, undamped[1]):
        problem.law = law
        refresh_top_tests(problem, pool)
        stack = _stack(problem, pool, variants)
        tried = stack_law_residual(problem, stack[1], law)
        if tried < damped_residual:
            damped, damped_residual = law, tried
    if damped_residual < residual - ADOPTION_MARGIN:  # the margin is against no damping
        best, residual = damped, damped_residual
    if problem.law != best:  # the bookkeeping of the candidates is the last run's: redo
        problem.law = best
        refresh_top_tests(problem, pool)
        stack = _stack(problem, pool, variants)
    return LawEstimate(best, residual, first, best != UNDAMPED), stack


def _law_info(problem: Problem, law: LawEstimate | None) -> dict[str, Any]:
    """The damping law the result was recognized under: given, or estimated (with the
    residuals that decided it, :class:`taskrec.recognition.damping.LawEstimate`)."""
    threshold = problem.law.damping_threshold
    used = {
        "damping": problem.law.damping,
        "damping_threshold": None if np.isinf(threshold) else threshold,
        "estimated": law is not None,
    }
    return used if law is None else used | {"estimate": law.to_dict()}


def _with_evidence(
    problem: Problem, stack: _Stack, controller: Observation | None
) -> tuple[
    Selection,
    list[CandidateState],
    dict[str, Estimate],
    dict[str, str],
    list[tuple[CandidateState, Estimate]],
]:
    """The stack without its tasks that have no evidence or no support
    (:mod:`taskrec.recognition.verdict`, :func:`_left_out`): its selection, its tasks in
    priority order with their estimates (holds included,
    :func:`~taskrec.recognition.holds.with_holds`) and evidence, ordered again without the
    others (a task's evidence is tested below the tasks before it, so it is tested again), and
    the tasks left out, with their estimates in the stack they were found in. Without
    ``controller`` (the observation of a motion recognized with the exponential model: only a
    controller's model and law can give a task evidence; a human motion's models are
    approximate, and its tasks keep the paper's rule), no task is left out."""
    selection, ordered, estimates = stack
    settings = problem.settings
    dropped: list[tuple[CandidateState, Estimate]] = []
    estimates = with_holds(ordered, estimates, settings)
    evidence = _evidence(problem, ordered, estimates)
    out = _left_out(problem, ordered, evidence) if controller is not None else []
    while out:
        dropped += [(c, estimates[c.name]) for c in out]
        gone = {id(c) for c in out}
        ordered, estimates = order(problem, [c for c in ordered if id(c) not in gone])
        estimates = with_holds(ordered, estimates, settings)
        evidence = _evidence(problem, ordered, estimates)
        out = _left_out(problem, ordered, evidence)
    return selection, ordered, estimates, evidence, dropped


def _left_out(
    problem: Problem, ordered: list[CandidateState], evidence: dict[str, str]
) -> list[CandidateState]:
    """The tasks of ``ordered`` to leave out next: all those without evidence, else the one
    with the least support when that is below 1 (:func:`~taskrec.recognition.verdict.support`:
    what it alone explains, given the rest, is insignificant by the selection's own test, so
    the rest explains the motion as well without it; one at a time, since two tasks that
    explain the same motion each have no support while the other is there)."""
    missing = [c for c in ordered if evidence[c.name] == NONE]
    if missing or len(ordered) < 2:
        return missing
    weakest = min(ordered, key=lambda c: support(problem, ordered, c))
    return [weakest] if support(problem, ordered, weakest) < 1.0 else []


def _evidence(
    problem: Problem, ordered: list[CandidateState], estimates: dict[str, Estimate]
) -> dict[str, str]:
    """Each task's evidence (:func:`~taskrec.recognition.verdict.evidence_of`), ``hold`` for a
    moving candidate whose estimate is a hold (its target is its initial value)."""
    evidence = evidence_of(problem, ordered, problem.law)
    holds = {name: HOLD for name, estimate in estimates.items() if estimate.source == HOLD_SOURCE}
    return evidence | {name: kind for name, kind in holds.items() if name in evidence}


def _stop(
    problem: Problem, selection: Selection, ordered: list[CandidateState], left: float
) -> dict[str, Any]:
    """The result's ``stop``: why the selection stopped, the share of motion ``left`` after the
    ``ordered`` tasks and its threshold, and the posture regularizer when that motion keeps
    its invariant (:mod:`taskrec.recognition.regularizer`)."""
    remaining = problem.remaining(ordered)
    stop: dict[str, Any] = {"criterion": selection.criterion, "value": left}
    stop["threshold"] = remaining[1] / problem.total
    second = any(is_second_order(c) for c in ordered)
    regularized = regularizer_test(problem, problem.regularizer, remaining[2], second)
    if regularized is not None and regularized.follows:
        stop["regularizer"] = {"target": "first sample", "explained": regularized.explained}
        if regularized.gains is not None:
            stop["regularizer"] |= {"kp": regularized.gains[0], "kd": regularized.gains[1]}
    return stop


def _info(
    observed: Observation,
    prior: PriorConstraints,
    contacts_given: bool,
    candidates: int,
    model: TemporalModel,
) -> dict[str, Any]:
    """The result's run details (:attr:`RecognitionResult.info`), without the time taken."""
    return {
        "samples": len(observed.full_rate.v),
        "decision_samples": len(observed.grid),
        "dt": observed.full_rate.period,
        "noise_sigma_median": float(np.median(observed.velocity.sigma_q)),
        "smoothing_window": observed.full_rate.window,
        "contacts_given": contacts_given,
        "saturated_joints": prior.saturated,
        "contact_motion": {
            name: {"displacement": m.displacement, "rotation": m.rotation}
            for name, m in prior.contact_motion.items()
        },
        "candidates": candidates,
        "model": model.name,
    }
