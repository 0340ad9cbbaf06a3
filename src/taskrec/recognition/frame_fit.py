"""Fitting the target of a frame candidate (some rows of the local SE(3) log).

A frame task (:class:`taskrec.tasks.FrameTask`, the error of pink's, mink's and TSID's frame
tasks) drives ``e = log6(M*⁻¹ M)[dims]`` to 0: unhindered, ``e(t) = e_0 a(t)`` with
``a(t) = exp(-λ t)``. With a proper subset of the rows this holds only in the axes of the true
target ``M* = (R*, p*)``: the translation rows are ``V⁻¹(θ) R*ᵀ (p - p*)`` with
``θ = log3(R*ᵀ R)``, so the frame's rotation bends them, and the target at the initial value
(how other candidates' features are built, :mod:`taskrec.recognition.features`) gives neither
an exponential nor the task's row space. As a gaze's point is
(:mod:`taskrec.recognition.gaze_fit`), the target is fitted first and the series built at it:

* ``R*``: when ``dims`` has no rotation row, the frame's initial rotation ``R_0``. The rotation
  is then not controlled and enters the error only through ``θ``, so it is weakly observable;
  ``R* = R_0`` is the common use (a target made by translating the frame's current placement,
  as pink's ``set_target_from_configuration`` followed by a translation does). With rotation
  rows, ``R*`` is fitted, from the orientation's exponential fit ``R_0 exp3(x3)``.
* ``p*`` (when ``dims`` has a translation row; the rotation rows do not depend on it): from the
  world-position exponential fit's final value ``x3``.
* Then ``(p*, R*, log λ)`` by least squares (:func:`scipy.optimize.least_squares`) so that
  ``e(t)`` is best explained by ``A a(t)``, the amplitude ``A`` linear (variable projection: it
  is ``e_0`` for an exact fit, and does not rest on the first sample alone).
* Without rotation rows, ``R*`` stays ``R_0``. Freed, it would make the candidate 3 parameters
  richer than the world position it looks like, and able to mimic a world position whose frame
  turns below its fit's numerical floor (the two are told apart by their fit scores,
  :func:`taskrec.recognition.simplify.frame_look_alikes`): a target rotation set apart from
  ``R_0`` is a limitation (such a motion is explained by other candidates, a pose for one).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from scipy.optimize import least_squares

from taskrec.kinematics import FramePath
from taskrec.models.exponential import ExponentialModel, ExponentialParams
from taskrec.recognition.candidates import Candidate
from taskrec.recognition.features import FeatureSeries
from taskrec.tasks.frame import DEFAULT_ROWS, relative_errors, relative_log

#: Log-rates [log(1/s)] the fit's rate is held within: 1e-6 to 2e4 per second.
LOG_RATE_RANGE = (-14.0, 10.0)
#: Residual evaluations the least squares may make.
MAX_EVALUATIONS = 300


@dataclass
class FrameTarget:
    """The fitted target of a frame candidate and the fit's exponential.

    Attributes:
        target: ``M*`` (world ← target), ``pin.SE3``.
        rate: Decay rate [1/s].
        cost: Normalized residual ``Σ‖e - A a(t)‖² / Σ‖e_s - ē_s‖²`` at the optimum, ``e_s``
            the error at the starting target (dimensionless).
    """

    target: pin.SE3
    rate: float
    cost: float


def _rate(log_rate: float) -> float:
    """The decay rate [1/s] of a log-rate, held within :data:`LOG_RATE_RANGE`."""
    return float(np.exp(np.clip(log_rate, *LOG_RATE_RANGE)))


def _exponential(t: np.ndarray, y: np.ndarray) -> ExponentialParams | None:
    """The exponential fit's parameters of ``y`` ``(T, m)`` at times ``t`` [s] from 0."""
    params = ExponentialModel().fit(t, y).params
    return params if isinstance(params, ExponentialParams) else None


def start_target(t: np.ndarray, path: FramePath, dims: Sequence[int]) -> tuple[pin.SE3, float]:
    """The least squares' starting target and rate [1/s] (module doc): translation from the
    world position's exponential fit, rotation ``R_0`` or, with rotation rows, ``R_0 exp3(x3)``
    of the exponential fit of ``log3(R_0ᵀ R)``."""
    rotation, translation = path.rotations[0], path.translations[0]
    rates = []
    if any(d < 3 for d in dims):
        position = _exponential(t, path.translations)
        if position is not None:
            translation, rates = np.asarray(position.target), [position.rate]
    if any(d >= 3 for d in dims):
        logs = np.array([pin.log3(path.rotations[0].T @ r) for r in path.rotations])
        turn = _exponential(t, logs)
        if turn is not None:
            rotation = path.rotations[0] @ pin.exp3(np.asarray(turn.target))
            rates.append(turn.rate)
    rate = float(np.mean(rates)) if rates else 3.0 / max(float(t[-1]), 1e-6)
    return pin.SE3(rotation, np.asarray(translation, dtype=float)), rate


def _placement(start: pin.SE3, x: np.ndarray, translate: bool, turn: bool) -> pin.SE3:
    """The target of parameters ``x = (δp [m] if translate, ω [rad] if turn, log rate)``:
    ``M* = (R_s exp3(ω), p_s + δp)`` from the start ``(R_s, p_s)``."""
    translation, rotation = start.translation, start.rotation
    if translate:
        translation = translation + x[:3]
    if turn:
        rotation = rotation @ pin.exp3(x[3 * translate : 3 * translate + 3])
    return pin.SE3(rotation, translation)


@dataclass
class _Problem:
    """The least squares of a frame candidate's target: the frame's ``path``, times ``t`` [s]
    from 0, the rows ``dims``, and ``scale``, the spread of the error at the first start (the
    residual's unit)."""

    t: np.ndarray
    path: FramePath
    dims: Sequence[int]
    scale: float

    #: Without rotation rows, ``R*`` fixed: ``V⁻¹(θ_k) R*ᵀ`` at every sample, ``(T, 3, 3)``,
    #: and the translation rows at the start (:meth:`fix_rotation`).
    coupling: np.ndarray | None = None
    at_start: np.ndarray | None = None

    def fix_rotation(self, start: pin.SE3) -> None:
        """Prepare the errors of the targets ``(R_s, p_s + δp)``: the translation rows of
        ``log6(M*⁻¹ M)`` are ``V⁻¹(θ) R*ᵀ (p - p*)`` with ``θ = log3(R*ᵀ R)``, which does not
        depend on ``p*``, so they are linear in ``δp``. ``V(θ)`` is SO(3)'s left Jacobian,
        whose inverse is the transpose of the right one's, Pinocchio's ``Jlog3``."""
        relative = start.rotation.T @ self.path.rotations
        inverse = np.array([pin.Jlog3(r) for r in relative]).transpose(0, 2, 1)  # V⁻¹(θ_k)
        self.coupling = inverse @ start.rotation.T
        offsets = self.path.translations - start.translation
        self.at_start = (self.coupling @ offsets[:, :, None])[:, :, 0]

    def errors(self, target: pin.SE3) -> np.ndarray:
        """``log6(M*⁻¹ M)[dims]`` along the path, shape ``(T, m)``."""
        return relative_errors(self.path.rotations, self.path.translations, target, self.dims)[0]

    def translated_errors(self, shift: np.ndarray) -> np.ndarray | None:
        """:meth:`errors` at the prepared start translated by ``shift`` [m]; None when no
        start is prepared."""
        if self.coupling is None or self.at_start is None:
            return None
        return (self.at_start - self.coupling @ shift)[:, list(self.dims)]

    def residual(self, start: pin.SE3, translate: bool, turn: bool, x: np.ndarray) -> np.ndarray:
        """``(e - a(t) A) / scale`` flattened, ``A = a·e / a·a`` (variable projection)."""
        errors = None if turn else self.translated_errors(x[:3])
        if errors is None:
            errors = self.errors(_placement(start, x, translate, turn))
        decay = np.exp(-_rate(x[-1]) * self.t)
        amplitude = decay @ errors / max(float(decay @ decay), 1e-300)
        return (errors - decay[:, None] * amplitude[None, :]).ravel() / self.scale

    def translation_jacobian(self, x: np.ndarray) -> np.ndarray:
        """∂ :meth:`residual` / ∂x with the rotation fixed (:meth:`fix_rotation`), shape
        ``(T m, 4)`` for ``x = (δp, log λ)``.

        The errors ``e = e_s - C δp`` are linear in the shift, so with ``d = exp(-λ t)`` and
        the residual ``r = (e - d Aᵀ) / scale``, ``A = eᵀd / dᵀd``:
        ``∂r/∂δp = -(C - d (dᵀC) / dᵀd) / scale`` and
        ``∂r/∂log λ = -(d' Aᵀ + d A'ᵀ) / scale`` with ``d' = -λ t d`` (0 where the rate is held
        at an end of :data:`LOG_RATE_RANGE`)."""
        assert self.coupling is not None
        errors = self.translated_errors(x[:3])
        assert errors is not None
        rows = self.coupling[:, list(self.dims), :]  # C: (T, m, 3)
        rate = _rate(x[-1])
        decay = np.exp(-rate * self.t)
        norm = max(float(decay @ decay), 1e-300)
        amplitude = decay @ errors / norm
        along = np.einsum("t,tmi->mi", decay, rows) / norm
        d_shift = -(rows - decay[:, None, None] * along[None])
        inside = float(LOG_RATE_RANGE[0] < x[-1] < LOG_RATE_RANGE[1])
        d_decay = -rate * self.t * decay * inside
        d_amplitude = d_decay @ errors / norm - amplitude * 2.0 * float(decay @ d_decay) / norm
        d_rate = -(d_decay[:, None] * amplitude[None, :] + decay[:, None] * d_amplitude[None, :])
        jac = np.concatenate([d_shift, d_rate[:, :, None]], axis=2)
        return jac.reshape(-1, 4) / self.scale

    def solve(self, start: pin.SE3, rate: float, translate: bool, turn: bool) -> FrameTarget:
        """The least-squares target and rate from ``start`` and ``rate`` [1/s], with the
        translation (``translate``) and the rotation (``turn``) free: with the rotation fixed
        the Jacobian is analytic (:meth:`translation_jacobian`), else finite differences."""
        x0 = np.zeros(3 * (translate + turn) + 1)
        x0[-1] = np.log(max(rate, 1e-6))
        analytic = translate and not turn and self.coupling is not None
        result = least_squares(
            lambda x: self.residual(start, translate, turn, x),
            x0,
            jac=self.translation_jacobian if analytic else "2-point",
            method="lm",
            max_nfev=MAX_EVALUATIONS,
        )
        target = _placement(start, result.x, translate, turn)
        return FrameTarget(target, _rate(result.x[-1]), float(np.sum(result.fun**2)))


def fit_frame_target(
    t: np.ndarray, path: FramePath, dims: Sequence[int] = DEFAULT_ROWS
) -> FrameTarget:
    """Fit the target placement and the rate of a frame candidate on rows ``dims`` to the
    frame's path (times ``t`` [s] from 0; module doc)."""
    t = np.asarray(t, dtype=float) - float(t[0])
    start, rate0 = start_target(t, path, dims)
    errors = relative_errors(path.rotations, path.translations, start, dims)[0]
    scale = float(np.sqrt(np.sum((errors - errors.mean(axis=0)) ** 2))) + 1e-12
    problem = _Problem(t, path, dims, scale)
    translate, turn = any(d < 3 for d in dims), any(d >= 3 for d in dims)
    if translate and not turn:
        problem.fix_rotation(start)
    return problem.solve(start, rate0, translate, turn)


def frame_series(candidate: Candidate, path: FramePath, target: pin.SE3) -> FeatureSeries:
    """The frame candidate's series at a known target: ``e(t) - e(0)`` with
    ``e = log6(M*⁻¹ M)[dims]``, its Jacobian ``(Jlog6 · J_LOCAL)[dims]`` ``(T, m, nv)``, the
    initial placement, and the target with ``e(0)`` (:class:`FeatureSeries`)."""
    dims = candidate.dims or DEFAULT_ROWS
    errors, jlog = relative_log(path.rotations, path.translations, target, dims)
    initial = pin.SE3(path.rotations[0], path.translations[0])
    return FeatureSeries(
        candidate,
        errors - errors[0],
        jlog @ path.jacobians,
        initial,
        target=pin.SE3(target),
        target_error=errors[0].copy(),
    )
