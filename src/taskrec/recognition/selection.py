"""The selection loop (step 3 of :mod:`taskrec.recognition.pipeline`): while significant motion
remains, push the candidate that best explains it."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from taskrec.recognition import projection as proj
from taskrec.recognition.energy_shares import shares
from taskrec.recognition.evidence import CandidateState, evidence_rank, fit_full, fully_explained
from taskrec.recognition.law import consistency
from taskrec.recognition.problem import Problem
from taskrec.recognition.regularizer import RegularizerTest, regularizer_test
from taskrec.recognition.regularizer_evidence import completing_candidate
from taskrec.tasks.frame import DEFAULT_ROWS as FRAME_ROWS

#: Shares of the motion closer than this are equal: two candidates that explain the same
#: remaining motion (the head's and the torso's orientation once the neck is explained) tie
#: exactly, up to the rounding of their projections.
TIE = 1e-9
#: Why an ``evidence_only`` selection stops when motion is left that no candidate with evidence
#: explains.
NO_EVIDENCE = "no candidate with evidence explains a significant part of the rest"
#: Candidates that combine two features rank after single features fitted as well.
COMPLEXITY = {
    "pose": 2,
    "pose_decoupled": 2,
    "relative_position": 2,
    "relative_position_in_a": 2,
}


@dataclass
class Selection:
    """What the selection loop pushed and why it stopped.

    Attributes:
        tasks: The pushed candidates, in the order they were pushed.
        criterion: Why the loop stopped (the result's ``stop.criterion``).
        complete: False when significant motion remains that no candidate explains.
        regularizer: The test that stopped the loop when the motion left follows a posture
            regularizer (:mod:`taskrec.recognition.regularizer`); None otherwise.
    """

    tasks: list[CandidateState] = field(default_factory=list)
    criterion: str = ""
    complete: bool = True
    regularizer: RegularizerTest | None = None


def complexity(cand: CandidateState) -> int:
    """1 for a single feature, 2 for one that combines two (:data:`COMPLEXITY`)."""
    return COMPLEXITY.get(cand.series.kind, 1)


def best_candidate(
    problem: Problem,
    bases: list[proj.NullSpace],
    eligible: list[tuple[CandidateState, float]],
    more_bases: Callable[[], list[proj.NullSpace]] | None = None,
) -> tuple[CandidateState, float] | None:
    """The candidate to push among the eligible ``(candidate, explained energy)``.

    Acceptable candidates are holds, moving candidates fully explained by their model, and
    moving candidates that follow the controller's law directly below some of the tasks selected
    so far (``bases``: below all of them, or below the holds and the tasks that follow the law
    at the top; a lower-priority task in conflict with them; ``more_bases``, computed only when
    needed: below all of them but one that its own model explains, which may be lower than the
    candidate, :func:`_exclusion_bases`). Holds and candidates explained by their model come
    first; among the others or among them, the simplest (a single feature before a pose or a
    relative position: Occam), then the one explaining the most remaining motion: a candidate
    dragged along by another task's motion may fit an exponential nearly as well, but it
    explains less of the motion. Without an acceptable candidate, the best-fitted moving one
    (the paper's rule), or None when the problem asks for ``evidence_only``. The law is tested
    in that order and only until a candidate passes."""

    def key(item: tuple[CandidateState, float]) -> tuple[int, float]:
        # Shares equal to TIE of the motion are one share: the first candidate of the library
        # wins (min and sorted keep the pool's order), not the rounding of its projections.
        return complexity(item[0]), -round(item[1] / problem.total / TIE)

    first = [item for item in eligible if evidence_rank(item[0]) == 0]
    if first:
        return min(first, key=key)
    extra: list[proj.NullSpace] | None = None
    for item in sorted(eligible, key=key):
        cand = item[0]
        if fully_explained(cand):
            return item
        if any(
            b is not problem.basis0 and consistency(problem, cand.series, b).consistent
            for b in bases
        ):
            cand.law_at_selection = True
            return item
        if more_bases is not None:
            extra = more_bases() if extra is None else extra
            if any(consistency(problem, cand.series, b).consistent for b in extra):
                cand.law_at_selection = True
                return item
    if problem.evidence_only:
        return None
    moving = [item for item in eligible if item[0].moving]
    if moving:
        return min(moving, key=lambda item: (item[0].score, -item[1]))
    return max(eligible, key=lambda item: item[1])


def _pushed_next(
    problem: Problem, free: list[CandidateState]
) -> Callable[[proj.NullSpace, CandidateState], proj.NullSpace]:
    """``then(basis, pushed)``: ``basis`` with the candidates of ``free`` (``pushed`` aside)
    that the selection would push next, one at a time, as :func:`best_candidate` does: while
    some hold or candidate its model explains is eligible below it, the simplest, then the one
    explaining the most (for :func:`~taskrec.recognition.regularizer_evidence.
    completing_candidate`)."""

    def then(basis: proj.NullSpace, pushed: CandidateState) -> proj.NullSpace:
        left = [c for c in free if c is not pushed and evidence_rank(c) == 0]
        while left:
            u = proj.coordinates(basis, problem.v)
            eligible, _ = _eligible(problem, basis, u, left)
            if not eligible:
                return basis
            cand = min(eligible, key=lambda item: (complexity(item[0]), -item[1]))[0]
            left.remove(cand)
            basis = proj.reduce(basis, proj.row_space(cand.series.jacobians, basis))
        return basis

    return then


def _eligible(
    problem: Problem, basis: proj.NullSpace, u: np.ndarray, free: list[CandidateState]
) -> tuple[list[tuple[CandidateState, float]], dict[str, float]]:
    """The candidates of ``free`` whose share of the motion left by ``basis`` (coordinates
    ``u``) is significant, with that share [rad²/s]; and by name, what noise alone gives each
    share [rad²/s]."""
    gains, gain_noises = shares(
        problem.weights, basis, u, [c.series.jacobians for c in free], problem.sigma_v
    )
    items = [
        (cand, float(gain))
        for cand, gain, gain_noise in zip(free, gains, gain_noises, strict=True)
        if gain > problem.threshold(float(gain_noise))
    ]
    noises = {cand.name: float(noise) for cand, noise in zip(free, gain_noises, strict=True)}
    return items, noises


def _tested_bases(
    problem: Problem, basis: proj.NullSpace, tasks: list[CandidateState]
) -> list[proj.NullSpace]:
    """The null spaces a candidate's law is tested below (:func:`best_candidate`): that of all
    the ``tasks`` selected so far (``basis``), and, when only some of them are, that of the
    holds and the tasks that follow the law at the top."""
    top = [c for c in tasks if not c.moving or (c.top and c.top.consistent)]
    bases = [basis]
    if 0 < len(top) < len(tasks):
        bases.append(problem.remaining(top)[2])
    return bases


def select(problem: Problem, pool: list[CandidateState]) -> Selection:
    """The selection loop of section III.A (module doc of the pipeline, step 3): sets the
    pushed candidates' ``explained`` and ``selected``. It stops when the motion left is at the
    noise level (within the settings' ``floor``, or the share they accept ``unexplained``, when
    larger), or follows the problem's posture regularizer
    (:mod:`taskrec.recognition.regularizer`), or when no candidate explains a significant part
    of it."""
    selection = Selection()
    basis = problem.basis0
    chosen: set[str] = conventions_only(pool)
    for cand in pool:
        cand.law_at_selection = False
    while True:
        u = proj.coordinates(basis, problem.v)
        remaining = proj.energy(problem.weights, u)
        noise = proj.noise_energy(problem.weights, basis, problem.sigma_v)
        floor, accepted = problem.settings.floor, problem.settings.unexplained
        if remaining - noise <= max(floor, accepted) * problem.total:
            selection.criterion = (
                "remaining motion at the noise level"
                if accepted <= floor
                else "remaining motion within the share accepted unexplained"
            )
            return selection
        regularized = regularizer_test(problem, problem.regularizer, basis)
        if regularized is not None and regularized.follows:
            selection.criterion = "remaining motion follows a posture regularizer"
            selection.regularizer = regularized
            return selection
        eligible, noises = _eligible(problem, basis, u, [c for c in pool if c.name not in chosen])
        if not eligible:
            selection.criterion = "no candidate explains a significant part of the rest"
            selection.complete = remaining <= problem.threshold(noise)
            return selection
        bases = _tested_bases(problem, basis, selection.tasks)
        best = best_candidate(
            problem, bases, eligible, lambda: _exclusion_bases(problem, selection.tasks)
        )
        if best is None and problem.evidence_only:
            left = [c for c in pool if c.name not in chosen]
            best = completing_candidate(
                problem, basis, eligible, left, complexity, _pushed_next(problem, left)
            )
        if best is None:
            selection.criterion = NO_EVIDENCE
            selection.complete = False
            return selection
        cand, gain = best
        cand.explained = gain / problem.total
        selection.tasks.append(cand)
        cand.selected = len(selection.tasks)
        chosen.add(cand.name)
        basis = proj.reduce(basis, proj.row_space(cand.series.jacobians, basis))
        cand.alternatives = alternatives(problem, best, eligible, noises, basis)


def alternatives(
    problem: Problem,
    best: tuple[CandidateState, float],
    eligible: list[tuple[CandidateState, float]],
    noises: dict[str, float],
    after: proj.NullSpace,
) -> list[CandidateState]:
    """The eligible candidates that explain the same motion as the one pushed, ``best``: as
    simple, acceptable by their own evidence (a hold, a fit down to the noise, or the law
    directly below the contacts), with a share that differs from its share by no more than
    the significance threshold of that difference (``κ`` times what noise gives the larger
    share, ``noises``, plus ``ε E_0``: a smaller difference is no evidence), and nothing
    significant left to explain once it is pushed (``after``). The selection still pushes one
    of them (the first of the library among those tied, :func:`best_candidate`); the result
    lists the others."""
    cand, gain = best
    close = [
        other
        for other, share in eligible
        if other is not cand
        and complexity(other) == complexity(cand)
        and (not other.moving or fully_explained(other))
        and abs(share - gain) <= problem.threshold(max(noises[cand.name], noises[other.name]))
    ]
    return [other for other in close if not problem.explains(other, after)]


def conventions_only(pool: list[CandidateState]) -> set[str]:
    """Names of the candidates the selection leaves to another convention of the same task, for
    the simplification's look-alike pass (:func:`taskrec.recognition.simplify.frame_look_alikes`)
    to decide which convention the task has:

    - the translation rows of a frame's local SE(3) error (``frame:F[012]``) whose frame's world
      position is a candidate too: the two explain the same motion where the frame does not
      turn, and a frame candidate picked by the selection could only be the convention of a
      position task or a stand-in, fitted with a target of its own, for motion another task
      drags the frame through (at σ = 1e-3 on our controller's dev draws it fits a dragged
      elbow down to the noise);
    - of a frame's pose as ``log6`` and decoupled (TSID's convention; the same rows, and the
      same freedom: both fit their target with the temporal model), the decoupled one, unless
      its model alone explains its feature down to the noise
      (:func:`~taskrec.recognition.evidence.fit_full`): by the paper's rule the task is the one
      whose feature its model explains, and a selection that asks for evidence
      (``evidence_only``) would otherwise stop at a task it has in the convention it set aside
      (a TSID hand at Kp 100 s⁻², whose ``log6`` is bent by the rotation's coupling). The
      controller's law is no such evidence: its allowance grows with the noise."""
    positions = {_frame_of(c) for c in pool if _convention(c, "position", (0, 1, 2))}
    left_out = {
        c.name for c in pool if _convention(c, "frame", FRAME_ROWS) and _frame_of(c) in positions
    }
    poses = {_frame_of(c): c for c in pool if c.series.kind == "pose"}
    for other in pool:
        if other.series.kind != "pose_decoupled" or _frame_of(other) not in poses:
            continue
        pose = poses[_frame_of(other)]
        left_out.add(pose.name if fit_full(other) and not fit_full(pose) else other.name)
    return left_out


def _frame_of(cand: CandidateState) -> str:
    """The first frame of a candidate's feature."""
    return cand.series.candidate.frames[0]


def _convention(cand: CandidateState, kind: str, rows: tuple[int, ...]) -> bool:
    """True for a candidate of ``kind`` on all its ``rows`` (listed, or None: every row)."""
    candidate = cand.series.candidate
    return candidate.kind == kind and candidate.dims in (None, rows)


def _exclusion_bases(problem: Problem, tasks: list[CandidateState]) -> list[proj.NullSpace]:
    """Null-space bases of ``tasks`` without one of those explained by their own model.

    Such a task's place in the order cannot be read from its fit: it may be below the candidate
    being tested (a damped task low in the stack, which barely disturbs it), and then the
    candidate's free directions include its rows. One null space per such task."""
    if len(tasks) < 2:
        return []  # without its only task, the basis is the top one, tested already
    free = [c for c in tasks if fit_full(c)]
    return [problem.remaining([c for c in tasks if c is not out])[2] for out in free]
