"""The selection loop and the simplification of the selected set (steps 3 and 4 of
:mod:`taskrec.recognition`)."""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from taskrec.recognition import projection as proj
from taskrec.recognition.evidence import (
    Candidate,
    Problem,
    consistency,
    evidence_rank,
    fit_full,
    fully_explained,
)

#: A look-alike that explains the same motion with a fit this many times better (1 - R²)
#: replaces a selected task: noise-free, a gaze decays as an exponential and the neck joints
#: it moves do not, quite; under noise both scores are the noise's and nothing is swapped.
BETTER_FIT = 100.0
#: Shares of the motion closer than this are equal: two candidates that explain the same
#: remaining motion (the head's and the torso's orientation once the neck is explained) tie
#: exactly, up to the rounding of their projections.
TIE = 1e-9
#: Candidates that combine two features rank after single features fitted as well.
COMPLEXITY = {"pose": 2, "relative_position": 2}


@dataclass
class Selection:
    tasks: list[Candidate] = field(default_factory=list)
    stop: dict[str, Any] = field(default_factory=dict)
    complete: bool = True


def best_candidate(
    problem: Problem,
    bases: list[proj.NullSpace],
    eligible: list[tuple[Candidate, float]],
    more_bases: Callable[[], list[proj.NullSpace]] | None = None,
) -> tuple[Candidate, float]:
    """The candidate to push among the eligible ``(candidate, explained energy)``.

    Acceptable candidates are holds, moving candidates fully explained by their model, and
    moving candidates that follow the controller's law directly below some of the tasks selected
    so far (``bases``: below all of them, or below the holds and the tasks that follow the law
    at the top; a lower-priority task in conflict with them; ``more_bases``, computed only when
    needed: below all of them but one that its own model explains, which may be lower than the
    candidate, :func:`exclusion_bases`). Holds and candidates explained by their model come
    first; among the others or among them, the simplest (a single feature before a pose or a
    relative position: Occam), then the one explaining the most remaining motion: a candidate
    dragged along by another task's motion may fit an exponential nearly as well, but it
    explains less of the motion. Without an acceptable candidate, the best-fitted moving one
    (the paper's rule). The law is tested in that order and only until a candidate passes."""

    def key(item: tuple[Candidate, float]) -> tuple[int, float]:
        # Shares equal to TIE of the motion are one share: the first candidate of the library
        # wins (min and sorted keep the pool's order), not the rounding of its projections.
        return COMPLEXITY.get(item[0].series.kind, 1), -round(item[1] / problem.total / TIE)

    first = [item for item in eligible if evidence_rank(item[0]) == 0]
    if first:
        return min(first, key=key)
    extra: list[proj.NullSpace] | None = None
    for item in sorted(eligible, key=key):
        cand = item[0]
        if fully_explained(cand):
            return item
        if any(b is not problem.basis0 and consistency(problem, cand, b).consistent for b in bases):
            return item
        if more_bases is not None:
            extra = more_bases() if extra is None else extra
            if any(consistency(problem, cand, b).consistent for b in extra):
                return item
    moving = [item for item in eligible if item[0].moving]
    if moving:
        return min(moving, key=lambda item: (item[0].score, -item[1]))
    return max(eligible, key=lambda item: item[1])


def select(problem: Problem, pool: list[Candidate]) -> Selection:
    """The selection loop of section III.A (see the module doc, step 3)."""
    selection = Selection()
    basis = problem.basis0
    chosen: set[str] = set()
    while True:
        u = proj.coordinates(basis, problem.v)
        remaining = proj.energy(problem.weights, u)
        noise = proj.noise_energy(problem.weights, basis, problem.sigma_v)
        if remaining - noise <= problem.settings.floor * problem.total:
            selection.stop = {"criterion": "remaining motion at the noise level"}
            return selection
        free = [cand for cand in pool if cand.name not in chosen]
        gains, gain_noises = proj.shares(
            problem.weights, basis, u, [c.series.jacobians for c in free], problem.sigma_v
        )
        eligible = [
            (cand, float(gain))
            for cand, gain, gain_noise in zip(free, gains, gain_noises, strict=True)
            if gain > problem.threshold(float(gain_noise))
        ]
        if not eligible:
            selection.stop = {"criterion": "no candidate explains a significant part of the rest"}
            selection.complete = remaining <= problem.threshold(noise)
            return selection
        top = [c for c in selection.tasks if not c.moving or (c.top and c.top.consistent)]
        bases = [basis]
        if 0 < len(top) < len(selection.tasks):
            bases.append(problem.remaining(top)[2])
        best = best_candidate(
            problem, bases, eligible, lambda: exclusion_bases(problem, selection.tasks)
        )
        cand, gain = best
        cand.explained = gain / problem.total
        selection.tasks.append(cand)
        cand.selected = len(selection.tasks)
        chosen.add(cand.name)
        basis = proj.reduce(basis, proj.row_space(cand.series.jacobians, basis))


def exclusion_bases(problem: Problem, tasks: list[Candidate]) -> list[proj.NullSpace]:
    """Null-space bases of ``tasks`` without one of those explained by their own model.

    Such a task's place in the order cannot be read from its fit: it may be below the candidate
    being tested (a damped task low in the stack, which barely disturbs it), and then the
    candidate's free directions include its rows. One null space per such task."""
    if len(tasks) < 2:
        return []  # without its only task, the basis is the top one, tested already
    free = [c for c in tasks if fit_full(c)]
    return [problem.remaining([c for c in tasks if c is not out])[2] for out in free]


def simplify(
    problem: Problem,
    pool: list[Candidate],
    tasks: list[Candidate],
    variants: Callable[[Candidate], list[Candidate]] | None = None,
) -> list[Candidate]:
    """Make the selected set minimal and simple (module doc, step 4): drop what is redundant,
    merge two tasks into one candidate that explains them (a position and an orientation of a
    frame into its pose, two hand positions into their relative position), and replace a task
    by a smaller candidate on the same feature (a pose by a position, ``com`` by ``com[xy]``,
    a head orientation by a gaze; or as large and simpler: a relative position by a hand's),
    and replace a task by a look-alike of the same size, and no more complex, whose model fits
    far better (:data:`BETTER_FIT`), with the holds of still features it needs. Every change
    must leave the motion explained, and a candidate brought in must be a hold or be explained
    down to the noise.

    ``variants(c)`` gives the same candidate with other values of a parameter its fit leaves
    loose (a gaze point's depth, :mod:`taskrec.gaze_fit`): a task may be dropped, or replaced
    by a smaller one, with a variant put in place of the candidate it names."""
    tasks = list(tasks)
    alternatives = variants or (lambda cand: [])

    def redundant(cand: Candidate, rest: list[Candidate]) -> bool:
        """True when ``cand`` explains nothing significant once ``rest`` is in place."""
        return not problem.explains(cand, problem.remaining(rest)[2])

    def acceptable(cand: Candidate) -> bool:
        return all(c.name != cand.name for c in tasks) and (
            not cand.moving or fully_explained(cand)
        )

    def swap_making_redundant(cand: Candidate, rest: list[Candidate]) -> list[Candidate] | None:
        """``rest`` with a member swapped for a variant so that ``cand`` becomes redundant."""
        for k, member in enumerate(rest):
            versions = [v for v in alternatives(member) if fully_explained(v)]
            if not versions:
                continue
            others = rest[:k] + rest[k + 1 :]
            for version in versions:
                if redundant(cand, [*others, version]):
                    return [*rest[:k], version, *rest[k + 1 :]]
        return None

    for cand in sorted(tasks, key=lambda c: (c.moving, -c.score, c.explained)):
        if not any(c is cand for c in tasks):
            continue
        rest = [c for c in tasks if c is not cand]
        if not rest:
            continue
        if redundant(cand, rest):
            tasks = rest
        elif cand.moving and (swapped := swap_making_redundant(cand, rest)) is not None:
            _carry(rest, swapped)
            tasks = swapped
    merged = True
    while merged:
        merged = False
        for first, second in itertools.combinations(list(tasks), 2):
            union = anchors(first) | anchors(second)
            for other in pool:
                if not acceptable(other) or anchors(other) != union:
                    continue
                if other.series.dim > first.series.dim + second.series.dim:
                    continue
                trial = [c for c in tasks if c is not first and c is not second] + [other]
                if redundant(first, trial) and redundant(second, trial):
                    other.explained = first.explained + second.explained
                    other.selected = min(first.selected, second.selected)
                    tasks, merged = trial, True
                    break
            if merged:
                break
    for i, cand in enumerate(list(tasks)):
        for smaller in sorted(pool, key=lambda c: c.series.dim):
            size = (smaller.series.dim, COMPLEXITY.get(smaller.series.kind, 1))
            if size >= (cand.series.dim, COMPLEXITY.get(cand.series.kind, 1)):
                continue  # smaller, or as large and simpler (a hand for a relative position)
            if any(c.name == smaller.name for c in tasks):
                continue
            if not anchors(smaller) & anchors(cand):
                continue
            done = False
            for version in [smaller, *alternatives(smaller)]:
                rest = [*tasks[:i], *tasks[i + 1 :]]
                if version.moving and not follows_law(problem, version, rest):
                    continue
                trial = [*tasks[:i], version, *tasks[i + 1 :]]
                if redundant(cand, trial):
                    version.explained, version.selected = cand.explained, cand.selected
                    tasks, done = trial, True
                    break
            if done:
                break
    holds = sorted((c for c in pool if not c.moving), key=lambda c: c.series.dim)
    for cand in list(tasks):
        if not cand.moving or not any(c is cand for c in tasks):
            continue
        i = next(k for k, c in enumerate(tasks) if c is cand)
        swapped = _better_fit(cand, i, tasks, pool, holds, acceptable, redundant)
        if swapped is not None:
            tasks = swapped
    return tasks


def _better_fit(
    cand: Candidate,
    i: int,
    tasks: list[Candidate],
    pool: list[Candidate],
    holds: list[Candidate],
    acceptable: Callable[[Candidate], bool],
    redundant: Callable[[Candidate, list[Candidate]], bool],
) -> list[Candidate] | None:
    """``tasks`` with ``tasks[i] = cand`` replaced by a look-alike of the same size, and no
    more complex, whose model fits :data:`BETTER_FIT` times better and that explains the same
    motion, alone or below holds of features that do not move (a gaze explains a neck that
    turns alone only while the torso is held, which a still torso shows no sign of); only the
    holds it needs are kept."""
    for other in pool:
        if other.series.dim != cand.series.dim or not acceptable(other) or not other.moving:
            continue
        if COMPLEXITY.get(other.series.kind, 1) > COMPLEXITY.get(cand.series.kind, 1):
            continue  # never a combined feature for a single one (Occam)
        if other.score * BETTER_FIT >= cand.score:
            continue
        free = [h for h in holds if all(c.name != h.name for c in tasks)]
        for added in ([], free):
            trial = [*tasks[:i], *added, other, *tasks[i + 1 :]]
            if not redundant(cand, trial):
                continue
            for hold in list(added):  # keep only the holds it needs
                fewer = [c for c in trial if c is not hold]
                if redundant(cand, fewer):
                    trial = fewer
            other.explained, other.selected = cand.explained, cand.selected
            for hold in trial:
                if any(hold is a for a in added):
                    hold.selected = cand.selected
            return trial
    return None


def follows_law(problem: Problem, cand: Candidate, above: list[Candidate]) -> bool:
    """A moving candidate explained down to the noise, or that follows the controller's law
    below the tasks ``above`` (a task low in the stack is disturbed by the ones above it and
    is no exponential, but follows the law in the directions they leave it)."""
    if fully_explained(cand):
        return True
    return bool(above) and consistency(problem, cand, problem.remaining(above)[2]).consistent


def _carry(before: list[Candidate], after: list[Candidate]) -> None:
    """Give a variant swapped in the bookkeeping of the candidate it replaces."""
    for old, new in zip(before, after, strict=True):
        if new is not old:
            new.explained, new.selected = old.explained, old.selected


def anchors(cand: Candidate) -> set[str]:
    """What a candidate acts on: its frames, its joints, or the centre of mass."""
    entry = cand.series.entry
    if entry["kind"] == "com":
        return {"com"}
    if entry["kind"] == "posture":
        return {f"joint:{j}" for j in entry["joints"]}
    return {f"frame:{f}" for f in entry.get("frames", [])}
