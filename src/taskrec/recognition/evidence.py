"""What recognition knows of each candidate: its fit, its noise, and whether it follows the
controller's law (steps 2 and 5 of :mod:`taskrec.recognition`), with the thresholds that decide
when a candidate is explained down to the noise."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.signal import savgol_filter

from taskrec.control.controller import SolverSettings, damped_inverse_singular_values
from taskrec.models.base import Fit
from taskrec.recognition import projection as proj
from taskrec.recognition.features import FeatureSeries
from taskrec.recognition.settings import RecognitionSettings
from taskrec.velocity import SMOOTHING_ORDER


@dataclass
class Candidate:
    """A candidate during recognition: its series, fit and selection bookkeeping."""

    series: FeatureSeries
    fit: Fit | None
    moving: bool
    explained: float = 0.0
    noise_score: float = 0.0
    selected: int = 0
    top: Consistency | None = None

    @property
    def name(self) -> str:
        """The candidate's name (``kind:frames``, as in the candidate library)."""
        return self.series.name

    @property
    def score(self) -> float:
        """Its fit's normalized residual ``1 - R²`` (dimensionless; infinite when not fitted)."""
        return self.fit.score if self.fit is not None else np.inf


@dataclass
class Problem:
    """What the selection works on: velocities, weights, noise and the prior null space."""

    v: np.ndarray
    weights: np.ndarray
    sigma_v: np.ndarray
    basis0: proj.NullSpace
    total: float
    settings: RecognitionSettings
    noise_total: float = 0.0
    window: int = 1
    #: Null spaces of task chains (:meth:`remaining`), keyed by their Jacobians' identities;
    #: each entry keeps those Jacobians alive, so that an identity is never reused.
    _chains: dict[tuple[int, ...], tuple[tuple[np.ndarray, ...], Any, Any]] = field(
        default_factory=dict, repr=False
    )

    def threshold(self, noise: float) -> float:
        """Energy [rad²/s] a share must exceed to be significant, given the energy ``noise``
        alone would give it: ``κ · noise + ε · total``."""
        return self.settings.significance * noise + self.settings.floor * self.total

    def remaining(self, tasks: Sequence[Candidate]) -> tuple[float, float, proj.NullSpace]:
        """``(E, threshold, Z)`` once ``tasks`` are added to the prior constraints.

        The null space of a set of tasks does not depend on their order, so they are added in
        a canonical one (by name, then gaze point), and every chain built is kept with its
        prefixes: the selection and the simplification ask for overlapping sets many times."""
        tasks = sorted(tasks, key=_canonical)
        key = tuple(id(task.series.jacobians) for task in tasks)
        found = self._chains.get(key)
        if found is not None and found[2] is not None:
            return found[2]
        start = max(k for k in range(len(key) + 1) if k == 0 or key[:k] in self._chains)
        basis = self._chains[key[:start]][1] if start else self.basis0
        for k in range(start, len(tasks)):
            basis = proj.reduce(basis, proj.row_space(tasks[k].series.jacobians, basis))
            jacobians = tuple(task.series.jacobians for task in tasks[: k + 1])
            self._chains[key[: k + 1]] = (jacobians, basis, None)
        u = proj.coordinates(basis, self.v)
        noise = proj.noise_energy(self.weights, basis, self.sigma_v)
        out = (proj.energy(self.weights, u), self.threshold(noise), basis)
        if tasks:
            self._chains[key] = (self._chains[key][0], basis, out)
        return out

    def explains(self, cand: Candidate, basis: proj.NullSpace) -> bool:
        """True when ``cand`` would remove a significant part of the motion left by ``basis``."""
        u = proj.coordinates(basis, self.v)
        gain, noise = proj.shares(self.weights, basis, u, [cand.series.jacobians], self.sigma_v)
        return float(gain[0]) > self.threshold(float(noise[0]))


def _canonical(cand: Candidate) -> tuple[str, tuple[float, ...]]:
    """A candidate's place in the canonical order of :meth:`Problem.remaining`."""
    point = cand.series.extra.get("point")
    return cand.name, () if point is None else tuple(np.asarray(point, dtype=float).tolist())


#: A fit within this multiple of its noise-only score (plus ``SCORE_FLOOR``) explains its
#: trajectory fully: a perfect model leaves the noise's share ``Σσ²T / Σ‖y - ȳ‖²`` give or take
#: a few percent over hundreds of samples; the margin covers the σ estimate's error.
NOISE_SCORE_MARGIN = 2.0
SCORE_FLOOR = 1e-5


def fit_full(cand: Candidate) -> bool:
    """A moving candidate whose model leaves no more than the noise does (module constants)."""
    return cand.moving and cand.score <= NOISE_SCORE_MARGIN * cand.noise_score + SCORE_FLOOR


def fully_explained(cand: Candidate) -> bool:
    """A moving candidate explained down to the noise by its temporal model, or by the
    controller's law directly below the contacts (a task the controller damps is not a pure
    exponential, but follows that law)."""
    return fit_full(cand) or (cand.moving and cand.top is not None and cand.top.consistent)


def evidence_rank(cand: Candidate) -> int:
    """0 for a hold or a candidate its temporal model explains down to the noise (the paper's
    evidence), 1 for one accepted only because it follows the controller's law."""
    return 0 if not cand.moving or fit_full(cand) else 1


@dataclass
class Consistency:
    """How well a task at some level follows the controller's law (module doc, step 5).

    Attributes:
        residual: ``Σ w ‖y - R(-λ f + c)‖²`` at the least-squares optimum.
        allowance: What noise and the Lie-group nonlinearity may leave of it.
        gain: The least-squares ``λ`` [1/s].
        final: ``x3 = c / λ``, the feature value the task drives to, shape ``(m,)``.
        noise: What velocity noise alone puts into ``Σ w ‖y‖²``.
    """

    residual: float
    allowance: float
    gain: float
    final: np.ndarray
    noise: float = 0.0

    @property
    def consistent(self) -> bool:
        """True when the controller-law residual is within what noise and kinematics allow."""
        return self.residual <= self.allowance


def smoothed(values: np.ndarray, window: int) -> np.ndarray:
    """``values`` ``(T, m)`` through the Savitzky–Golay filter of the velocities
    (:mod:`taskrec.velocity`), so that the law ``J q̇ = -λ f + c`` holds between the smoothed
    velocity and the equally smoothed feature (the filter is linear and keeps constants)."""
    if window <= 1 or len(values) < window:
        return values
    return savgol_filter(values, window, SMOOTHING_ORDER, axis=0, mode="interp")


def _realized(projected: np.ndarray, control: SolverSettings) -> tuple[np.ndarray, np.ndarray]:
    """``R = U diag(σ d(σ)) Uᵀ`` at every sample (:func:`consistency`) for ``J Z`` of shape
    ``(T, m, r)``, and where it is exactly the identity, shape ``(T,)``: at samples where every
    singular value is provably at or above the controller's damping threshold (and kept by the
    rank tolerance), ``σ d(σ) = 1``; the others need the singular values."""
    n, m = projected.shape[:2]
    gram = projected @ projected.transpose(0, 2, 1)
    size = np.sqrt(np.sum(gram**2, axis=(1, 2)))
    smallest = proj.smallest_eigenvalue_bound(gram)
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


def consistency(problem: Problem, cand: Candidate, basis: proj.NullSpace) -> Consistency:
    """Test the task against the controller's law at the level below the tasks of ``basis``.

    At level ``i`` the controller gives ``J q̇ = (I - R) h + R ė*`` with ``h = J (I - P) q̇`` the
    velocity of the higher levels seen by the task, ``ė* = -λ (f - x3)``, and
    ``R = U diag(σ_j d(σ_j)) Uᵀ`` from the SVD ``J Z = U S Vᵀ`` and the damped inverse ``d`` of the
    controller's settings (``R`` is the projector ``Π`` onto the task's free directions when no
    singular value is damped). So ``y = J P q̇ + R h = R (-λ f + c)``, linear in ``(λ, c = λ x3)``.
    """
    series, w = cand.series, problem.weights
    jac, v = series.jacobians, problem.v
    projected = basis.project(jac)  # J Z
    realized, exact = _realized(projected, problem.settings.controller)
    # y = G q̇ with G = J P + R (J - J P): G = J where R = I.
    gain_matrix = jac
    if not np.all(exact):
        poor = ~exact
        gain_matrix = np.array(jac)
        through = projected[poor] @ basis.base[poor].transpose(0, 2, 1)  # J Z Zᵀ = J P
        gain_matrix[poor] = through + realized[poor] @ (jac[poor] - through)
    y = (gain_matrix @ v[:, :, None])[:, :, 0]
    f = smoothed(series.values, problem.window)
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
    return Consistency(residual, allowance, lam, final, noise)
