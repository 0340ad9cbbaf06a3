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
   a significant part are eligible. Among them, the acceptable ones are holds and moving
   candidates that their model explains down to the noise; the simplest acceptable candidate
   that explains the most remaining motion is pushed (:func:`_best`), or, when none is
   acceptable, the moving candidate best explained by its model (smallest ``1 - R²``, the
   paper's rule). Then ``P`` is updated (recursive projector, eq. 4).
4. **Simplification.** The selection is greedy, so a task selected early can become redundant
   (an elbow whose motion the hand's task explains too): each task whose removal leaves the
   remaining motion insignificant is dropped; two tasks are merged into one candidate that
   explains them both (position + orientation of a frame into its pose, two hand positions into
   their relative position); a task is replaced by a smaller candidate on the same frame, joints
   or CoM (``com`` by ``com[xy]``, a pose by a position, a head orientation by a gaze) when that
   explains as well (:func:`_simplify`).
5. **Priorities.** A task at level ``i`` realizes ``ė* = -λ e`` exactly in the directions that the
   levels above leave it (the range of ``J_i P_{i-1}``). The tasks that realize it in all their
   directions directly below the contacts are feasible together and share priority 1, in any
   order; the others are ordered greedily, each at the level where that consistency residual
   is smallest, and their gain and target are estimated from it by linear least squares
   (``Π(J q̇ + λ f - c) = 0`` with ``c = λ x3``), since their trajectory departs from a pure
   exponential where the higher tasks block it. Holds are realized exactly while they constrain
   the moving tasks, so they come first in the top group.

Significance, derived from the data: with ``N`` the energy that the estimated velocity noise
alone would give to the same quantity, a remaining motion is insignificant when
``E ≤ κ N + ε E_0`` and a candidate's share is significant when ``E_c > κ N_c + ε E_0``
(``E_0 = ∫‖q̇‖² dt``; ``κ`` = ``significance`` = 3; ``ε`` = ``floor`` = 1e-3 covers what
kinematics does not model exactly: curvature over a sampling period, contact drift).
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from taskrec import projection as proj
from taskrec.candidates import check_candidates, default_candidates
from taskrec.contacts import FrameMotion, frame_motion
from taskrec.controller import SolverSettings, damped_inverse_singular_values
from taskrec.errors import MotionError, TaskrecError
from taskrec.features import FeatureSeries, collect, feature_noise, target_from_final, target_json
from taskrec.gaze_fit import default_point, fit_gaze_point, gaze_series
from taskrec.models.base import Fit, TemporalModel
from taskrec.models.exponential import ExponentialModel
from taskrec.motion import Motion
from taskrec.result import RecognitionResult, RecognizedTask
from taskrec.robots import Robot, position_limits
from taskrec.velocity import JointVelocity, joint_velocities

#: Fewest samples a motion needs for recognition.
MIN_SAMPLES = 10
#: Frame aliases checked as contacts when the user names none.
CONTACT_CANDIDATES = ("left_foot", "right_foot")


@dataclass(frozen=True)
class RecognitionSettings:
    """Thresholds of recognition (see the module doc for how each one is used).

    Attributes:
        significance: ``κ``, multiple of the noise-only energy a share must exceed.
        floor: ``ε``, share of the motion's energy below which remaining motion is insignificant.
        moving_snr: A feature moves when its RMS variation exceeds this many noise σ
            (plus ``resolution``).
        resolution: Smallest feature variation that counts as motion [m, rad].
        feasibility: Share of a task's own velocity its controller-law residual may reach for
            the task to count as following the law (nonlinearity of Lie-group errors).
        window: Savitzky–Golay window for the velocities (None: chosen from the noise).
        controller: Damping law of the controller that produced the motion (taskrec's own by
            default); a motion of an undamped controller is the same with ``damping=0``.
    """

    significance: float = 3.0
    floor: float = 2e-3
    moving_snr: float = 5.0
    resolution: float = 1e-4
    feasibility: float = 1e-5
    window: int | None = None
    controller: SolverSettings = field(default_factory=SolverSettings)


@dataclass
class _Candidate:
    """A candidate during recognition: its series, fit and selection bookkeeping."""

    series: FeatureSeries
    fit: Fit | None
    moving: bool
    explained: float = 0.0
    noise_score: float = 0.0
    selected: int = 0
    top: _Consistency | None = None

    @property
    def name(self) -> str:
        return self.series.name

    @property
    def score(self) -> float:
        return self.fit.score if self.fit is not None else np.inf


@dataclass
class _Problem:
    """What the selection works on: velocities, weights, noise and the prior null space."""

    v: np.ndarray
    weights: np.ndarray
    sigma_v: np.ndarray
    basis0: np.ndarray
    total: float
    settings: RecognitionSettings
    noise_total: float = 0.0

    def threshold(self, noise: float) -> float:
        return self.settings.significance * noise + self.settings.floor * self.total

    def remaining(self, tasks: Sequence[_Candidate]) -> tuple[float, float, np.ndarray]:
        """``(E, threshold, Z)`` once ``tasks`` are added to the prior constraints."""
        basis = self.basis0
        for task in tasks:
            basis = proj.reduce(basis, proj.row_space(task.series.jacobians, basis))
        u = proj.coordinates(basis, self.v)
        energy = proj.energy(self.weights, u)
        return energy, self.threshold(proj.noise_energy(self.weights, basis, self.sigma_v)), basis


@dataclass
class _Selection:
    tasks: list[_Candidate] = field(default_factory=list)
    stop: dict[str, Any] = field(default_factory=dict)
    complete: bool = True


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
    velocity = joint_velocities(robot, motion, settings.window)
    frame_names = _contact_frames(robot, contacts)
    gaze_frames = [e["frames"][0] for e in entries if e["kind"] == "gaze"]
    path_frames = list(dict.fromkeys([*frame_names, *gaze_frames]))
    series, paths = collect(robot, motion, entries, path_frames)
    found = _contacts(robot, contacts, frame_names, paths, velocity)
    contact_set = {robot.frame_name(f) for f in found}
    t = motion.t - motion.t[0]
    pool: list[_Candidate] = []
    for entry in entries:
        if _on_contacts(robot, entry, contact_set):
            continue
        if entry["kind"] == "gaze":
            s = _gaze_candidate(entry, t, paths[entry["frames"][0]], velocity, settings)
        else:
            s = next(x for x in series if x.name == entry["name"])
        pool.append(_fit(s, t, velocity, model, settings))
    constraints, saturated = prior_constraints(robot, motion, velocity, found, paths)
    problem = _problem(robot, velocity, constraints, settings)
    for cand in pool:
        cand.top = _consistency(problem, cand, problem.basis0)
    selection = _select(problem, pool)
    tasks = _simplify(problem, pool, selection.tasks)
    ordered, estimates = _order(problem, tasks)
    result_tasks = [_recognized(c, estimates[c.name], motion.dt) for c in ordered]
    shares = _remaining_history(problem, ordered)
    final = shares[-1]
    stop = dict(selection.stop)
    stop.update(value=final, threshold=problem.remaining(ordered)[1] / problem.total)
    complete = final <= stop["threshold"]
    info = {
        "samples": len(motion),
        "dt": motion.dt,
        "noise_sigma_median": float(np.median(velocity.sigma_q)),
        "smoothing_window": velocity.window,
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
    velocity: JointVelocity,
    settings: RecognitionSettings,
) -> FeatureSeries:
    """The gaze candidate's series, its point fitted when the frame turns."""
    rotation = feature_noise(path.jacobians[:, 3:], velocity.sigma_q)
    angles = np.array([np.linalg.norm(r[:, 0] - path.rotations[0][:, 0]) for r in path.rotations])
    if float(angles.max()) <= settings.moving_snr * float(np.linalg.norm(rotation)) + (
        settings.resolution
    ):
        return gaze_series(entry, path, default_point(path))
    return gaze_series(entry, path, fit_gaze_point(t, path).point)


def _fit(
    series: FeatureSeries,
    t: np.ndarray,
    velocity: JointVelocity,
    model: TemporalModel,
    settings: RecognitionSettings,
) -> _Candidate:
    """Fit a candidate's series, or mark it as not moving."""
    series.sigma = feature_noise(series.jacobians, velocity.sigma_q)
    values = series.values
    travel = float(np.sqrt(np.mean(values**2)))  # from the initial value: values[0] = 0
    noise = float(np.sqrt(np.mean(series.sigma**2)))
    if travel <= settings.moving_snr * noise + settings.resolution:
        return _Candidate(series, None, False)
    variation = float(np.sqrt(np.mean((values - values.mean(axis=0)) ** 2)))
    # 1 - R² that noise alone leaves to a perfect model: Σσ² T / Σ‖y - ȳ‖².
    noise_score = float(np.sum(series.sigma**2) / (variation**2 * values.shape[1]))
    return _Candidate(series, model.fit(t, values), True, noise_score=noise_score)


def prior_constraints(
    robot: Robot,
    motion: Motion,
    velocity: JointVelocity,
    contacts: list[str],
    paths: dict[str, Any],
) -> tuple[np.ndarray, list[str]]:
    """Rows of the prior constraints at every sample, shape ``(T, c, nv)``, and the names of the
    joints that reach a limit: the contacts' local Jacobians (from ``paths``), and a unit row for
    each joint at a position limit (within 3 σ of its noise) at that sample or the next one, since
    the forward difference ``v_k`` of the step that reaches the limit is the clamped velocity."""
    n, nv = len(motion), robot.nv
    blocks = [paths[name].jacobians for name in contacts]
    lower, upper = position_limits(robot.model)
    saturated: list[str] = []
    rows = []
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
            row = np.zeros((n, 1, nv))
            row[at_limit, 0, iv] = 1.0
            rows.append(row)
            saturated.append(robot.model.names[jid])
    if rows:
        blocks.append(np.concatenate(rows, axis=1))
    if not blocks:
        return np.zeros((n, 0, nv)), saturated
    return np.concatenate(blocks, axis=1), saturated


def _problem(
    robot: Robot, velocity: JointVelocity, constraints: np.ndarray, settings: RecognitionSettings
) -> _Problem:
    v, weights = velocity.v, velocity.weights
    basis0 = proj.initial_basis(constraints, robot.nv, len(v))
    total = proj.energy(weights, v)
    eye = np.broadcast_to(np.eye(robot.nv), basis0.shape)
    noise_total = proj.noise_energy(weights, eye, velocity.sigma_v)
    if total <= settings.significance * noise_total or total < 1e-20:
        raise MotionError(
            "the motion does not move: its joint-velocity energy is within the encoder noise"
        )
    return _Problem(v, weights, velocity.sigma_v, basis0, total, settings, noise_total)


#: Candidates that combine two features rank after single features fitted as well.
_COMPLEXITY = {"pose": 2, "relative_position": 2}
#: A fit within this multiple of its noise-only score (plus ``_SCORE_FLOOR``) explains its
#: trajectory fully: a perfect model leaves the noise's share ``Σσ²T / Σ‖y - ȳ‖²`` give or take
#: a few percent over hundreds of samples; the margin covers the σ estimate's error.
NOISE_SCORE_MARGIN = 2.0
_SCORE_FLOOR = 1e-5


def _fit_full(cand: _Candidate) -> bool:
    """A moving candidate whose model leaves no more than the noise does (module constants)."""
    return cand.moving and cand.score <= NOISE_SCORE_MARGIN * cand.noise_score + _SCORE_FLOOR


def _fully_explained(cand: _Candidate) -> bool:
    """A moving candidate explained down to the noise by its temporal model, or by the
    controller's law directly below the contacts (a task the controller damps is not a pure
    exponential, but follows that law)."""
    return _fit_full(cand) or (cand.moving and cand.top is not None and cand.top.consistent)


def _evidence(cand: _Candidate) -> int:
    """0 for a hold or a candidate its temporal model explains down to the noise (the paper's
    evidence), 1 for one accepted only because it follows the controller's law."""
    return 0 if not cand.moving or _fit_full(cand) else 1


def _best(
    problem: _Problem, bases: list[np.ndarray], eligible: list[tuple[_Candidate, float, Any]]
) -> tuple[_Candidate, float, Any]:
    """The candidate to push among the eligible ``(candidate, explained, row space)``.

    Acceptable candidates are holds, moving candidates fully explained by their model, and
    moving candidates that follow the controller's law directly below some of the tasks selected
    so far (``bases``: below all of them, or below the holds and the tasks that follow the law
    at the top; a lower-priority task in conflict with them). Among them the simplest (a single
    feature before a pose or a relative position: Occam), then the one explaining the most
    remaining motion: a candidate dragged along by another task's motion may fit an exponential
    nearly as well, but it explains less of the motion. Without an acceptable candidate, the
    best-fitted moving one (the paper's rule)."""

    def acceptable(cand: _Candidate) -> bool:
        if not cand.moving or _fully_explained(cand):
            return True
        return any(
            b is not problem.basis0 and _consistency(problem, cand, b).consistent for b in bases
        )

    acceptable = [item for item in eligible if acceptable(item[0])]
    if acceptable:
        return min(
            acceptable,
            key=lambda item: (
                _evidence(item[0]),
                _COMPLEXITY.get(item[0].series.kind, 1),
                -item[1],
            ),
        )
    moving = [item for item in eligible if item[0].moving]
    if moving:
        return min(moving, key=lambda item: (item[0].score, -item[1]))
    return max(eligible, key=lambda item: item[1])


def _select(problem: _Problem, pool: list[_Candidate]) -> _Selection:
    """The selection loop of section III.A (see the module doc, step 3)."""
    selection = _Selection()
    basis = problem.basis0
    chosen: set[str] = set()
    while True:
        u = proj.coordinates(basis, problem.v)
        remaining = proj.energy(problem.weights, u)
        noise = proj.noise_energy(problem.weights, basis, problem.sigma_v)
        if remaining - noise <= problem.settings.floor * problem.total:
            selection.stop = {"criterion": "remaining motion at the noise level"}
            return selection
        eligible = []
        for cand in pool:
            if cand.name in chosen:
                continue
            space = proj.row_space(cand.series.jacobians, basis)
            gain, gain_noise = proj.explained(problem.weights, basis, u, space, problem.sigma_v)
            if gain > problem.threshold(gain_noise):
                eligible.append((cand, gain, space))
        if not eligible:
            selection.stop = {"criterion": "no candidate explains a significant part of the rest"}
            selection.complete = remaining <= problem.threshold(noise)
            return selection
        top = [c for c in selection.tasks if not c.moving or (c.top and c.top.consistent)]
        bases = [basis]
        if 0 < len(top) < len(selection.tasks):
            bases.append(problem.remaining(top)[2])
        best = _best(problem, bases, eligible)
        cand, gain, space = best
        cand.explained = gain / problem.total
        selection.tasks.append(cand)
        cand.selected = len(selection.tasks)
        chosen.add(cand.name)
        basis = proj.reduce(basis, space)


def _simplify(
    problem: _Problem, pool: list[_Candidate], tasks: list[_Candidate]
) -> list[_Candidate]:
    """Make the selected set minimal and simple (module doc, step 4): drop what is redundant,
    merge two tasks into one candidate that explains them (a position and an orientation of a
    frame into its pose, two hand positions into their relative position), and replace a task
    by a smaller candidate on the same feature (a pose by a position, ``com`` by ``com[xy]``,
    a head orientation by a gaze). Every change must leave the motion explained, and a
    candidate brought in must be a hold or be explained down to the noise."""
    tasks = list(tasks)

    def redundant(cand: _Candidate, rest: list[_Candidate]) -> bool:
        """True when ``cand`` explains nothing significant once ``rest`` is in place."""
        _, _, basis = problem.remaining(rest)
        u = proj.coordinates(basis, problem.v)
        space = proj.row_space(cand.series.jacobians, basis)
        gain, gain_noise = proj.explained(problem.weights, basis, u, space, problem.sigma_v)
        return gain <= problem.threshold(gain_noise)

    def acceptable(cand: _Candidate) -> bool:
        return cand not in tasks and (not cand.moving or _fully_explained(cand))

    for cand in sorted(tasks, key=lambda c: (c.moving, -c.score, c.explained)):
        rest = [c for c in tasks if c is not cand]
        if rest and redundant(cand, rest):
            tasks = rest
    merged = True
    while merged:
        merged = False
        for first, second in itertools.combinations(list(tasks), 2):
            union = _anchors(first) | _anchors(second)
            for other in pool:
                if not acceptable(other) or _anchors(other) != union:
                    continue
                if other.series.dim > first.series.dim + second.series.dim:
                    continue
                trial = [c for c in tasks if c not in (first, second)] + [other]
                if redundant(first, trial) and redundant(second, trial):
                    other.explained = first.explained + second.explained
                    other.selected = min(first.selected, second.selected)
                    tasks, merged = trial, True
                    break
            if merged:
                break
    for i, cand in enumerate(list(tasks)):
        for smaller in sorted(pool, key=lambda c: c.series.dim):
            if smaller.series.dim >= cand.series.dim or not acceptable(smaller):
                continue
            if not _anchors(smaller) & _anchors(cand):
                continue
            trial = [*tasks[:i], smaller, *tasks[i + 1 :]]
            if redundant(cand, trial):
                smaller.explained, smaller.selected = cand.explained, cand.selected
                tasks = trial
                break
    return tasks


def _anchors(cand: _Candidate) -> set[str]:
    """What a candidate acts on: its frames, its joints, or the centre of mass."""
    entry = cand.series.entry
    if entry["kind"] == "com":
        return {"com"}
    if entry["kind"] == "posture":
        return {f"joint:{j}" for j in entry["joints"]}
    return {f"frame:{f}" for f in entry.get("frames", [])}


@dataclass
class _Estimate:
    priority: int
    gain: float | None
    final: np.ndarray | None
    source: str


@dataclass
class _Consistency:
    """How well a task at some level follows the controller's law (module doc, step 5).

    Attributes:
        residual: ``Σ w ‖y - R(-λ f + c)‖²`` at the least-squares optimum.
        allowance: What noise and the Lie-group nonlinearity may leave of it.
        gain: The least-squares ``λ`` [1/s].
        final: ``x3 = c / λ``, the feature value the task drives to, shape ``(m,)``.
    """

    residual: float
    allowance: float
    gain: float
    final: np.ndarray

    @property
    def consistent(self) -> bool:
        return self.residual <= self.allowance


def _consistency(problem: _Problem, cand: _Candidate, basis: np.ndarray) -> _Consistency:
    """Test the task against the controller's law at the level below the tasks of ``basis``.

    At level ``i`` the controller gives ``J q̇ = (I - R) h + R ė*`` with ``h = J (I - P) q̇`` the
    velocity of the higher levels seen by the task, ``ė* = -λ (f - x3)``, and
    ``R = U diag(σ_j d(σ_j)) Uᵀ`` from the SVD ``J Z = U S Vᵀ`` and the damped inverse ``d`` of the
    controller's settings (``R`` is the projector ``Π`` onto the task's free directions when no
    singular value is damped). So ``y = J P q̇ + R h = R (-λ f + c)``, linear in ``(λ, c = λ x3)``.
    """
    series, w = cand.series, problem.weights
    jac, v = series.jacobians, problem.v
    space = proj.row_space(jac, basis)
    control = problem.settings.controller
    rho = space.values * damped_inverse_singular_values(
        space.values, control.damping, control.damping_threshold
    )
    left = space.left * rho[:, None, :]
    realized = left @ space.left.transpose(0, 2, 1)  # R, (T, m, m)
    through = (jac @ basis) @ basis.transpose(0, 2, 1)  # J P, (T, m, nv)
    gain_matrix = through + realized @ (jac - through)  # y = G q̇
    y = (gain_matrix @ v[:, :, None])[:, :, 0]
    f = series.values
    m = f.shape[1]
    design = np.concatenate([-(realized @ f[:, :, None]), realized], axis=2)  # (T, m, 1 + m)
    sw = np.sqrt(w)[:, None]
    a = (design * sw[:, :, None]).reshape(-1, m + 1)
    b = (y * sw).reshape(-1)
    theta, *_ = np.linalg.lstsq(a, b, rcond=None)
    residual = float(np.sum((a @ theta - b) ** 2))
    variance = np.broadcast_to(problem.sigma_v**2, (len(w), jac.shape[2]))
    noise = float(np.sum(w * np.einsum("tmv,tv->t", gain_matrix**2, variance)))
    settings = problem.settings
    allowance = settings.significance * noise + settings.feasibility * float(np.sum(b**2))
    lam = float(theta[0])
    final = theta[1:] / lam if abs(lam) > 1e-9 else np.zeros(m)
    return _Consistency(residual, allowance, lam, final)


def _order(
    problem: _Problem, tasks: list[_Candidate]
) -> tuple[list[_Candidate], dict[str, _Estimate]]:
    """Priority order and gain/target estimates (module doc, step 5)."""
    estimates: dict[str, _Estimate] = {}
    feasible, others = [], []
    # A hold is realized exactly while the others move, which it constrains: it goes first.
    for cand in sorted(tasks, key=lambda c: c.moving):
        if not cand.moving:
            feasible.append(cand)
            continue
        (feasible if cand.top is not None and cand.top.consistent else others).append(cand)
    for cand in feasible:
        estimates[cand.name] = _top_estimate(cand)
    ordered = list(feasible)
    _, _, basis = problem.remaining(ordered)
    level = 2
    while others:
        trials = [(c, _consistency(problem, c, basis)) for c in others]
        cand, test = min(trials, key=lambda x: x[1].residual / max(x[1].allowance, 1e-300))
        others.remove(cand)
        if cand.moving and test.gain > 0:
            estimates[cand.name] = _Estimate(level, test.gain, test.final, "hierarchy")
        else:
            estimates[cand.name] = _fit_estimate(cand, level)
        ordered.append(cand)
        basis = proj.reduce(basis, proj.row_space(cand.series.jacobians, basis))
        level += 1
    return ordered, estimates


def _top_estimate(cand: _Candidate) -> _Estimate:
    """Estimate of a task of the top group: its exponential fit when that explains it fully,
    else (a task the controller damps) the controller-law least squares."""
    if cand.moving and not _fit_full(cand) and cand.top is not None and cand.top.gain > 0:
        return _Estimate(1, cand.top.gain, cand.top.final, "hierarchy")
    return _fit_estimate(cand)


def _fit_estimate(cand: _Candidate, priority: int = 1) -> _Estimate:
    if not cand.moving or cand.fit is None:
        return _Estimate(priority, None, None, "hold")
    if cand.fit.model != "exponential":
        return _Estimate(priority, model_gain(cand.fit), model_final(cand.fit), cand.fit.model)
    return _Estimate(priority, model_gain(cand.fit), model_final(cand.fit), "fit")


def model_gain(fit: Fit) -> float | None:
    """The controller gain [1/s] a fit implies: the exponential model's discrete gain, or, for a
    point-to-point model with a ``duration`` (minimum jerk), the gain whose exponential covers
    95 % of the distance in that time (``3 / duration``); None when the model says neither."""
    if "gain" in fit.params:
        return float(fit.params["gain"])
    if "duration" in fit.params:
        # Per-axis fits give one duration per axis: the movement lasts as long as the longest.
        duration = float(np.max(np.asarray(fit.params["duration"], dtype=float)))
        return 3.0 / duration if duration > 0 else None
    return None


def model_final(fit: Fit) -> np.ndarray:
    """The feature value a fit ends at: ``target`` (exponential) or ``end`` (minimum jerk)."""
    final = fit.params.get("target", fit.params.get("end"))
    if final is None:
        return np.asarray(fit.fitted[-1])
    return np.asarray(final, dtype=float).reshape(-1)


def _recognized(cand: _Candidate, estimate: _Estimate, dt: float) -> RecognizedTask:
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


def _remaining_history(problem: _Problem, ordered: list[_Candidate]) -> list[float]:
    shares = []
    basis = problem.basis0
    shares.append(proj.energy(problem.weights, proj.coordinates(basis, problem.v)) / problem.total)
    for cand in ordered:
        basis = proj.reduce(basis, proj.row_space(cand.series.jacobians, basis))
        u = proj.coordinates(basis, problem.v)
        shares.append(proj.energy(problem.weights, u) / problem.total)
    return shares
