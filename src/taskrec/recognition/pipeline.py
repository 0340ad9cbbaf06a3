"""Task recognition: which tasks of a candidate library produced a motion (section III).

The algorithm, with ``q̇`` the motion's joint velocity (:mod:`taskrec.velocity`) and ``P`` the
projector onto the null space of what has been explained so far (:mod:`taskrec.projection`):

1. **Prior constraints.** Contacts (given, or detected as frames that do not move,
   :mod:`taskrec.contacts`) and joints sitting at a position limit are removed first: ``P`` starts
   as the projector onto their null space.
2. **Fits.** Each candidate's feature trajectory (:mod:`taskrec.features`) is fitted once by the
   temporal model (eq. 5–9, :class:`taskrec.models.ExponentialModel` by default); a gaze
   candidate's point is fitted with it (:mod:`taskrec.gaze_fit`). A candidate whose feature
   varies by less than ``moving_snr`` times its noise σ (plus ``resolution``) does not move: it
   can only be a *hold*.
3. **Selection** (the loop of section III.A). While the remaining motion ``E = ∫‖P q̇‖² dt`` is
   significant, every candidate is scored by the remaining motion it would explain,
   ``E_c = E - ∫‖P' q̇‖² dt`` with ``P'`` the projector once it is added. Candidates that explain
   a significant part are eligible. Among them, the acceptable ones are holds, moving
   candidates that their model explains down to the noise, and, after those, moving candidates
   that follow the controller's law below some of the tasks selected so far (a task the
   controller damps low in the stack is no exponential; it follows the law below the tasks
   truly above it, which may leave out one that its own model explains, since such a task's
   place in the order is free and it may be lower); the simplest acceptable candidate
   that explains the most remaining motion is pushed (:func:`best_candidate`), or, when none is
   acceptable, the moving candidate best explained by its model (smallest ``1 - R²``, the
   paper's rule). Then ``P`` is updated (recursive projector, eq. 4).
4. **Simplification.** The selection is greedy, so a task selected early can become redundant
   (an elbow whose motion the hand's task explains too): each task whose removal leaves the
   remaining motion insignificant is dropped; two tasks are merged into one candidate that
   explains them both (position + orientation of a frame into its pose, two hand positions into
   their relative position); a task is replaced by a smaller candidate on the same frame, joints
   or CoM (``com`` by ``com[xy]``, a pose by a position, a head orientation by a gaze), or by
   one as large and simpler (a relative position by a hand's position), when that explains as
   well; and a task by a look-alike its model fits far better, with the holds of still
   features that look-alike needs (:func:`simplify`).
5. **Priorities.** A task at level ``i`` realizes ``ė* = -λ e`` exactly in the directions that the
   levels above leave it (the range of ``J_i P_{i-1}``). The tasks that realize it in all their
   directions directly below the contacts are feasible together and share priority 1, in any
   order; the others are ordered greedily, each at the level where that consistency residual
   is smallest, and their gain and target are estimated from it by linear least squares
   (``Π(J q̇ + λ f - c) = 0`` with ``c = λ x3``), since their trajectory departs from a pure
   exponential where the higher tasks block it. Holds are realized exactly while they constrain
   the moving tasks, so they come first in the top group. A moving task whose estimated target
   is its initial value (offset within ``moving_snr`` noise σ plus ``resolution``, the test of a
   moving feature) is a hold that higher tasks or the controller's damping keep from holding
   exactly, and is reported as one.

Significance, derived from the data: with ``N`` the energy that the estimated velocity noise
alone would give to the same quantity, a remaining motion is insignificant when
``E ≤ κ N + ε E_0`` and a candidate's share is significant when ``E_c > κ N_c + ε E_0``
(``E_0 = ∫‖q̇‖² dt``; ``κ`` = ``significance`` = 3; ``ε`` = ``floor`` = 2e-3 covers what
kinematics does not model exactly: curvature over a sampling period, contact drift).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from taskrec.errors import MotionError, StillMotionError, TaskrecError
from taskrec.models.base import TemporalModel
from taskrec.models.exponential import ExponentialModel
from taskrec.motion import Motion
from taskrec.recognition import projection as proj
from taskrec.recognition.candidates import check_candidates, default_candidates
from taskrec.recognition.contacts import FrameMotion, frame_motion
from taskrec.recognition.evidence import Candidate, Problem, consistency
from taskrec.recognition.features import (
    FeatureSeries,
    candidate_kinematics,
    feature_noise,
    target_from_final,
    target_json,
)
from taskrec.recognition.gaze_fit import (
    default_point,
    depth_variants,
    fit_gaze_point,
    gaze_series,
    refine_depth,
)
from taskrec.recognition.priority import Estimate, order
from taskrec.recognition.result import RecognitionResult, RecognizedTask
from taskrec.recognition.selection import select, simplify
from taskrec.recognition.settings import RecognitionSettings
from taskrec.robot import Robot, position_limits
from taskrec.velocity import JointVelocity, decision_grid, joint_velocities, on_grid

#: Fewest samples a motion needs for recognition.
MIN_SAMPLES = 10
#: Frame aliases checked as contacts when the user names none.
CONTACT_CANDIDATES = ("left_foot", "right_foot")


def recognize(
    robot: Robot,
    motion: Motion,
    contacts: Sequence[str] | None = None,
    candidates: Sequence[dict[str, Any]] | None = None,
    model: TemporalModel | None = None,
    settings: RecognitionSettings | None = None,
) -> RecognitionResult:
    """Recognize the stack of tasks that produced ``motion``.

    Args:
        robot: The robot the motion is of (its joint names must match the motion's).
        motion: The observed motion (configurations sampled in time).
        contacts: Frames held fixed (aliases or frame names); detected among the feet when None;
            ``[]`` for none.
        candidates: Candidate entries ``{kind, frames|joints, dims}``; the robot's default library
            (:func:`taskrec.candidates.default_candidates`) when None.
        model: Temporal model of a task's trajectory (exponential decay by default).
        settings: Thresholds (:class:`RecognitionSettings`).

    Returns:
        The recognized stack; ``complete`` is False when motion remains that no candidate explains.
    """
    started = time.perf_counter()
    settings = settings or RecognitionSettings()
    model = model or ExponentialModel()
    motion = motion.check_robot(robot)
    if len(motion) < MIN_SAMPLES:
        raise MotionError(f"too few samples to recognize tasks: {len(motion)} (at least 10)")
    entries = (
        default_candidates(robot) if candidates is None else check_candidates(robot, candidates)
    )
    full_rate = joint_velocities(robot, motion, settings.window)
    grid = decision_grid(len(motion), motion.dt, settings.decision_step)
    velocity = on_grid(full_rate, grid)
    at_limit = limit_samples(robot, motion, full_rate)
    motion = Motion(motion.t[grid], motion.q[grid], motion.robot, motion.joint_names)
    frame_names = _contact_frames(robot, contacts)
    gaze_frames = [e["frames"][0] for e in entries if e["kind"] == "gaze"]
    path_frames = list(dict.fromkeys([*frame_names, *gaze_frames]))
    prepared = candidate_kinematics(robot, motion, entries, path_frames)
    paths = {name: prepared.path(name) for name in path_frames}
    found = _contacts(robot, contacts, frame_names, paths, velocity)
    contact_set = {robot.frame_name(f) for f in found}
    series = prepared.series(robot, lambda entry: not _on_contacts(robot, entry, contact_set))
    t = motion.t - motion.t[0]
    on_decisions = {name: flags[grid] for name, flags in at_limit.items()}
    constraints, saturated = prior_constraints(robot, len(grid), on_decisions, found, paths)
    problem = _problem(robot, velocity, constraints, settings)
    pool: list[Candidate] = []
    for entry in entries:
        if _on_contacts(robot, entry, contact_set):
            continue
        if entry["kind"] == "gaze":
            s = _gaze_candidate(entry, t, paths[entry["frames"][0]], problem, velocity)
        else:
            s = next(x for x in series if x.name == entry["name"])
        pool.append(_fit(s, t, velocity, model, settings))
    for cand in pool:
        if cand.moving:  # a hold's place is the top: it needs no test of the law
            cand.top = consistency(problem, cand, problem.basis0)
    selection = select(problem, pool)
    variants = _gaze_variants(paths, t, problem, velocity, model)
    tasks = simplify(problem, pool, selection.tasks, variants)
    ordered, estimates = order(problem, tasks)
    for cand in ordered:
        if cand.moving and _holds_its_value(cand, estimates[cand.name], settings):
            cand.moving = False
            estimates[cand.name] = Estimate(estimates[cand.name].priority, None, None, "hold")
    result_tasks = [_recognized(c, estimates[c.name], motion.dt) for c in ordered]
    shares = _remaining_history(problem, ordered)
    final = shares[-1]
    stop = dict(selection.stop)
    stop.update(value=final, threshold=problem.remaining(ordered)[1] / problem.total)
    complete = final <= stop["threshold"]
    info = {
        "samples": len(full_rate.v),
        "decision_samples": len(grid),
        "dt": full_rate.period,
        "noise_sigma_median": float(np.median(velocity.sigma_q)),
        "smoothing_window": full_rate.window,
        "contacts_given": contacts is not None,
        "saturated_joints": saturated,
        "candidates": len(pool),
        "model": model.name,
        "seconds": time.perf_counter() - started,
    }
    return RecognitionResult(
        robot.name, list(found), result_tasks, shares, stop, complete and selection.complete, info
    )


def _contact_frames(robot: Robot, contacts: Sequence[str] | None) -> list[str]:
    if contacts is None:
        if not robot.has_free_flyer:
            return []
        return [c for c in CONTACT_CANDIDATES if c in robot.aliases]
    if isinstance(contacts, str):
        raise TaskrecError("contacts must be a list of frame names, not a string")
    names = [str(c) for c in contacts]
    for name in names:
        robot.frame_name(name)
    if len(set(names)) != len(names):
        raise TaskrecError(f"a contact is listed twice: {names}")
    return names


def _contacts(
    robot: Robot,
    contacts: Sequence[str] | None,
    frames: list[str],
    paths: dict[str, Any],
    velocity: JointVelocity,
) -> list[str]:
    """The contacts: the given ones, checked to be fixed, or the fixed ones among ``frames``."""
    found: list[str] = []
    for name in frames:
        measured: FrameMotion = frame_motion(paths[name], velocity.sigma_q)
        if measured.fixed:
            found.append(name)
        elif contacts is not None:
            raise MotionError(
                f"contact '{name}' moves ({measured.displacement * 1e3:.1f} mm, "
                f"{measured.rotation:.3f} rad) during the motion; a contact must stay fixed"
            )
    return found


def _on_contacts(robot: Robot, entry: dict[str, Any], contact_set: set[str]) -> bool:
    """True for a candidate whose frames are all contacts (it cannot move)."""
    frames = entry.get("frames") or []
    return bool(frames) and all(robot.frame_name(f) in contact_set for f in frames)


def _gaze_candidate(
    entry: dict[str, Any],
    t: np.ndarray,
    path: Any,
    problem: Problem,
    velocity: JointVelocity,
) -> FeatureSeries:
    """The gaze candidate's series, its point fitted when the frame turns (image-plane fit,
    then the depth that best follows the controller's law below the prior constraints,
    :func:`taskrec.gaze_fit.refine_depth`)."""
    settings = problem.settings
    rotation = feature_noise(path.jacobians[:, 3:], velocity.sigma_q)
    angles = np.array([np.linalg.norm(r[:, 0] - path.rotations[0][:, 0]) for r in path.rotations])
    if float(angles.max()) <= settings.moving_snr * float(np.linalg.norm(rotation)) + (
        settings.resolution
    ):
        return gaze_series(entry, path, default_point(path))

    def law_residual(series: FeatureSeries) -> tuple[float, float]:
        test = consistency(problem, Candidate(series, None, True), problem.basis0)
        return test.residual, test.noise

    point = refine_depth(entry, path, fit_gaze_point(t, path).point, law_residual)
    return gaze_series(entry, path, point)


def _gaze_variants(
    paths: dict[str, Any],
    t: np.ndarray,
    problem: Problem,
    velocity: JointVelocity,
    model: TemporalModel,
) -> Callable[[Candidate], list[Candidate]]:
    """For :func:`taskrec.selection.simplify`: a moving gaze candidate with its point moved
    along its line of sight to the depths of :data:`taskrec.gaze_fit.VARIANT_DEPTHS` (the
    depth is what the fits leave loose), each fitted and tested like the candidate; no
    variants for other candidates. Cached per candidate."""
    cache: dict[str, list[Candidate]] = {}

    def variants(cand: Candidate) -> list[Candidate]:
        if cand.series.kind != "gaze" or not cand.moving or "point" not in cand.series.extra:
            return []
        if cand.name not in cache:
            entry = cand.series.entry
            path = paths[entry["frames"][0]]
            out = []
            for point in depth_variants(path, cand.series.extra["point"]):
                other = _fit(gaze_series(entry, path, point), t, velocity, model, problem.settings)
                if other.moving:  # a variant of a moving candidate moves too
                    other.top = consistency(problem, other, problem.basis0)
                    out.append(other)
            cache[cand.name] = out
        return cache[cand.name]

    return variants


def _holds_its_value(cand: Candidate, estimate: Estimate, settings: RecognitionSettings) -> bool:
    """True for a task whose estimated target is its initial value: it moves a little only
    because the tasks above it (or the controller's damping) keep it from holding exactly, so it
    is a hold. The test is the one for a feature that moves (:func:`_fit`), applied to the
    target's offset from the initial value instead of the travel: RMS over components within
    ``moving_snr`` noise σ plus ``resolution``."""
    if estimate.final is None or cand.series.sigma.size == 0:
        return False
    offset = float(np.sqrt(np.mean(np.asarray(estimate.final, dtype=float) ** 2)))
    noise = float(np.sqrt(np.mean(cand.series.sigma**2)))
    return offset <= settings.moving_snr * noise + settings.resolution


def _fit(
    series: FeatureSeries,
    t: np.ndarray,
    velocity: JointVelocity,
    model: TemporalModel,
    settings: RecognitionSettings,
) -> Candidate:
    """Fit a candidate's series, or mark it as not moving."""
    series.sigma = feature_noise(series.jacobians, velocity.sigma_q)
    values = series.values
    travel = float(np.sqrt(np.mean(values**2)))  # from the initial value: values[0] = 0
    noise = float(np.sqrt(np.mean(series.sigma**2)))
    if travel <= settings.moving_snr * noise + settings.resolution:
        return Candidate(series, None, False)
    variation = float(np.sqrt(np.mean((values - values.mean(axis=0)) ** 2)))
    # 1 - R² that noise alone leaves to a perfect model: Σσ² T / Σ‖y - ȳ‖².
    noise_score = float(np.sum(series.sigma**2) / (variation**2 * values.shape[1]))
    fit = model.fit(t, values, period=velocity.period)
    return Candidate(series, fit, True, noise_score=noise_score)


def limit_samples(robot: Robot, motion: Motion, velocity: JointVelocity) -> dict[str, np.ndarray]:
    """For each 1-DoF joint that reaches a position limit (within 3 σ of its noise), the samples
    whose velocity it constrains, shape ``(T,)`` (bool): those at the limit and the ones just
    before, since the forward difference ``v_k`` of the step that reaches it is clamped."""
    lower, upper = position_limits(robot.model)
    out: dict[str, np.ndarray] = {}
    for jid in range(1, robot.model.njoints):
        joint = robot.model.joints[jid]
        if joint.nq != 1:
            continue
        iq, iv = joint.idx_q, joint.idx_v
        tol = max(1e-9, 3.0 * float(velocity.sigma_q[iv]))
        q = motion.q[:, iq]
        at_limit = (q <= lower[iq] + tol) | (q >= upper[iq] - tol)
        at_limit[:-1] |= at_limit[1:]
        if np.any(at_limit):
            out[robot.model.names[jid]] = at_limit
    return out


def prior_constraints(
    robot: Robot,
    samples: int,
    at_limit: dict[str, np.ndarray],
    contacts: list[str],
    paths: dict[str, Any],
) -> tuple[np.ndarray, list[str]]:
    """Rows of the prior constraints at every sample, shape ``(T, c, nv)``, and the names of the
    joints that reach a limit: the contacts' local Jacobians (from ``paths``), and a unit row for
    each joint of ``at_limit`` (:func:`limit_samples`, at the same ``samples``) where flagged."""
    n, nv = samples, robot.nv
    blocks = [paths[name].jacobians for name in contacts]
    rows = []
    for name, flags in at_limit.items():
        if not np.any(flags):
            continue
        row = np.zeros((n, 1, nv))
        row[flags, 0, robot.model.joints[robot.model.getJointId(name)].idx_v] = 1.0
        rows.append(row)
    if rows:
        blocks.append(np.concatenate(rows, axis=1))
    saturated = [name for name, flags in at_limit.items() if np.any(flags)]
    if not blocks:
        return np.zeros((n, 0, nv)), saturated
    return np.concatenate(blocks, axis=1), saturated


def _problem(
    robot: Robot, velocity: JointVelocity, constraints: np.ndarray, settings: RecognitionSettings
) -> Problem:
    v, weights = velocity.v, velocity.weights
    basis0 = proj.initial_basis(constraints, robot.nv, len(v))
    total = proj.energy(weights, v)
    variance = np.broadcast_to(velocity.sigma_v**2, v.shape)
    noise_total = float(np.sum(weights * np.sum(variance, axis=1)))
    if total <= settings.significance * noise_total or total < 1e-20:
        raise StillMotionError(
            "the motion does not move: its joint-velocity energy is within the encoder noise"
        )
    return Problem(
        v, weights, velocity.sigma_v, basis0, total, settings, noise_total, velocity.window
    )


def _recognized(cand: Candidate, estimate: Estimate, dt: float) -> RecognizedTask:
    series, entry = cand.series, cand.series.entry
    kind = series.kind
    if estimate.final is None:
        target = series.initial
    else:
        target = target_from_final(series, np.asarray(estimate.final))
    point = series.extra.get("point")
    dims = (
        list(entry.get("dims", [0, 1, 2]))
        if kind in ("position", "com", "relative_position")
        else []
    )
    rate = cand.fit.params.get("rate") if cand.fit is not None else None
    rate = None if rate is None else float(rate)
    return RecognizedTask(
        name=series.name,
        kind=kind,
        frames=list(entry.get("frames", [])),
        joints=list(entry.get("joints", [])),
        dims=dims,
        gain=estimate.gain,
        target=None if kind == "gaze" else target_json(kind, target),
        point=None if point is None else np.asarray(point).tolist(),
        score=None if cand.fit is None else float(cand.fit.score),
        moving=cand.moving,
        priority=estimate.priority,
        rate=rate,
        explained=float(cand.explained),
        selected=cand.selected,
        estimate=estimate.source,
    )


def _remaining_history(problem: Problem, ordered: list[Candidate]) -> list[float]:
    shares = []
    basis = problem.basis0
    shares.append(proj.energy(problem.weights, proj.coordinates(basis, problem.v)) / problem.total)
    for cand in ordered:
        basis = proj.reduce(basis, proj.row_space(cand.series.jacobians, basis))
        u = proj.coordinates(basis, problem.v)
        shares.append(proj.energy(problem.weights, u) / problem.total)
    return shares
