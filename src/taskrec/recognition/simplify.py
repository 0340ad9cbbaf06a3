"""The simplification of the selected set (step 4 of :mod:`taskrec.recognition.pipeline`).

The selection is greedy, so a task selected early can become redundant. Five passes, each a
function from a task list to a task list, make the set minimal and simple:

0. :func:`frame_look_alikes`: a frame's world position and the translation rows of its local
   SE(3) error (``frame[012]``, :class:`taskrec.tasks.FrameTask`) are look-alikes, and so are
   two frames' relative position in world axes and in the first frame's axes, and a frame's
   pose as ``log6`` and as TSID's decoupled error; the one better explained by its model takes
   the other's place (again after the merges of pass 2, which may make a pose), and two that
   fit equally well within the noise are both reported (the kept one's ``alternatives``);
1. :func:`drop_redundant`: drop each task whose removal leaves no significant motion, or only
   a weighted QP's posture regularizer's (:func:`regularized_without`), possibly with another
   task swapped for a variant (a gaze point at another depth);
   then :func:`taskrec.recognition.hold_swap.holds_instead`: replace a moving task by holds of
   still features when they account for it (a feature dragged along by another task);
2. :func:`merge_pairs`: merge two tasks into one candidate that explains them both (position and
   orientation of a frame into its pose, two hand positions into their relative position);
3. :func:`shrink`: replace a task by a smaller candidate on the same frame, joints or CoM
   (``com`` by ``com[xy]``, a pose by a position, a head orientation by a gaze), or by one as
   large and simpler (a relative position by a hand's position), when that explains as well;
   one that was tied with the task at selection keeps the task as its alternative;
4. :func:`better_fits`: replace a moving task by a look-alike its model fits
   :data:`BETTER_FIT` times better, with the holds of still features that look-alike needs.

Every change must leave the motion explained, and no change may break a posture regularizer's
invariant the selection stopped on (:func:`keeps_regularizer`). A candidate brought in must be
a hold or be explained down to the noise, or, in passes 0 and 2 below a second-order stack whose
motion left follows an inverse-dynamics QP's regularizer, a PD fit with which that law still
holds (:func:`_pd_by_law`, :func:`_law_kept`). A candidate that takes a task's place takes its
bookkeeping (``explained``, ``selected``).
"""

from __future__ import annotations

import itertools
from collections.abc import Callable

from taskrec.models.evidence import parameter_count
from taskrec.recognition.conventions import better_explained, tied
from taskrec.recognition.evidence import CandidateState, fully_explained
from taskrec.recognition.hold_swap import holds_instead
from taskrec.recognition.law import consistency
from taskrec.recognition.problem import Problem
from taskrec.recognition.regularizer import regularizer_test
from taskrec.recognition.second_order import is_second_order
from taskrec.recognition.selection import complexity
from taskrec.tasks.frame import DEFAULT_ROWS as FRAME_ROWS

#: A look-alike that explains the same motion with a fit this many times better (1 - R²)
#: replaces a selected task: noise-free, a gaze decays as an exponential and the neck joints
#: it moves do not, quite; under noise both scores are the noise's and nothing is swapped.
BETTER_FIT = 100.0

#: ``variants(c)``: the same candidate with other values of a parameter its fit leaves loose.
Variants = Callable[[CandidateState], list[CandidateState]]


def _no_variants(cand: CandidateState) -> list[CandidateState]:
    """No variants for any candidate."""
    return []


def simplify(
    problem: Problem,
    pool: list[CandidateState],
    tasks: list[CandidateState],
    variants: Variants | None = None,
) -> list[CandidateState]:
    """Make the selected ``tasks`` minimal and simple: the passes of the module doc, in order,
    over candidates of ``pool``.

    ``variants(c)`` gives the same candidate with other values of a parameter its fit leaves
    loose (a gaze point's depth, :mod:`taskrec.recognition.gaze_fit`): a task may be dropped, or
    replaced by a smaller one, with a variant put in place of the candidate it names."""
    alternatives = variants or _no_variants
    tasks = frame_look_alikes(problem, pool, tasks)
    tasks = drop_redundant(problem, tasks, alternatives)
    tasks = holds_instead(problem, pool, tasks)
    tasks = frame_look_alikes(problem, pool, merge_pairs(problem, pool, tasks))
    tasks = shrink(problem, pool, tasks, alternatives)
    return better_fits(problem, pool, tasks)


def anchors(cand: CandidateState) -> set[str]:
    """What a candidate acts on: its frames, its joints, or the centre of mass."""
    candidate = cand.series.candidate
    if candidate.kind == "com":
        return {"com"}
    if candidate.kind == "posture":
        return {f"joint:{j}" for j in candidate.joints}
    return {f"frame:{f}" for f in candidate.frames}


def redundant(problem: Problem, cand: CandidateState, rest: list[CandidateState]) -> bool:
    """True when ``cand`` explains nothing significant once ``rest`` is in place."""
    return not problem.explains(cand, problem.remaining(rest)[2])


def _follows_law(problem: Problem, cand: CandidateState, above: list[CandidateState]) -> bool:
    """A moving candidate explained down to the noise, or that follows the controller's law
    below the tasks ``above`` (a task low in the stack is disturbed by the ones above it and
    is no exponential, but follows the law in the directions they leave it)."""
    if fully_explained(cand):
        return True
    if not above:
        return False
    return consistency(problem, cand.series, problem.remaining(above)[2]).consistent


def _acceptable(cand: CandidateState, tasks: list[CandidateState]) -> bool:
    """A candidate that may be brought into ``tasks``: not in them (by name), and a hold or
    explained down to the noise."""
    return all(c.name != cand.name for c in tasks) and (not cand.moving or fully_explained(cand))


def _take_place(new: CandidateState, old: CandidateState) -> None:
    """Give ``new``, which replaces ``old`` in the set, the bookkeeping of ``old``."""
    new.explained, new.selected = old.explained, old.selected


def _contains(tasks: list[CandidateState], cand: CandidateState) -> bool:
    """True when ``cand`` itself (not only its name) is one of ``tasks``."""
    return any(c is cand for c in tasks)


# --- pass 0: a frame's position or the translation rows of its SE(3) error ---------------------


def _look_alike_key(cand: CandidateState) -> tuple[str, str] | None:
    """``(kind, frames)`` of a world position of a frame on all three axes or of a frame
    candidate on the translation rows, of a relative position of two frames in world axes
    or in the first frame's axes (the same task while that frame does not turn), and of a
    frame's pose as ``log6`` or decoupled (the same rows; the errors differ by terms of order
    ``|θ| |Δp|``); None for other candidates."""
    candidate = cand.series.candidate
    whole = candidate.dims in (None, (0, 1, 2))
    if candidate.kind == "position" and whole:
        return "position", candidate.frames[0]
    if candidate.kind == "frame" and candidate.dims in (None, FRAME_ROWS):
        return "frame", candidate.frames[0]
    if candidate.kind in ("relative_position", "relative_position_in_a") and whole:
        return candidate.kind, ",".join(candidate.frames)
    if candidate.kind in ("pose", "pose_decoupled"):
        return candidate.kind, candidate.frames[0]
    return None


def frame_look_alikes(
    problem: Problem, pool: list[CandidateState], tasks: list[CandidateState]
) -> list[CandidateState]:
    """``tasks`` with each moving world position of a frame replaced by the translation rows of
    its local SE(3) error (``frame[012]`` of the same frame), or the reverse, when the
    look-alike of ``pool`` is explained by its model better (smaller ``1 - R²``) and explains
    the same motion in its place; likewise a relative position in world axes and in the first
    frame's (``R_Aᵀ (p_B - p_A)``, which differs from it by frame A's rotation only).

    Why the fit scores decide: the two are the same task when the frame does not rotate (the
    log's translation rows are then ``R*ᵀ (p - p*)``) and differ by the rotation's coupling
    ``V⁻¹(θ)`` otherwise. With an orientation or any task that turns the frame also in the set,
    both row spaces together with it span the same joint motion, so what the motion explains
    cannot tell them apart; what does is the paper's rule, the task whose feature its model
    explains best: under the true one the feature is an exponential, and the look-alike's is
    bent by the rotation. Scores within
    :data:`~taskrec.recognition.evidence.SCORE_FLOOR` of each other (what kinematics leaves even
    to the true task's model, below which fits count as equally full; a frame that barely turns
    gives the two features one up to a rotation) keep the world position, which assumes nothing
    of the uncontrolled target rotation, and so do two fits neither of which explains its
    feature (:func:`~taskrec.recognition.conventions.scores_decide`); either way the other is
    listed as its alternative."""
    tasks = list(tasks)
    regularized = _follows_pd_regularizer(problem, tasks)
    for cand in list(tasks):
        key = _look_alike_key(cand)
        if key is None or not cand.moving or not _contains(tasks, cand):
            continue
        for other in pool:
            other_key = _look_alike_key(other)
            if other_key is None or other_key[1] != key[1] or other_key[0] == key[0]:
                continue
            if not other.moving:
                continue
            if not (_acceptable(other, tasks) or _pd_by_law(other, tasks, regularized)):
                continue
            i = next(k for k, c in enumerate(tasks) if c is cand)
            trial = [*tasks[:i], other, *tasks[i + 1 :]]
            if not better_explained(other, cand):
                if tied(other, cand) and explained_without(problem, cand, trial):
                    _add_alternative(cand, other)  # a tie kept by ``cand``: both reported
                continue
            if explained_without(problem, cand, trial) and _law_kept(problem, other, trial):
                _take_place(other, cand)
                _inherit_alternatives(other, cand, tied(other, cand))
                other.law_at_selection = other.law_at_selection or not fully_explained(other)
                tasks = trial
                break
    return tasks


def _inherit_alternatives(new: CandidateState, old: CandidateState, tied: bool) -> None:
    """Give ``new``, which takes ``old``'s place in the set, ``old``'s alternatives (``new``
    itself left out), and ``old`` among them when the two are ``tied``."""
    kept = [c for c in old.alternatives if c.name != new.name]
    new.alternatives = [*kept, old] if tied else kept


def _add_alternative(kept: CandidateState, other: CandidateState) -> None:
    """List ``other`` among the alternatives of ``kept``, the task that stays in the set: the
    two explain the same motion and neither's model explains its feature better."""
    if all(c.name != other.name for c in kept.alternatives):
        kept.alternatives = [*kept.alternatives, other]


# --- pass 1: drop ------------------------------------------------------------------------------


def drop_redundant(
    problem: Problem, tasks: list[CandidateState], variants: Variants = _no_variants
) -> list[CandidateState]:
    """``tasks`` without the redundant ones: holds first, then the worst-fitted and least
    explaining moving tasks, each dropped when the others explain what it does, or when they do
    once one of them is swapped for a variant (the variant takes the swapped task's place)."""
    tasks = list(tasks)
    for cand in sorted(tasks, key=lambda c: (c.moving, -c.score, c.explained)):
        if not _contains(tasks, cand):
            continue
        rest = [c for c in tasks if c is not cand]
        if not rest:
            continue
        if explained_without(problem, cand, rest):
            tasks = rest
        elif cand.moving:
            swapped = _swap_making_redundant(problem, cand, rest, variants)
            if swapped is not None:
                for old, new in zip(rest, swapped, strict=True):
                    if new is not old:
                        _take_place(new, old)
                tasks = swapped
    return tasks


def explained_without(problem: Problem, cand: CandidateState, rest: list[CandidateState]) -> bool:
    """True when ``rest`` accounts for the motion of ``cand``: it is redundant
    (:func:`redundant`) and takes no regularizer's motion away (:func:`keeps_regularizer`), or
    a weighted QP's posture regularizer explains what it adds (:func:`regularized_without`)."""
    if redundant(problem, cand, rest):
        return keeps_regularizer(problem, cand, rest)
    return regularized_without(problem, cand, rest)


def keeps_regularizer(problem: Problem, cand: CandidateState, rest: list[CandidateState]) -> bool:
    """False when below ``rest`` with ``cand`` the motion keeps a weighted QP's posture
    regularizer's invariant (:mod:`taskrec.recognition.regularizer`) and below ``rest`` alone it
    does not. The selection may stop on that invariant with more motion left than its floor
    (the regularizer's own motion), and :func:`redundant` measures what ``cand`` explains
    against that floor: a hold (which explains nothing and blocks the directions the
    regularizer would have moved) or a task whose motion is under the floor could then go and
    leave the motion explained by nothing (a CoM held on three axes shrunk to two, the third
    free to a regularizer that did not move it). Every change of the simplification must leave
    the motion as explained as the selection left it."""
    if problem.regularizer is None:
        return True
    with_it = regularizer_test(problem, problem.regularizer, problem.remaining([*rest, cand])[2])
    if with_it is None or not with_it.follows:
        return True
    without = regularizer_test(problem, problem.regularizer, problem.remaining(rest)[2])
    return without is not None and without.follows


def regularized_without(problem: Problem, cand: CandidateState, rest: list[CandidateState]) -> bool:
    """True when ``cand`` is a moving task whose motion a weighted QP's posture regularizer
    accounts for: below ``rest`` alone, the motion keeps the regularizer's invariant
    (:mod:`taskrec.recognition.regularizer`), the test that ends the selection. Such a QP moves
    every feature its tasks' null space carries back towards the reference posture, and a
    greedy selection takes the feature that moved most first (a torso swayed by the hands'
    tasks, fitted by a PD model's two poles); without the task the free directions it blocked
    would carry a posture error, and the invariant would fail by orders of magnitude."""
    if not cand.moving or problem.regularizer is None:
        return False
    test = regularizer_test(problem, problem.regularizer, problem.remaining(rest)[2])
    return test is not None and test.follows


def _swap_making_redundant(
    problem: Problem, cand: CandidateState, rest: list[CandidateState], variants: Variants
) -> list[CandidateState] | None:
    """``rest`` with a member swapped for one of its variants explained down to the noise, so
    that ``cand`` becomes redundant; None when no such swap exists."""
    for k, member in enumerate(rest):
        versions = [v for v in variants(member) if fully_explained(v)]
        if not versions:
            continue
        others = rest[:k] + rest[k + 1 :]
        for version in versions:
            if redundant(problem, cand, [*others, version]):
                return [*rest[:k], version, *rest[k + 1 :]]
    return None


# --- pass 2: merge -----------------------------------------------------------------------------


def merge_pairs(
    problem: Problem, pool: list[CandidateState], tasks: list[CandidateState]
) -> list[CandidateState]:
    """``tasks`` with pairs merged, as long as one can be: two tasks are replaced by a
    candidate of ``pool`` on exactly their frames, joints or CoM, no larger than both together
    in components and in its temporal model's parameters (:func:`model_size`), that makes both
    redundant (it explains the sum of their shares, and is selected when the
    first of them was)."""
    tasks = list(tasks)
    while (merged := _merge_once(problem, pool, tasks)) is not None:
        tasks = merged
    return tasks


def model_size(cand: CandidateState) -> int:
    """Parameters of a task's temporal model (:func:`taskrec.models.parameter_count`); 0 for a
    hold, which has none.

    A merge is a simplification only when the merged task's description is no longer than the
    pair's: a PD model with free initial velocities (``2 + 3m`` parameters) fits any two
    exponentials of rates ``a`` and ``b`` on disjoint components as one overdamped response
    with poles ``-a``, ``-b``, so without this count a position over an orientation of the
    same frame would read as one second-order pose."""
    return 0 if cand.fit is None else parameter_count(cand.fit)


def _merge_once(
    problem: Problem, pool: list[CandidateState], tasks: list[CandidateState]
) -> list[CandidateState] | None:
    """``tasks`` with the first mergeable pair merged (:func:`merge_pairs`), or None."""
    regularized = _follows_pd_regularizer(problem, tasks)
    for first, second in itertools.combinations(list(tasks), 2):
        union = anchors(first) | anchors(second)
        for other in pool:
            if anchors(other) != union:
                continue
            if not (_acceptable(other, tasks) or _pd_by_law(other, tasks, regularized)):
                continue
            if other.series.dim > first.series.dim + second.series.dim:
                continue
            if model_size(other) > model_size(first) + model_size(second):
                continue
            trial = [c for c in tasks if c is not first and c is not second] + [other]
            both = redundant(problem, first, trial) and redundant(problem, second, trial)
            if both and _law_kept(problem, other, trial):
                other.explained = first.explained + second.explained
                other.selected = min(first.selected, second.selected)
                other.law_at_selection = other.law_at_selection or not fully_explained(other)
                return trial
    return None


def _follows_pd_regularizer(problem: Problem, tasks: list[CandidateState]) -> bool:
    """Whether below ``tasks``, a second-order stack, the motion follows an inverse-dynamics
    QP's posture regularizer's PD law (:mod:`taskrec.recognition.pd_regularizer`) and not a
    kinematic QP's invariant."""
    if problem.regularizer is None or not any(is_second_order(c) for c in tasks):
        return False
    basis = problem.remaining(tasks)[2]
    test = regularizer_test(problem, problem.regularizer, basis, second_order=True)
    return test is not None and test.gains is not None and test.follows


def _law_kept(problem: Problem, other: CandidateState, trial: list[CandidateState]) -> bool:
    """Whether ``other``, brought into ``trial``, has evidence there: a hold or a fit down to the
    noise, or the regularizer's PD law still holding below ``trial``, and a kinematic QP's
    invariant not (:func:`_follows_pd_regularizer`: with it, the stack is a first-order one, and
    a kinematic QP's free joints, left still, follow any PD law towards ``q_0``)."""
    return _acceptable(other, []) or _follows_pd_regularizer(problem, trial)


def _pd_by_law(other: CandidateState, tasks: list[CandidateState], regularized: bool) -> bool:
    """Whether ``other``, a PD fit not explained down to the noise, may take the place of tasks
    of ``tasks`` (merge two, or stand for a look-alike) when the motion below them follows the
    regularizer's PD law (``regularized``). A task of an inverse-dynamics QP's weighted level is
    pulled by that regularizer, so its fit keeps ``1 - R²`` above the floor (1e-5 to 1e-4); its
    evidence is the controller's law, as for the selection
    (:mod:`taskrec.recognition.regularizer_evidence`), and a replacement that makes the tasks
    it replaces redundant leaves the same rows, so the law still holds below it."""
    return regularized and is_second_order(other) and all(c.name != other.name for c in tasks)


# --- pass 3: shrink ----------------------------------------------------------------------------


def shrink(
    problem: Problem,
    pool: list[CandidateState],
    tasks: list[CandidateState],
    variants: Variants = _no_variants,
) -> list[CandidateState]:
    """``tasks`` with each task, in turn, replaced by the first smaller candidate of ``pool``
    (fewer components, or as many and simpler) on a common frame, joint or the CoM, or one of
    its variants, that follows the law below the other tasks and makes it redundant (or leaves
    only a posture regularizer's motion, :func:`explained_without`)."""
    tasks = list(tasks)
    for i, cand in enumerate(list(tasks)):
        replaced = _shrink_one(problem, pool, tasks, i, cand, variants)
        if replaced is not None:
            tasks = replaced
    return tasks


def _shrink_one(
    problem: Problem,
    pool: list[CandidateState],
    tasks: list[CandidateState],
    i: int,
    cand: CandidateState,
    variants: Variants,
) -> list[CandidateState] | None:
    """``tasks`` with ``tasks[i]`` (originally ``cand``) replaced by a smaller candidate
    (:func:`shrink`), or None."""
    rest = [*tasks[:i], *tasks[i + 1 :]]
    for smaller in sorted(pool, key=lambda c: c.series.dim):
        if (smaller.series.dim, complexity(smaller)) >= (cand.series.dim, complexity(cand)):
            continue  # smaller, or as large and simpler (a hand for a relative position)
        if any(c.name == smaller.name for c in tasks):
            continue
        if not anchors(smaller) & anchors(cand):
            continue
        for version in [smaller, *variants(smaller)]:
            if version.moving and not _follows_law(problem, version, rest):
                continue
            trial = [*tasks[:i], version, *tasks[i + 1 :]]
            if explained_without(problem, cand, trial):
                _take_place(version, cand)
                _keep_tie(version, cand)
                return trial
    return None


def _keep_tie(new: CandidateState, old: CandidateState) -> None:
    """When ``new``, which replaces ``old``, was one of ``old``'s alternatives (the selection
    found the two explaining the same motion within the significance of their difference,
    :func:`taskrec.recognition.selection.alternatives`), the data did not choose ``new``, the
    preference for fewer components did: ``old`` and its other alternatives become ``new``'s, as
    when the selection pushes the smaller one first."""
    if any(c.name == new.name for c in old.alternatives):
        _inherit_alternatives(new, old, tied=True)


# --- pass 4: better fits -----------------------------------------------------------------------


def better_fits(
    problem: Problem, pool: list[CandidateState], tasks: list[CandidateState]
) -> list[CandidateState]:
    """``tasks`` with each moving task, in turn, replaced by a look-alike of ``pool`` its model
    fits far better, with the holds of ``pool`` it needs (:func:`_better_fit`)."""
    tasks = list(tasks)
    holds = sorted((c for c in pool if not c.moving), key=lambda c: c.series.dim)
    for cand in list(tasks):
        if not cand.moving or not _contains(tasks, cand):
            continue
        i = next(k for k, c in enumerate(tasks) if c is cand)
        swapped = _better_fit(problem, cand, i, tasks, pool, holds)
        if swapped is not None:
            tasks = swapped
    return tasks


def _better_fit(
    problem: Problem,
    cand: CandidateState,
    i: int,
    tasks: list[CandidateState],
    pool: list[CandidateState],
    holds: list[CandidateState],
) -> list[CandidateState] | None:
    """``tasks`` with ``tasks[i] = cand`` replaced by a look-alike of the same size, and no
    more complex, whose model fits :data:`BETTER_FIT` times better and that explains the same
    motion, alone or below holds of features that do not move (a gaze explains a neck that
    turns alone only while the torso is held, which a still torso shows no sign of); only the
    holds it needs are kept."""
    for other in pool:
        if other.series.dim != cand.series.dim or not _acceptable(other, tasks):
            continue
        if not other.moving or complexity(other) > complexity(cand):
            continue  # never a combined feature for a single one (Occam)
        if other.score * BETTER_FIT >= cand.score:
            continue
        free = [h for h in holds if all(c.name != h.name for c in tasks)]
        for added in ([], free):
            trial = [*tasks[:i], *added, other, *tasks[i + 1 :]]
            if not redundant(problem, cand, trial):
                continue
            for hold in list(added):  # keep only the holds it needs
                fewer = [c for c in trial if c is not hold]
                if redundant(problem, cand, fewer):
                    trial = fewer
            _take_place(other, cand)
            for hold in trial:
                if _contains(added, hold):
                    hold.selected = cand.selected
            return trial
    return None
