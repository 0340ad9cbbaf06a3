"""The controller-law test: does a candidate follow the stack of tasks' control law at the level
below a set of tasks (step 5 of :mod:`taskrec.recognition.pipeline`)?

At level ``i`` the controller gives ``J q̇ = (I - R) h + R ė*`` with ``h = J (I - P) q̇`` the
velocity of the higher levels seen by the task, ``ė* = -λ (f - x3)``, and
``R = U diag(σ_j d(σ_j)) Uᵀ`` from the SVD ``J Z = U S Vᵀ`` and the damped inverse ``d`` of the
controller's settings (``R`` is the projector ``Π`` onto the task's free directions when no
singular value is damped). So ``y = J P q̇ + R h = R (-λ f + c)`` is linear in
``(λ, c = λ x3)``, and a least-squares residual within what noise and the Lie-group
nonlinearity allow says the task follows the law there (:func:`consistency`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from taskrec.control.controller import SolverSettings, damped_inverse_singular_values
from taskrec.recognition import projection as proj
from taskrec.recognition.energy_shares import smallest_eigenvalue_bound
from taskrec.recognition.features import FeatureSeries
from taskrec.recognition.problem import Problem, memo


@dataclass
class Consistency:
    """How well a task at some level follows the controller's law (module doc).

    Attributes:
        residual: ``Σ w ‖y - R(-λ f + c)‖²`` at the least-squares optimum.
        allowance: What noise and the Lie-group nonlinearity may leave of it.
        gain: The least-squares ``λ`` [1/s].
        final: ``x3 = c / λ``, the feature value the task drives to, shape ``(m,)``.
        noise: What velocity noise alone puts into ``Σ w ‖y‖²``.
        max_gain: The fastest gain a law may have (:attr:`Problem.max_gain`) [1/s].
    """

    residual: float
    allowance: float
    gain: float
    final: np.ndarray
    noise: float = 0.0
    max_gain: float = np.inf

    @property
    def consistent(self) -> bool:
        """True when the controller-law residual is within what noise and kinematics allow,
        at a gain below ``max_gain``."""
        return self.residual <= self.allowance and self.gain < self.max_gain


def realized_projector(
    projected: np.ndarray, control: SolverSettings
) -> tuple[np.ndarray, np.ndarray]:
    """``R = U diag(σ d(σ)) Uᵀ`` at every sample (:func:`consistency`) for ``J Z`` of shape
    ``(T, m, r)``, and where it is exactly the identity, shape ``(T,)``: at samples where every
    singular value is provably at or above the controller's damping threshold (and kept by the
    rank tolerance), ``σ d(σ) = 1``; the others need the singular values."""
    n, m = projected.shape[:2]
    gram = projected @ projected.transpose(0, 2, 1)
    size = np.sqrt(np.sum(gram**2, axis=(1, 2)))
    smallest = smallest_eigenvalue_bound(gram)
    exact = smallest > max(control.damping_threshold, 0.0) ** 2
    exact &= smallest > proj.WELL_CONDITIONED**2 * np.maximum(1.0, size)
    realized = np.broadcast_to(np.eye(m), (n, m, m)).copy()
    if not np.all(exact):
        poor = ~exact
        space = proj.row_space_of(projected[poor])
        rho = space.values * damped_inverse_singular_values(
            space.values, control.damping, control.damping_threshold
        )
        realized[poor] = (space.left * rho[:, None, :]) @ space.left.transpose(0, 2, 1)
    return realized, exact


def _law_velocity(
    jac: np.ndarray,
    projected: np.ndarray,
    realized: np.ndarray,
    exact: np.ndarray,
    basis: proj.NullSpace,
) -> np.ndarray:
    """``G`` of ``y = G q̇``, shape ``(T, m, nv)``: ``G = J P + R (J - J P)``, which is ``J``
    at the samples where ``R = I`` (``exact``)."""
    if np.all(exact):
        return jac
    poor = ~exact
    gain_matrix = np.array(jac)
    through = projected[poor] @ basis.base[poor].transpose(0, 2, 1)  # J Z Zᵀ = J P
    gain_matrix[poor] = through + realized[poor] @ (jac[poor] - through)
    return gain_matrix


def consistency(
    problem: Problem,
    series: FeatureSeries,
    basis: proj.NullSpace,
    law: SolverSettings | None = None,
) -> Consistency:
    """Test the candidate of ``series`` against the controller's law at the level below the
    tasks of ``basis`` (module doc): least squares of ``y = R (-λ f + c)`` over the samples,
    weighted by the problem's integration weights; ``R`` is that of ``law`` (the problem's
    when None). Kept on ``problem`` per series, null space and law: the selection, the damping
    estimate and the verdict test the same candidates below the same tasks again (the result
    is shared: read it, do not change it)."""
    tested = problem.law if law is None else law

    def compute() -> Consistency:
        test = _consistency(problem, series, basis, tested)
        test.final.flags.writeable = False
        return test

    key = (id(series), id(basis), tested, problem.max_gain, problem.window)
    return memo(problem.law_tests, key, series, basis, compute)


def _consistency(
    problem: Problem, series: FeatureSeries, basis: proj.NullSpace, law: SolverSettings
) -> Consistency:
    """:func:`consistency`, computed."""
    w = problem.weights
    jac, v = series.jacobians, problem.v
    projected = basis.project(jac)  # J Z
    realized, exact = realized_projector(projected, law)
    gain_matrix = _law_velocity(jac, projected, realized, exact, basis)
    y = (gain_matrix @ v[:, :, None])[:, :, 0]
    f = problem.smoothed(series.values)
    m = f.shape[1]
    design = np.concatenate([-(realized @ f[:, :, None]), realized], axis=2)  # (T, m, 1 + m)
    sw = np.sqrt(w)[:, None]
    a = (design * sw[:, :, None]).reshape(-1, m + 1)
    b = (y * sw).reshape(-1)
    theta, *_ = np.linalg.lstsq(a, b, rcond=None)
    residual = float(np.sum((a @ theta - b) ** 2))
    variance = np.broadcast_to(problem.sigma_v**2, (len(w), jac.shape[2]))
    noise = float(np.sum(w * np.einsum("tmv,tmv,tv->t", gain_matrix, gain_matrix, variance)))
    settings = problem.settings
    allowance = settings.significance * noise + settings.feasibility * float(np.sum(b**2))
    lam = float(theta[0])
    final = theta[1:] / lam if abs(lam) > 1e-9 else np.zeros(m)
    return Consistency(residual, allowance, lam, final, noise, problem.max_gain)
