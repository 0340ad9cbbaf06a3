"""The posture regularizer of an inverse-dynamics QP, tested in the weak form of its PD law.

TSID solves one weighted level ``min Σ w_i ‖J_i q̈ + J̇_i q̇ - a_i*‖² + w_r ‖S q̈ - a_r‖²`` under
the dynamics and the contacts, with a posture task of small weight ``w_r`` over every actuated
joint (``S`` selects them) towards the first configuration ``q_0``:
``a_r = -Kp S d - Kd S q̇``, ``d = q - q_0``. Multiplying the QP's optimality condition by
``Zᵀ`` (``Z`` the null space of the tasks and the contacts) removes every task's term, so in the
directions the tasks leave free the regularizer's law holds exactly, whatever the weights:

    ``R (S q̈ + Kd S q̇ + Kp S d) = 0``,  ``R`` the projector onto the range of ``S Z(t)``.

It keeps no invariant of the configuration, unlike a kinematic QP's regularizer
(:mod:`taskrec.recognition.regularizer`): a slow PD (``Kp`` = 1 s⁻² in TSID's examples) carries
the motion that the turning of ``R`` feeds it. Differentiating encoders twice is hopeless
(σ = 1e-4 rad at 200 Hz puts 10 rad/s² of noise on ``q̈``), so the law is tested in its weak
form: against bumps ``φ_k`` (:func:`bumps`) that vanish with their derivative at both ends of
their support, two integrations by parts leave the displacements alone,

    ``E_k = ∫ [(φ_k R)'' - Kd (φ_k R)' + Kp φ_k R] S d dt = 0``,

linear in ``(Kd, Kp)``. ``R`` depends on the configuration only, so ``R'`` and ``R''`` are
differences of ``R`` on the decision grid; the encoder noise enters through ``d`` alone, white,
and the residual's noise is computed exactly (:func:`_noise`, the first sample's noise included:
it is in every ``d``). Least squares gives ``(Kd, Kp)``, and the motion follows a regularizer
when both are positive (a damped pull towards ``q_0``), the damping is needed (the law refitted
without it, ``Kd = 0``, leaves more residual by more than ``significance`` times the noise plus
``floor`` times the energy of the free directions' own ``q̈`` term: else an undamped oscillation
or a slow drift of the free joints, which a task left out gives them, passes for the pull; the
free directions' energy, not the whole motion's, since the question is what the damping term
explains of their motion) and the residual is within ``significance`` times its noise plus
``floor`` times the energy of the whole motion's ``q̈`` term (``R = I`` on the joints): the
share of a motion that kinematics does not model exactly, as the selection's floor, and of the
whole motion so that a task left out, whose motion the residual then carries, does not raise the
allowance with it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from taskrec.recognition import projection as proj

#: Width of a bump [s]: 20 decision samples, long against the grid's differences of ``R``, and a
#: 10 s motion gives 37 bumps (they overlap by three quarters).
BUMP_WIDTH = 1.0
#: Bumps start every ``width / BUMP_OVERLAP``.
BUMP_OVERLAP = 4


@dataclass(frozen=True)
class PDLawTest:
    """The weak-form test of the regularizer's PD law (module doc).

    Attributes:
        residual: ``Σ_k ‖E_k‖²`` at the least-squares ``(Kd, Kp)`` [rad²/s²].
        allowance: What noise and kinematics may leave of it.
        stiffness: The least-squares ``Kp`` [1/s²].
        damping: The least-squares ``Kd`` [1/s].
        undamped: ``Σ_k ‖E_k‖²`` of the law refitted without damping (``Kd = 0``) [rad²/s²].
        damping_allowance: What noise and kinematics may leave of ``undamped - residual``.
    """

    residual: float
    allowance: float
    stiffness: float
    damping: float
    undamped: float
    damping_allowance: float

    @property
    def damped(self) -> bool:
        """Whether the motion follows a damped pull towards ``q_0``: both gains positive, and
        the damping needed (module doc)."""
        needed = self.undamped - self.residual > self.damping_allowance
        return self.stiffness > 0.0 and self.damping > 0.0 and needed


def bump_starts(t: np.ndarray, width: float) -> np.ndarray:
    """Start times [s] of the bumps on times ``t``: every ``width / BUMP_OVERLAP`` from ``t[0]``,
    each bump's support ending within the motion."""
    return np.arange(t[0], t[-1] - width + 1e-12, width / BUMP_OVERLAP)


def bumps(
    t: np.ndarray, width: float, starts: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``φ_k(t) = (1 - x²)⁴`` with ``x = 2 (t - a_k) / width - 1`` on ``|x| < 1`` (0 outside),
    starting at ``starts`` (default :func:`bump_starts`), and their first and second time
    derivatives; each of shape ``(T, K)``. ``φ`` and ``φ'`` vanish at both ends."""
    starts = bump_starts(t, width) if starts is None else starts
    x = 2.0 * (t[:, None] - starts[None, :]) / width - 1.0
    u = np.where(np.abs(x) < 1.0, 1.0 - x**2, 0.0)
    rate = 2.0 / width
    return u**4, -8.0 * x * u**3 * rate, (-8.0 * u**3 + 48.0 * x**2 * u**2) * rate**2


def clear_starts(t: np.ndarray, width: float, stops: np.ndarray) -> np.ndarray:
    """The starts of the bumps (:func:`bump_starts`) whose open support holds none of the times
    ``stops`` [s]: where a joint limit stops a joint, the bound's multiplier enters the
    optimality condition (the QP's solution is no longer the unconstrained one's), and the
    projector ``R`` jumps where the limit's row joins the prior constraints, which its
    differences ``R'``, ``R''`` on the decision grid turn into spikes. The law holds on the
    other bumps; on a TSID dev draw whose arm stops on its limit at 0.47 rad/s, the two bumps
    over the stop carry the whole residual."""
    starts = bump_starts(t, width)
    if len(stops) == 0:
        return starts
    inside = (stops[None, :] > starts[:, None]) & (stops[None, :] < starts[:, None] + width)
    return starts[~inside.any(axis=1)]


def long_enough(t: np.ndarray) -> bool:
    """Whether decision times ``t`` [s] span two bumps, the shortest motion the test is made
    on (a shorter one has too few bumps to fit two gains against)."""
    return float(t[-1] - t[0]) >= 2.0 * BUMP_WIDTH


def free_projector(basis: proj.NullSpace, unseen: np.ndarray) -> np.ndarray:
    """``R(t)``, the projector onto the range of ``S Z(t)``, shape ``(T, nv, nv)``: the
    directions of the actuated joints that the tasks of ``basis`` leave free (``S`` zeroes the
    ``unseen`` tangent coordinates)."""
    free = basis.matrix().copy()
    free[:, unseen, :] = 0.0
    left, values, _ = proj.stacked_svd(free)
    left = left * (values > proj.RANK_TOLERANCE)[:, None, :]
    return left @ left.transpose(0, 2, 1)


def pd_law_test(
    t: np.ndarray,
    weights: np.ndarray,
    displacement: np.ndarray,
    sigma: np.ndarray,
    free: np.ndarray,
    thresholds: tuple[float, float],
    stops: np.ndarray | None = None,
) -> PDLawTest | None:
    """The weak-form test (module doc) on decision times ``t`` [s] (``(T,)``) with integration
    weights ``weights`` [s], joint displacements ``displacement`` ``S d`` [rad] (``(T, nv)``),
    encoder noise σ per tangent coordinate ``sigma`` [rad] (``(nv,)``, 0 where not seen), the
    projectors ``free`` (:func:`free_projector`) and ``thresholds`` = (significance, floor), on
    the bumps clear of ``stops`` (times [s] where a joint limit stops a joint,
    :func:`clear_starts`). None for a motion shorter than two bumps (:func:`long_enough`) or
    with fewer than two bumps clear of the stops."""
    if not long_enough(t):
        return None
    starts = clear_starts(t, BUMP_WIDTH, np.zeros(0) if stops is None else stops)
    if len(starts) < 2:
        return None
    phi = bumps(t, BUMP_WIDTH, starts)
    turning = (free, np.gradient(free, t, axis=0))
    projectors = (*turning, np.gradient(turning[1], t, axis=0))
    seen = [np.einsum("tij,tj->ti", m, displacement) for m in projectors]
    w = [p * weights[:, None] for p in phi]
    accel = w[2].T @ seen[0] + 2.0 * w[1].T @ seen[1] + w[0].T @ seen[2]
    velocity = -(w[1].T @ seen[0] + w[0].T @ seen[1])
    position = w[0].T @ seen[0]
    design = np.stack([velocity.ravel(), position.ravel()], axis=1)
    (damping, stiffness), *_ = np.linalg.lstsq(design, -accel.ravel(), rcond=None)
    residual = float(np.sum((accel.ravel() + design @ np.array([damping, stiffness])) ** 2))
    undamped = _undamped_residual(design[:, 1], accel.ravel())
    noise = _noise(phi, weights, projectors, sigma, (float(damping), float(stiffness)))
    significance, floor = thresholds
    motion = w[2].T @ displacement  # the whole motion's q̈ term: R = I on the joints
    allowance = significance * noise + floor * float(np.sum(motion**2))
    damping_allowance = significance * noise + floor * float(np.sum(accel**2))
    gains = (float(stiffness), float(damping))
    return PDLawTest(residual, allowance, *gains, undamped, damping_allowance)


def _undamped_residual(position: np.ndarray, accel: np.ndarray) -> float:
    """``Σ_k ‖E_k‖²`` of the law with ``Kd = 0`` and ``Kp`` refitted by least squares
    (``accel + Kp position`` ≈ 0, both flattened over bumps and joints)."""
    norm = float(position @ position)
    stiffness = -float(position @ accel) / norm if norm > 0.0 else 0.0
    return float(np.sum((accel + stiffness * position) ** 2))


def _noise(
    phi: tuple[np.ndarray, np.ndarray, np.ndarray],
    weights: np.ndarray,
    projectors: tuple[np.ndarray, ...],
    sigma: np.ndarray,
    gains: tuple[float, float],
) -> float:
    """Expected ``Σ_k ‖E_k‖²`` of white encoder noise of σ ``sigma`` (``(nv,)``) at gains
    ``(Kd, Kp)``: ``E_k = Σ_t G_k(t) (n_t - n_0)`` with ``G_k = w (α R + β R' + γ R'')``,
    ``α = φ'' - Kd φ' + Kp φ``, ``β = 2 φ' - Kd φ``, ``γ = φ``; its expectation is
    ``Σ_t ‖G_k(t) D‖²`` plus ``‖(Σ_t G_k(t)) D‖²`` for the first sample's ``n_0``
    (``D = diag(σ)``; ``G_k(0) = 0`` since every bump vanishes there)."""
    kd, kp = gains
    coefficients = [
        (phi[2] - kd * phi[1] + kp * phi[0]) * weights[:, None],
        (2.0 * phi[1] - kd * phi[0]) * weights[:, None],
        phi[0] * weights[:, None],
    ]
    scaled = [m * sigma[None, None, :] for m in projectors]
    white = 0.0
    for i, a in enumerate(scaled):
        for j in range(i, len(scaled)):
            trace = np.einsum("tab,tab->t", a, scaled[j])
            pair = np.sum(coefficients[i] * coefficients[j], axis=1)
            white += (1.0 if i == j else 2.0) * float(trace @ pair)
    summed = sum(np.einsum("tk,tab->kab", c, m) for c, m in zip(coefficients, scaled, strict=True))
    return white + float(np.sum(np.asarray(summed) ** 2))
