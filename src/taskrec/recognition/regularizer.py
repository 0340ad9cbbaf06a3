"""The posture regularizer of a weighted-QP inverse kinematics, as the motion left below the tasks.

A weighted QP (pink, mink, TSID's kinematic counterpart) solves
``min Σ c_i² ‖J_i q̇ - ė_i*‖² + c_r² ‖S q̇ + λ S (q - q_0)‖²`` with a posture regularizer over
every actuated joint (``S`` selects them), of small cost ``c_r ≪ c_i``, towards a reference
posture ``q_0`` (the initial configuration by default in pink's examples and in TSID's). The
tasks are realized to ``O(c_r²)``, and in their common null space ``Z`` the regularizer alone
acts: it removes the part of the posture error ``S (q - q_0)`` that the null space can reach,
at the rate ``λ`` (``α / Δt`` for pink's per-step gain ``α``, 1 by default: all of it at every
step). The motion that leaves is small (what the null space turns into between two steps) but
not at the noise level, and no task of the library explains it: a greedy selection would invent
tasks for it (an elbow, the CoM, a gaze). A stack of tasks or a damped least squares leaves no
such motion (its solution has minimum norm: ``Z Zᵀ q̇ = 0``).

What such a regularizer keeps, once its error has converged from ``0`` at the first sample, is
an invariant of the configuration rather than a law of the velocity: the posture error has no
component that the free directions could remove,

    ``R(t) S (q(t) - q_0) = 0``,  ``R`` the projector onto the range of ``S Z(t)``,

whatever ``λ`` (the velocity law ``R S q̇ = -λ R S (q - q_0)`` would need ``λ`` from an error
that is itself below the encoder noise at ``λ = 1/Δt``). :func:`regularizer_test` measures
``Σ_t w_t ‖R S (q - q_0)‖²`` against what encoder noise alone gives it
(``Σ_t w_t trace(R diag(2σ²))``: the sample and the first sample are both noisy), with the law
test's ``significance`` and ``feasibility`` (:mod:`taskrec.recognition.law`). Both come without
a decomposition of ``S Z`` (:func:`_seen`): ``(S Z)ᵀ S Z = I - Fᵀ F`` with ``F`` the rows of
``Z`` the posture does not see (the free flyer), so its inverse is a Woodbury correction of the
size of ``F``. With a task
missing from the set, its displacement is in the free directions and the measure is orders of
magnitude above the noise. The selection (:func:`taskrec.recognition.selection.select`) stops
when the motion left is significant and the invariant holds; the regularizer is reported in the
result's ``stop``, not as a task of the stack.

Below a second-order stack (an inverse-dynamics controller's, :mod:`taskrec.recognition.
second_order`) the regularizer may be a PD law of the joints' accelerations instead, tested in
its weak form (:mod:`taskrec.recognition.pd_regularizer`) when the invariant fails: a PD fit
may also stand in for a task of a kinematic QP, whose regularizer keeps the invariant (on the
pink dev draws at σ = 0, testing the PD law alone below such stacks made two of them partial).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from taskrec.recognition import projection as proj
from taskrec.recognition.observation import Observation
from taskrec.recognition.pd_regularizer import free_projector, long_enough, pd_law_test
from taskrec.recognition.problem import Problem, memo
from taskrec.robot import Robot

#: Below this, ``1 -`` an eigenvalue of ``F Fᵀ`` is a direction the posture does not see.
_UNSEEN = 1e-9


@dataclass(frozen=True)
class PostureRegularizer:
    """A posture of every one-dof joint towards the first sample, on the decision samples.

    Attributes:
        displacement: ``Sᵀ S (q - q_0)`` in the tangent space, shape ``(T, nv)`` [rad]: the
            joints' displacements, 0 on the coordinates the posture does not see.
        sigma: Noise σ of a displacement per tangent coordinate, shape ``(nv,)``: that of a
            difference of two samples (``√2`` times the encoder's), 0 where not seen.
        unseen: The tangent coordinates the posture does not see (the free flyer's).
        times: The decision samples' times from the first one [s], shape ``(T,)``.
        stops: Times [s] at which a joint limit stops a moving joint, shape ``(S,)``
            (:func:`taskrec.recognition.observation.limit_stops`): the second-order law's test
            leaves them out (:func:`~taskrec.recognition.pd_regularizer.pd_law_test`).
    """

    displacement: np.ndarray
    sigma: np.ndarray
    unseen: np.ndarray
    times: np.ndarray
    stops: np.ndarray = field(default_factory=lambda: np.zeros(0))


@dataclass(frozen=True)
class RegularizerTest:
    """Whether the motion left below a set of tasks is a posture regularizer's (module doc).

    Attributes:
        residual: ``Σ_t w_t ‖R S (q - q_0)‖²`` [rad² s].
        allowance: What encoder noise and kinematics may leave of it.
        explained: The motion left below the tasks, ``∫‖P q̇‖² dt``, as a share of the
            motion's energy: what the regularizer is taken to explain when it ``follows``.
        gains: ``(Kp [1/s²], Kd [1/s])`` of a second-order regularizer
            (:mod:`taskrec.recognition.pd_regularizer`); None for the first-order invariant.
        stable: False for a second-order regularizer whose gains do not pull towards ``q_0``
            with a damping the motion needs (:attr:`~taskrec.recognition.pd_regularizer.
            PDLawTest.damped`).
    """

    residual: float
    allowance: float
    explained: float
    gains: tuple[float, float] | None = None
    stable: bool = True

    @property
    def follows(self) -> bool:
        """True when the configuration keeps the regularizer's invariant (module doc), or its
        second-order law with stable, damped gains."""
        return self.residual <= self.allowance and self.stable


def posture_regularizer(robot: Robot, observed: Observation) -> PostureRegularizer | None:
    """The posture regularizer of ``robot`` along ``observed``'s decision samples; None for a
    robot without one-dof joints."""
    model = robot.model
    joints = [j for j in range(1, model.njoints) if model.joints[j].nq == 1 == model.joints[j].nv]
    if not joints:
        return None
    idx_q = [model.joints[j].idx_q for j in joints]
    idx_v = [model.joints[j].idx_v for j in joints]
    q = observed.motion.q[:, idx_q]
    displacement = np.zeros((len(q), robot.nv))
    displacement[:, idx_v] = q - q[0]
    sigma = np.zeros(robot.nv)
    sigma[idx_v] = np.sqrt(2.0) * np.asarray(observed.velocity.sigma_q)[idx_v]
    unseen = np.setdiff1d(np.arange(robot.nv), idx_v)
    return PostureRegularizer(displacement, sigma, unseen, observed.t, observed.stops)


def _seen(basis: proj.NullSpace, regularizer: PostureRegularizer) -> tuple[np.ndarray, np.ndarray]:
    """``‖R S d‖²`` and ``trace(R diag(σ²))`` at every sample, shape ``(T,)`` each (module
    doc). With ``Z = Z0 C`` (``C = I - WᵀW``), ``A = S Z`` and ``H = F0 C`` the unseen rows:
    ``AᵀA = C - HᵀH`` on the range of ``C``, whose pseudo-inverse is ``C + Hᵀ K H`` with
    ``K = (I - H Hᵀ)⁻¹``; so ``‖R x‖² = ‖u‖² + (H u)ᵀ K (H u)`` for ``u = Aᵀ x`` (the null-space
    coordinates of ``Sᵀ x``), and the noise is ``trace(C N) + trace(K H N Hᵀ)`` for the noise
    metric ``N = Z0ᵀ diag(σ²) Z0``."""
    u = proj.coordinates(basis, regularizer.displacement)
    rows = basis.rows
    unseen = basis.base[:, regularizer.unseen, :]
    if rows.shape[1]:
        unseen = unseen - (unseen @ rows.transpose(0, 2, 1)) @ rows
    values, vectors = np.linalg.eigh(unseen @ unseen.transpose(0, 2, 1))
    inverse = np.where(1.0 - values > _UNSEEN, 1.0 / np.maximum(1.0 - values, _UNSEEN), 0.0)
    kernel = (vectors * inverse[:, None, :]) @ vectors.transpose(0, 2, 1)  # K
    hu = (unseen @ u[:, :, None])[:, :, 0]
    seen = np.sum(u**2, axis=1) + np.einsum("ti,tij,tj->t", hu, kernel, hu)
    metric = proj.noise_metric(basis, regularizer.sigma)
    coupled = unseen @ metric @ unseen.transpose(0, 2, 1)
    noise = proj.noise_power(basis, regularizer.sigma) + np.einsum("tij,tji->t", kernel, coupled)
    return seen, noise


def regularizer_test(
    problem: Problem,
    regularizer: PostureRegularizer | None,
    basis: proj.NullSpace,
    second_order: bool = False,
) -> RegularizerTest | None:
    """The regularizer's invariant below the tasks of ``basis`` (module doc), and when that
    fails below a ``second_order`` stack, its PD law (a PD fit may stand in for a kinematic
    QP's task, whose regularizer keeps the invariant); None without a regularizer. Kept on
    ``problem`` per null space: the selection, the simplification and the verdict test the
    same sets of tasks again."""
    if regularizer is None:
        return None
    key = (id(regularizer), id(basis), second_order)
    return memo(
        problem.regularizer_tests,
        key,
        regularizer,
        basis,
        lambda: _tested(problem, regularizer, basis, second_order),
    )


def _tested(
    problem: Problem,
    regularizer: PostureRegularizer,
    basis: proj.NullSpace,
    second_order: bool,
) -> RegularizerTest:
    """:func:`regularizer_test`, computed."""
    weights, settings = problem.weights, problem.settings
    left = proj.energy(weights, proj.coordinates(basis, problem.v)) / problem.total
    seen, noise = _seen(basis, regularizer)
    allowance = settings.significance * float(np.sum(weights * noise))
    allowance += settings.feasibility * proj.energy(weights, regularizer.displacement)
    first = RegularizerTest(float(np.sum(weights * seen)), allowance, left)
    if first.follows or not second_order:
        return first
    second = _second_order_test(problem, regularizer, basis, left)
    return first if second is None else second


def _second_order_test(
    problem: Problem, regularizer: PostureRegularizer, basis: proj.NullSpace, left: float
) -> RegularizerTest | None:
    """The PD law's weak-form test (:mod:`taskrec.recognition.pd_regularizer`) below the tasks
    of ``basis``, the motion they leave being the share ``left``."""
    settings = problem.settings
    if not long_enough(regularizer.times):
        return None
    tested = pd_law_test(
        regularizer.times,
        problem.weights,
        regularizer.displacement,
        regularizer.sigma / np.sqrt(2.0),  # one sample's, not a difference's
        free_projector(basis, regularizer.unseen),
        (settings.significance, settings.floor),
        regularizer.stops,
    )
    if tested is None:
        return None
    gains = (tested.stiffness, tested.damping)
    return RegularizerTest(tested.residual, tested.allowance, left, gains, tested.damped)
