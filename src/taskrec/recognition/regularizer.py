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
(``Σ_t w_t Σ_ij R_ij² 2σ_j²``: the sample and the first sample are both noisy), with the law
test's ``significance`` and ``feasibility`` (:mod:`taskrec.recognition.law`). With a task
missing from the set, its displacement is in the free directions and the measure is orders of
magnitude above the noise. The selection (:func:`taskrec.recognition.selection.select`) stops
when the motion left is significant and the invariant holds; the regularizer is reported in the
result's ``stop``, not as a task of the stack.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from taskrec.recognition import projection as proj
from taskrec.recognition.candidates import Candidate
from taskrec.recognition.features import FeatureSeries
from taskrec.recognition.law import realized_projector
from taskrec.recognition.observation import Observation
from taskrec.recognition.problem import UNDAMPED, Problem
from taskrec.robot import Robot

#: The name of the regularizer's posture (its series' candidate name).
REGULARIZER_NAME = "posture:regularizer"


@dataclass(frozen=True)
class RegularizerTest:
    """Whether the motion left below a set of tasks is a posture regularizer's (module doc).

    Attributes:
        residual: ``Σ_t w_t ‖R S (q - q_0)‖²`` [rad² s].
        allowance: What encoder noise and kinematics may leave of it.
        explained: The motion left below the tasks, ``∫‖P q̇‖² dt``, as a share of the
            motion's energy: what the regularizer is taken to explain when it ``follows``.
    """

    residual: float
    allowance: float
    explained: float

    @property
    def follows(self) -> bool:
        """True when the configuration keeps the regularizer's invariant (module doc)."""
        return self.residual <= self.allowance


def regularizer_series(robot: Robot, observed: Observation) -> FeatureSeries | None:
    """The posture of every one-dof joint on ``observed``'s decision samples: ``S (q - q_0)``
    [rad], Jacobian ``S`` (the selection of their velocity columns), noise σ that of a difference
    of two samples (``√2`` times the encoder's); None for a robot without one-dof joints."""
    model = robot.model
    joints = [j for j in range(1, model.njoints) if model.joints[j].nq == 1 == model.joints[j].nv]
    if not joints:
        return None
    idx_q = [model.joints[j].idx_q for j in joints]
    idx_v = [model.joints[j].idx_v for j in joints]
    q = observed.motion.q[:, idx_q]
    jacobians = np.zeros((len(q), len(joints), robot.nv))
    jacobians[:, np.arange(len(joints)), idx_v] = 1.0
    names = tuple(model.names[j] for j in joints)
    candidate = Candidate("posture", REGULARIZER_NAME, joints=names)
    sigma = np.sqrt(2.0) * np.asarray(observed.velocity.sigma_q)[idx_v]
    return FeatureSeries(candidate, q - q[0], jacobians, q[0].copy(), sigma=sigma)


def regularizer_test(
    problem: Problem, series: FeatureSeries | None, basis: proj.NullSpace
) -> RegularizerTest | None:
    """The regularizer's invariant below the tasks of ``basis`` (module doc); None without a
    regularizer series."""
    if series is None:
        return None
    projector, _ = realized_projector(basis.project(series.jacobians), UNDAMPED)
    seen = (projector @ series.values[:, :, None])[:, :, 0]
    residual = proj.energy(problem.weights, seen)
    noise = float(np.sum(problem.weights * np.einsum("tij,j->t", projector**2, series.sigma**2)))
    settings = problem.settings
    allowance = settings.significance * noise
    allowance += settings.feasibility * proj.energy(problem.weights, series.values)
    left = proj.energy(problem.weights, proj.coordinates(basis, problem.v))
    return RegularizerTest(residual, allowance, left / problem.total)
