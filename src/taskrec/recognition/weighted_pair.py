"""Two tasks that share one level of a weighted QP: the law their velocities follow together.

A weighted-QP inverse kinematics (pink, mink, placo's soft tasks) solves at every step

    ``min_q̇ Σ_i w_i ‖J_i q̇ - ė*_i‖² + w_r ‖S q̇ + λ_r S (q - q_0)‖²``,  ``ė*_i = -λ_i (f_i - x*_i)``

with a posture regularizer of small weight ``w_r`` (:mod:`taskrec.recognition.regularizer`).
When two of its tasks ``A`` and ``B`` cannot both be met, neither follows its own exponential
nor the stack of tasks' law (:mod:`taskrec.recognition.law`): the QP trades their errors off
by their weights. What the velocities keep is the QP's optimality condition. Projected on an
orthonormal basis ``Z`` of the null space of the prior constraints and of the level's other
tasks, which cancels the other tasks' terms whatever their residuals, it reads

    ``M u = Σ_{i∈{A,B}} w_i A_iᵀ (-λ_i f_i + c_i - J_i v⊥) - κ Zᵀ D - μ Zᵀ S v⊥``

with ``u = Zᵀ q̇`` (the velocity's coordinates in ``Z``), ``v⊥ = q̇ - Z u``,
``A_i = J_i Z``, ``c_i = λ_i x*_i``, ``D = Sᵀ S (q - q_0)`` (the regularizer's displacement),
``M = A_Aᵀ A_A + ρ A_Bᵀ A_B + μ Zᵀ Sᵀ S Z``, the weights taken relative to ``A``'s
(``w_A = 1``, ``ρ = w_B / w_A``, ``μ = w_r / w_A``) and ``κ = μ λ_r``. For a fixed
``(ρ, μ)`` the velocity it predicts, ``u* = M⁺ (...)``, is linear in
``θ = (λ_A, c_A, λ_B, c_B, κ)``: :func:`fit_weighted_pair` solves it by least squares in the
plain coordinates of ``Z`` and searches ``log ρ`` and ``log μ`` (bounded, nested). ``A`` alone
(``ρ = 0``, :func:`fit_alone`) is measured in the same coordinates, against the same velocity,
so the two readings and the noise they would leave compare directly.

The noise a reading leaves (:attr:`PairFit.noise`) is the velocity noise ``σ_v`` pushed
through the map from ``q̇`` to the residual, less what the fitted parameters absorb (the noise
of the features and of the displacement, smaller by the sample spacing, is left out).
:func:`supports_pair` accepts a pair with the recognizer's own ``significance`` ``κ_s`` and
``floor`` ``ε``: ``A`` alone leaves more than ``κ_s N_A + ε E``, the pair leaves no more than
``κ_s N_AB + ε E``, and leaves significantly less than ``A`` alone and than each strict
priority order of the two (the weight ratio at either bound of its range: a level of two tasks
that do not conflict, whose rows ``M`` does not couple, fits at any ratio, as well as their
stack of tasks would), a difference ``ΔE`` being significant as a task's support is
(:func:`~taskrec.recognition.verdict.support`): ``ΔE > κ_s |ΔN| + ε E``; ``B`` explains a
significant part of the motion once ``A`` is in place
(:meth:`~taskrec.recognition.problem.Problem.explains`); and the weight ratio is inside its
search range.

The velocity damping ``μ`` acts on every coordinate, the free flyer's too: placo regularizes
the whole velocity and pink damps it (and its posture task, which the pull ``κ`` models, sees
the actuated joints only). On placo's motion of the benchmark's dev draw 5 (the right hand
and elbow at one weight) the pair law then holds to ``1e-10`` of the motion, noise-free, with
``ρ = 1`` and both gains exact; with the damping on the actuated joints alone it left 4e-3.

:func:`~taskrec.recognition.pipeline.recognize` does not read motions this way yet: it would
test a pair when its selection leaves motion no candidate explains, and a pair it accepts
would be reported as one level with its weights. On pink's same draw noise-free the local
frame candidate of the elbow leaves 4.4e-3 of the motion, above the floor, because its
target is fitted as an exact task's (its translation is 22 mm off); its target would have to
be fitted within the pair law. Each pair costs about 1 s (one core) on the benchmark's 4 s
motions.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.optimize import minimize_scalar

from taskrec.recognition import projection as proj
from taskrec.recognition.evidence import CandidateState
from taskrec.recognition.problem import Problem

#: Range of ``log10 ρ`` searched: weights up to four orders of magnitude apart.
LOG_RATIO_RANGE = (-4.0, 4.0)
#: Range of ``log10 μ`` searched: a regularizer from a millionth to a thousandth of a task's
#: weight, the "small cost" of weighted-QP posture regularizers (pink's examples square a cost
#: of 1e-3; an unregularized QP sits at the lower end, where the term vanishes).
LOG_REGULARIZER_RANGE = (-9.0, -3.0)
#: Tolerances of the searches on ``log10 ρ`` and ``log10 μ``.
RATIO_TOLERANCE = 5e-3
REGULARIZER_TOLERANCE = 5e-2
#: A weight ratio closer than this to a bound of :data:`LOG_RATIO_RANGE` [decades] is at it.
AT_BOUND = 0.05


@dataclass(frozen=True)
class PairFit:
    """A reading of the motion in ``Z`` by one task, or two sharing a weighted level.

    Attributes:
        names: The tasks' names, ``A`` first.
        weight_ratio: ``ρ = w_B / w_A``; 0 for ``A`` alone.
        regularizer_weight: ``μ = w_r / w_A``.
        gains: ``λ_A`` (and ``λ_B``) [1/s].
        finals: ``x*_A`` (and ``x*_B``), the feature values the tasks drive to.
        pull: ``κ = μ λ_r`` [1/s].
        residual: ``Σ_t w_t ‖u - u*‖²`` [rad²/s].
        noise: What velocity noise alone leaves of it [rad²/s].
        total: ``Σ_t w_t ‖u‖²``, the motion in ``Z`` [rad²/s].
        strict: ``(residual, noise)`` at the bounds of the weight ratio (``A`` above ``B``,
            then ``B`` above ``A``: the two strict priority orders), each at its own best
            ``μ``; empty for one task.
    """

    names: tuple[str, ...]
    weight_ratio: float
    regularizer_weight: float
    gains: tuple[float, ...]
    finals: tuple[np.ndarray, ...]
    pull: float
    residual: float
    noise: float
    total: float
    strict: tuple[tuple[float, float], ...] = ()


@dataclass
class _Space:
    """The null space ``Z`` a pair is read in, and what every reading in it shares."""

    z: np.ndarray  # (T, nv, r)
    u: np.ndarray  # (T, r)
    normal: np.ndarray  # v⊥, (T, nv)
    regularized: np.ndarray  # Zᵀ Sᵀ S Z, (T, r, r)
    displacement: np.ndarray  # Zᵀ D, (T, r)
    seen: np.ndarray  # 1 on the coordinates the regularizer sees, (nv,)
    regularized_normal: np.ndarray  # Zᵀ Sᵀ S v⊥, (T, r)
    terms: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = field(default_factory=dict)

    def of(self, problem: Problem, cand: CandidateState) -> tuple[np.ndarray, ...]:
        """``(A = J Z, f, J v⊥)`` of a task, computed once per space: the searches over
        ``ρ`` and ``μ`` solve the same readings hundreds of times."""
        found = self.terms.get(id(cand))
        if found is None:
            jac = cand.series.jacobians
            found = (
                jac @ self.z,
                problem.smoothed(cand.series.values),
                jac @ self.normal[:, :, None],
            )
            self.terms[id(cand)] = found
        return found


def _space(problem: Problem, others: Sequence[CandidateState]) -> _Space:
    """``Z`` below the prior constraints and ``others``, with the velocity's parts in it."""
    z = problem.remaining(list(others))[2].matrix()
    v = problem.v
    u = np.einsum("tvr,tv->tr", z, v)
    normal = v - np.einsum("tvr,tr->tv", z, u)
    regularizer = problem.regularizer
    seen = np.ones(v.shape[1])
    displacement = np.zeros_like(u)
    if regularizer is not None:
        displacement = np.einsum("tvr,tv->tr", z, regularizer.displacement)
    regularized = np.einsum("tvr,v,tvs->trs", z, seen, z)
    regularized_normal = np.einsum("tvr,v,tv->tr", z, seen, normal)
    return _Space(z, u, normal, regularized, displacement, seen, regularized_normal)


def _solve(
    problem: Problem,
    space: _Space,
    tasks: Sequence[CandidateState],
    ratios: Sequence[float],
    mu: float,
    with_noise: bool = False,
) -> tuple[float, np.ndarray, float]:
    """``(residual, θ, noise)`` of the reading of ``tasks`` with weights ``ratios`` and
    regularizer weight ``mu`` (module doc); the noise only ``with_noise`` (else 0)."""
    u = space.u
    system = mu * space.regularized
    terms = [space.of(problem, cand) for cand in tasks]
    for (a, _, _), ratio in zip(terms, ratios, strict=True):
        system = system + ratio * a.transpose(0, 2, 1) @ a
    inverse = np.linalg.pinv(system, rcond=1e-12, hermitian=True)
    offset = -mu * (inverse @ space.regularized_normal[:, :, None])[:, :, 0]
    columns, maps = [], []
    for cand, ratio, (a, f, normal) in zip(tasks, ratios, terms, strict=True):
        gain = ratio * inverse @ a.transpose(0, 2, 1)  # (T, r, m)
        columns += [-(gain @ f[:, :, None]), gain]
        offset -= (gain @ normal)[:, :, 0]
        if with_noise:
            maps.append(gain @ cand.series.jacobians)
    if problem.regularizer is not None:
        columns.append(-(inverse @ space.displacement[:, :, None]))
    design = np.concatenate(columns, axis=2) * np.sqrt(problem.weights)[:, None, None]
    target = (u - offset) * np.sqrt(problem.weights)[:, None]
    flat = design.reshape(-1, design.shape[2])
    theta, *_ = np.linalg.lstsq(flat, target.reshape(-1), rcond=None)
    residual = float(np.sum((flat @ theta - target.reshape(-1)) ** 2))
    noise = _noise(problem, space, design, maps, inverse, mu) if with_noise else 0.0
    return residual, theta, noise


def _noise(
    problem: Problem,
    space: _Space,
    design: np.ndarray,
    maps: list[np.ndarray],
    inverse: np.ndarray,
    mu: float,
) -> float:
    """What velocity noise of σ ``problem.sigma_v`` leaves of a reading's residual: the trace
    of the noise pushed through ``q̇ ↦ u - offset`` (``L``), less what the least squares of the
    weighted ``design`` ``(T, r, p)`` absorbs (``tr((DᵀD)⁺ DᵀL Σ LᵀD)``)."""
    z = space.z
    n, nv, _ = z.shape
    normal_projector = np.eye(nv)[None] - z @ z.transpose(0, 2, 1)  # I - P (Z Zᵀ = P)
    linear = z.transpose(0, 2, 1).copy()
    for product in maps:
        linear += product @ normal_projector
    seen = z.transpose(0, 2, 1) * space.seen[None, None, :]
    linear += mu * inverse @ seen @ normal_projector
    sigma = np.broadcast_to(problem.sigma_v, (n, nv))
    scaled = linear * np.sqrt(problem.weights)[:, None, None] * sigma[:, None, :]  # (T, r, nv)
    flat = design.reshape(-1, design.shape[2])
    cross = np.einsum("trp,trn->tpn", design, scaled)
    absorbed = np.einsum("pq,tpn,tqn->", np.linalg.pinv(flat.T @ flat), cross, cross)
    return max(float(np.sum(scaled**2)) - float(absorbed), 0.0)


def _reading(
    problem: Problem,
    space: _Space,
    tasks: Sequence[CandidateState],
    log_ratio: float | None,
    log_mu: float,
) -> PairFit:
    """The :class:`PairFit` of ``tasks`` (one, or two with ``log10 ρ`` ``log_ratio``)."""
    ratios = [1.0] if log_ratio is None else [1.0, 10.0**log_ratio]
    residual, theta, noise = _solve(problem, space, tasks, ratios, 10.0**log_mu, True)
    gains, finals, k = [], [], 0
    for cand in tasks:
        dim = cand.series.values.shape[1]
        gain = float(theta[k])
        gains.append(gain)
        finals.append(theta[k + 1 : k + 1 + dim] / gain if abs(gain) > 1e-9 else np.zeros(dim))
        k += 1 + dim
    pull = float(theta[k]) if problem.regularizer is not None else 0.0
    return PairFit(
        tuple(cand.name for cand in tasks),
        0.0 if log_ratio is None else 10.0**log_ratio,
        10.0**log_mu,
        tuple(gains),
        tuple(finals),
        pull,
        residual,
        noise,
        proj.energy(problem.weights, space.u),
    )


def _best_log_mu(score: Callable[[float], float]) -> float:
    """``log10 μ`` of the smallest residual within :data:`LOG_REGULARIZER_RANGE`."""
    found = minimize_scalar(
        score,
        bounds=LOG_REGULARIZER_RANGE,
        method="bounded",
        options={"xatol": REGULARIZER_TOLERANCE},
    )
    return float(found.x)


def fit_alone(problem: Problem, first: CandidateState, others: Sequence[CandidateState]) -> PairFit:
    """``first`` alone at its weighted level, read in ``Z`` below the prior constraints and
    ``others`` (module doc, ``ρ = 0``)."""
    space = _space(problem, others)

    def score(log_mu: float) -> float:
        return _solve(problem, space, [first], [1.0], 10.0**log_mu)[0]

    return _reading(problem, space, [first], None, _best_log_mu(score))


def fit_weighted_pair(
    problem: Problem,
    first: CandidateState,
    second: CandidateState,
    others: Sequence[CandidateState],
) -> PairFit:
    """``first`` and ``second`` sharing one weighted level, read in ``Z`` below the prior
    constraints and ``others`` (module doc): the weight ratio and the regularizer's weight of
    the smallest residual, and the least squares' gains, targets and pull at them."""
    space = _space(problem, others)
    tasks = [first, second]

    def best_ratio(log_mu: float) -> tuple[float, float]:
        found = minimize_scalar(
            lambda lr: _solve(problem, space, tasks, [1.0, 10.0**lr], 10.0**log_mu)[0],
            bounds=LOG_RATIO_RANGE,
            method="bounded",
            options={"xatol": RATIO_TOLERANCE},
        )
        return float(found.fun), float(found.x)

    log_mu = _best_log_mu(lambda lm: best_ratio(lm)[0])
    reading = _reading(problem, space, tasks, best_ratio(log_mu)[1], log_mu)
    return replace(
        reading, strict=tuple(_strict(problem, space, tasks, b) for b in LOG_RATIO_RANGE)
    )


def _strict(
    problem: Problem, space: _Space, tasks: list[CandidateState], log_ratio: float
) -> tuple[float, float]:
    """``(residual, noise)`` of the pair at the bound ``log_ratio`` of the weight ratio (a
    strict order), with its own best regularizer weight: as free as the pair's reading, so that
    a damped least squares (a strict order whose damping the regularizer's stands in for) is
    not taken for a weighted level."""

    def score(log_mu: float) -> float:
        return _solve(problem, space, tasks, [1.0, 10.0**log_ratio], 10.0**log_mu)[0]

    log_mu = _best_log_mu(score)
    residual, _, noise = _solve(problem, space, tasks, [1.0, 10.0**log_ratio], 10.0**log_mu, True)
    return residual, noise


def supports_pair(
    problem: Problem,
    alone: PairFit,
    pair: PairFit,
    second: CandidateState,
    others: Sequence[CandidateState],
    first: CandidateState,
) -> bool:
    """True when the motion supports ``pair`` (``first`` and ``second`` at one weighted
    level) over ``first`` ``alone`` and over both strict orders, by the tests of the module
    doc, with the settings' ``significance`` and ``floor``."""
    settings = problem.settings
    floor = settings.floor * pair.total

    def beaten(residual: float, noise: float) -> bool:
        # The significance of a difference of two readings, as the verdict's support: κ times
        # what noise alone gives the difference, plus the floor.
        gained = residual - pair.residual
        return gained > settings.significance * abs(noise - pair.noise) + floor

    log_ratio = np.log10(pair.weight_ratio)
    inside = LOG_RATIO_RANGE[0] + AT_BOUND < log_ratio < LOG_RATIO_RANGE[1] - AT_BOUND
    if not inside or alone.residual <= settings.significance * alone.noise + floor:
        return False
    if pair.residual > settings.significance * pair.noise + floor:
        return False
    if not all(beaten(*reading) for reading in (*pair.strict, (alone.residual, alone.noise))):
        return False
    below_first = problem.remaining([*others, first])[2]
    return problem.explains(second, below_first)
