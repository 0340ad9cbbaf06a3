"""The second-order (PD) model of a task driven by an inverse-dynamics controller (TSID).

Under the task-space law ``ë = -Kp e - Kd ė`` with ``e = y - x3`` an unhindered task's feature
follows, for every component of ``y`` with the same gains,

.. math:: y(t) = x_3 + φ_1(t)\\,(y_0 - x_3) + φ_2(t)\\,v_0,

where ``(φ1, φ2)`` is the first row of ``exp(A t)``, ``A = [[0, 1], [-Kp, -Kd]]``: ``φ1`` is the
free response to a unit error at rest, ``φ2`` the response to a unit initial velocity. With
``σ = Kd/2`` and ``q = σ² - Kp`` (``q < 0`` under-damped, ``q = 0`` critically damped, ``q > 0``
over-damped),

.. math:: φ_2 = e^{-σt}\\,\\frac{\\sinh(\\sqrt{q}\\,t)}{\\sqrt{q}}, \\qquad
          φ_1 = e^{-σt}\\cosh(\\sqrt{q}\\,t) + σ φ_2,

both entire functions of ``q`` (``sin``/``cos`` of ``√-q`` for ``q < 0``, ``t e^{-σt}`` at
``q = 0``): the model is smooth through the critically damped case ``ζ = 1``, where the two roots
of ``s² + Kd s + Kp`` meet. They are evaluated from the roots (``sinc``, ``expm1``), which neither
overflows nor cancels.

**Fit (variable projection).** Given ``(Kp, Kd)`` the trajectory is linear in
``(y0 - x3, v0, x3)``, per component on the shared basis ``(φ1, φ2, 1)``: these are eliminated by
linear least squares and only ``(log ω, log ζ)`` (``ω = √Kp``, ``ζ = Kd / (2√Kp)``) are searched,
by bounded trust-region least squares on the projected residual. The initial velocity ``v0`` is
fitted, not assumed zero. With ``critically_damped=True`` ``ζ = 1`` is fixed and only ``log ω``
is searched.

**First guess.** Integrating the law twice from 0 gives, per component,
``y(t) = a + b t + c t² - Kp ∬y - Kd ∫y`` with ``a = y0``, ``b = v0 + Kd y0``, ``c = Kp x3 / 2``:
linear in ``(Kp, Kd)`` once the polynomial ``(1, t, t²)`` is projected out. The integrals
(trapezoid rule) average the noise instead of amplifying it as finite differences would. The
search starts from the better (lower projected misfit) of that guess and a coarse grid of
``(ω, ζ)``.

**Discrete controller.** What is fitted is the *continuous* law ``(Kp, Kd)``. A controller of
period ``Δt`` integrating ``v += a Δt; x += v Δt`` (``"semi_implicit"``, or the other
:data:`SCHEMES`) is a linear recurrence whose sampled response is exactly a sum of two modes
``z^k``, i.e. exactly a continuous response with poles ``ln(z) / Δt``: the fit is unbiased for
those poles, and the controller's own gains follow from :func:`discrete_gains` (reported as
``controller_stiffness``, ``controller_damping`` at the ``period`` given to :meth:`PDModel.fit`);
:func:`continuous_gains` is the inverse. The poles match when the controller's period divides the
sample spacing (``t`` a subsample of the controller's instants). Taking the continuous gains for
the controller's is biased by about ``Kd Δt / 2`` relative (semi-implicit scheme): 1 % at
``Kd = 20 1/s`` and ``Δt = 1 ms``, 5 % at ``Δt = 5 ms``. The fitted ``v0`` is that of the
equivalent continuous response: a semi-implicit controller starting at rest looks like one
starting at ``v0 ≈ -Kp Δt e0 / 2``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from taskrec.errors import TaskrecError
from taskrec.models.base import Fit, FitParams, TemporalModel, check_trajectory, fit_quality
from taskrec.models.minimum_jerk import NOISE_MARGIN
from taskrec.velocity import estimate_noise

#: Fewest samples a PD fit accepts (five linear and two nonlinear parameters need more).
MIN_SAMPLES = 8
#: Integration schemes of a discrete controller of period ``Δt`` under ``a = -Kp x - Kd v``, as
#: ``(α, β)`` of its transition matrix's trace ``2 - Kd Δt - α Kp Δt²`` and determinant
#: ``1 - Kd Δt + β Kp Δt²`` (always ``α + β = 1``). ``"semi_implicit"``: ``v += a Δt; x += v Δt``;
#: ``"constant_acceleration"``: ``x += v Δt + a Δt²/2; v += a Δt``; ``"explicit"``:
#: ``x += v Δt; v += a Δt``.
SCHEMES: dict[str, tuple[float, float]] = {
    "semi_implicit": (1.0, 0.0),
    "constant_acceleration": (0.5, 0.5),
    "explicit": (0.0, 1.0),
}
#: Range of damping ratios searched.
DAMPING_RATIOS = (1e-2, 1e2)
#: Damping ratios and number of natural frequencies of the coarse grid the search may start from
#: when the integral guess does not lead to a fit at the noise level.
GRID_RATIOS = (0.15, 0.4, 1.0, 2.5, 6.0)
GRID_FREQUENCIES = 10
#: Relative tolerance on the misfit and on ``(log ω, log ζ)`` of each search, and its budget of
#: residual evaluations (a trajectory with a single mode, e.g. an exponential, leaves the other
#: pole undetermined and the search would otherwise wander along a flat valley).
TOLERANCE = 1e-10
MAX_EVALUATIONS = 100
#: The search also stops when a step lowers the misfit by less than this share of the misfit
#: per fitted value: with ``n`` values of noise ``σ``, a step gaining ``ε σ²`` moves the gains by
#: about ``√ε`` of their standard error (0.1 here), not worth more evaluations.
FTOL_PER_VALUE = 1e-2


def pd_basis(t: np.ndarray, stiffness: float, damping: float) -> tuple[np.ndarray, np.ndarray]:
    """Free responses ``(φ1, φ2)`` (each shape ``(T,)``) of ``ë = -Kp e - Kd ė`` at times ``t``
    [s]: ``φ1`` from ``e(0) = 1, ė(0) = 0``, ``φ2`` from ``e(0) = 0, ė(0) = 1`` [s].

    Args:
        t: Times [s] from the initial state, shape ``(T,)``.
        stiffness: ``Kp`` [1/s²], ``> 0``.
        damping: ``Kd`` [1/s], ``>= 0``.
    """
    sigma = 0.5 * damping
    q = sigma * sigma - stiffness
    if q < 0:
        w = np.sqrt(-q)
        decay = np.exp(-sigma * t)
        phi2 = decay * t * np.sinc(w * t / np.pi)
        return decay * np.cos(w * t) + sigma * phi2, phi2
    s = np.sqrt(q)
    rate = stiffness / (sigma + s) if sigma + s > 0 else 0.0  # -r1 = σ - √q, no cancellation
    slow = np.exp(-rate * t)
    x = 2.0 * s * t
    safe = np.where(x > 0, x, 1.0)
    ratio = np.where(x > 0, -np.expm1(-safe) / safe, 1.0)  # (1 - e^{-x}) / x, 1 at x = 0
    phi2 = slow * t * ratio
    return slow * 0.5 * (1.0 + np.exp(-x)) + sigma * phi2, phi2


def pd_response(
    t: np.ndarray,
    stiffness: float,
    damping: float,
    initial: np.ndarray,
    initial_velocity: np.ndarray,
    final: np.ndarray,
) -> np.ndarray:
    """Position, velocity and acceleration of the PD response, shape ``(T, 3, m)``.

    Args:
        t: Times [s] from the initial state, shape ``(T,)``.
        stiffness: ``Kp`` [1/s²].
        damping: ``Kd`` [1/s].
        initial: ``y(0)``, shape ``(m,)`` (the trajectory's units).
        initial_velocity: ``ẏ(0)`` [units/s], shape ``(m,)``.
        final: The target ``x3``, shape ``(m,)``.
    """
    phi1, phi2 = pd_basis(t, stiffness, damping)
    dphi1, dphi2 = -stiffness * phi2, phi1 - damping * phi2  # d/dt of exp(At)'s first row
    error = np.asarray(initial, dtype=float) - final
    v0 = np.asarray(initial_velocity, dtype=float)
    position = final + np.outer(phi1, error) + np.outer(phi2, v0)
    velocity = np.outer(dphi1, error) + np.outer(dphi2, v0)
    acceleration = -stiffness * (position - final) - damping * velocity
    return np.stack([position, velocity, acceleration], axis=1)


def _scheme(scheme: str) -> tuple[float, float]:
    if scheme not in SCHEMES:
        raise TaskrecError(f"unknown integration scheme '{scheme}' (known: {', '.join(SCHEMES)})")
    return SCHEMES[scheme]


def discrete_gains(
    stiffness: float, damping: float, period: float, scheme: str = "semi_implicit"
) -> tuple[float, float]:
    """The gains ``(Kp, Kd)`` [1/s², 1/s] of a discrete controller of period ``Δt`` [s] and
    integration ``scheme`` (:data:`SCHEMES`) whose sampled response equals the continuous
    response of ``stiffness`` [1/s²] and ``damping`` [1/s] (same poles ``z = e^{rΔt}``)."""
    _, beta = _scheme(scheme)
    sigma = 0.5 * damping
    q = sigma * sigma - stiffness
    if q < 0:  # (1 - z)(1 - z̄) = |1 - e^{(-σ + iw)Δt}|²
        w, decay = np.sqrt(-q), np.exp(-sigma * period)
        real = -np.expm1(-sigma * period) + 2.0 * decay * np.sin(0.5 * w * period) ** 2
        product = real**2 + (decay * np.sin(w * period)) ** 2
    else:
        s = np.sqrt(q)
        slow = -stiffness / (sigma + s)
        product = np.expm1(slow * period) * np.expm1((-sigma - s) * period)
    kp = float(product / period**2)  # 1 - trace + det = (1 - z1)(1 - z2)
    kd = float((-np.expm1(-damping * period) + beta * kp * period**2) / period)
    return kp, kd


def continuous_gains(
    stiffness: float, damping: float, period: float, scheme: str = "semi_implicit"
) -> tuple[float, float] | None:
    """The continuous ``(Kp, Kd)`` [1/s², 1/s] whose response, sampled at period ``Δt`` [s],
    equals that of the discrete controller of gains ``stiffness`` [1/s²] and ``damping``
    [1/s] with ``scheme``; None when no continuous law matches (a pole ``z <= 0``)."""
    alpha, beta = _scheme(scheme)
    trace = 2.0 - damping * period - alpha * stiffness * period**2
    det = 1.0 - damping * period + beta * stiffness * period**2
    if det <= 0:
        return None
    discriminant = trace * trace - 4.0 * det
    kd = float(-np.log(det) / period)
    if discriminant < 0:
        theta = float(np.arccos(np.clip(trace / (2.0 * np.sqrt(det)), -1.0, 1.0)))
        return float(kd**2 / 4.0 + (theta / period) ** 2), kd
    root = np.sqrt(discriminant)
    z1, z2 = 0.5 * (trace + root), 0.5 * (trace - root)
    if z2 <= 0:
        return None
    return float(np.log(z1) * np.log(z2) / period**2), kd


def integral_guess(t: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """``(Kp, Kd)`` [1/s², 1/s] from the twice-integrated law (see the module documentation);
    either may come out ``<= 0`` when the trajectory does not determine it.

    Args:
        t: Times [s] from 0, shape ``(T,)``.
        y: Trajectory, shape ``(T, m)``.
    """
    steps = np.diff(t)[:, None]
    first = np.vstack([np.zeros(y.shape[1]), np.cumsum(0.5 * steps * (y[1:] + y[:-1]), axis=0)])
    second = np.vstack(
        [np.zeros(y.shape[1]), np.cumsum(0.5 * steps * (first[1:] + first[:-1]), axis=0)]
    )
    polynomial = np.column_stack([np.ones_like(t), t, t * t])
    q, _ = np.linalg.qr(polynomial)

    def project(x: np.ndarray) -> np.ndarray:
        return (x - q @ (q.T @ x)).ravel(order="F")

    design = -np.column_stack([project(second), project(first)])
    gains, *_ = np.linalg.lstsq(design, project(y), rcond=None)
    return float(gains[0]), float(gains[1])


def _linear_solve(t: np.ndarray, y: np.ndarray, stiffness: float, damping: float) -> np.ndarray:
    """Least-squares coefficients of ``(φ1, φ2, 1)`` for every component, shape ``(3, m)``:
    rows ``y0 - x3``, ``v0`` and ``x3``."""
    basis = np.column_stack([*pd_basis(t, stiffness, damping), np.ones_like(t)])
    coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
    return np.asarray(coef)


@dataclass(frozen=True)
class PDParams(FitParams):
    """A PD response ``ë = -Kp e - Kd ė``, ``e = y - x3``, and the controller gains it implies.

    Attributes:
        stiffness: ``Kp`` [1/s²] of the continuous law.
        damping: ``Kd`` [1/s] of the continuous law.
        damping_ratio: ``ζ = Kd / (2√Kp)`` (1: critically damped, < 1 oscillates).
        natural_frequency: ``ω = √Kp`` [rad/s].
        poles: The roots of ``s² + Kd s + Kp`` [1/s] (complex conjugates when ``ζ < 1``).
        initial: ``y(0)``, shape ``(m,)`` (the trajectory's units).
        initial_velocity: ``ẏ(0)`` [units/s], shape ``(m,)``.
        final: ``x3``, shape ``(m,)``: the target the task converges to.
        controller_stiffness: ``Kp`` [1/s²] of the discrete controller of period ``dt`` and
            integration ``scheme`` with the same sampled response (:func:`discrete_gains`).
        controller_damping: Its ``Kd`` [1/s].
        dt: The controller's period [s] (by default the median sample spacing).
        scheme: The controller's integration scheme (:data:`SCHEMES`).
        critically_damped: Whether ``ζ = 1`` was imposed (one gain fitted instead of two).
        first_guess: ``(Kp, Kd)`` the search started from [1/s², 1/s].
    """

    stiffness: float
    damping: float
    damping_ratio: float
    natural_frequency: float
    poles: tuple[complex, complex]
    initial: np.ndarray
    initial_velocity: np.ndarray
    final: np.ndarray
    controller_stiffness: float
    controller_damping: float
    dt: float
    scheme: str
    critically_damped: bool
    first_guess: tuple[float, float]


def _poles(stiffness: float, damping: float) -> tuple[complex, complex]:
    """Roots of ``s² + Kd s + Kp`` [1/s], the slower (or the one of positive imaginary part)
    first."""
    sigma = 0.5 * damping
    root = np.sqrt(complex(sigma * sigma - stiffness))
    return complex(-sigma + root), complex(-sigma - root)


class PDModel(TemporalModel):
    """``y(t) = x3 + φ1(t)(y0 - x3) + φ2(t) v0`` under ``ë = -Kp e - Kd ė``, one pair of gains for
    every component, fitted by variable projection (see the module documentation).

    Args:
        critically_damped: Impose ``Kd = 2√Kp`` (``ζ = 1``) and fit ``Kp`` alone.
        scheme: The controller's integration scheme (:data:`SCHEMES`), for the reported
            controller gains only.

    The fit's ``params`` are :class:`PDParams`; ``extra`` holds ``velocity`` and
    ``acceleration`` of the fitted response at the samples (``(T, m)``).
    """

    name = "pd"

    def __init__(self, critically_damped: bool = False, scheme: str = "semi_implicit") -> None:
        _scheme(scheme)
        self.critically_damped = critically_damped
        self.scheme = scheme

    def fit(self, t: np.ndarray, y: np.ndarray, period: float | None = None) -> Fit:
        t, y = check_trajectory(t, y, MIN_SAMPLES)
        spacing = float(np.median(np.diff(t)))
        dt = spacing if period is None else float(period)
        (stiffness, damping), guess, evaluations = self._search(t, y, spacing)
        coef = _linear_solve(t, y, stiffness, damping)
        final = coef[2]
        kinematics = pd_response(t, stiffness, damping, coef[0] + final, coef[1], final)
        fitted = kinematics[:, 0, :]
        rms, score = fit_quality(y, fitted)
        controller = discrete_gains(stiffness, damping, dt, self.scheme)
        params = PDParams(
            stiffness=stiffness,
            damping=damping,
            damping_ratio=damping / (2.0 * np.sqrt(stiffness)),
            natural_frequency=float(np.sqrt(stiffness)),
            poles=_poles(stiffness, damping),
            initial=coef[0] + final,
            initial_velocity=coef[1].copy(),
            final=final.copy(),
            controller_stiffness=controller[0],
            controller_damping=controller[1],
            dt=dt,
            scheme=self.scheme,
            critically_damped=self.critically_damped,
            first_guess=guess,
        )
        extra = {"velocity": kinematics[:, 1, :], "acceleration": kinematics[:, 2, :]}
        return Fit(self.name, params, fitted, rms, score, evaluations, extra)

    def _gains(self, theta: np.ndarray) -> tuple[float, float]:
        """``(Kp, Kd)`` of the searched ``(log ω, log ζ)`` (``(log ω,)`` when critically
        damped)."""
        omega = float(np.exp(theta[0]))
        ratio = 1.0 if self.critically_damped else float(np.exp(theta[1]))
        return omega * omega, 2.0 * ratio * omega

    def _bounds(self, t: np.ndarray, spacing: float) -> np.ndarray:
        """Lower and upper bounds (rows) of ``(log ω, log ζ)``: ``ω`` from ``0.1`` over the record
        to ``2`` per sample spacing [rad/s], ``ζ`` in :data:`DAMPING_RATIOS`."""
        bounds = np.array(
            [
                [np.log(0.1 / float(t[-1])), np.log(DAMPING_RATIOS[0])],
                [np.log(2.0 / spacing), np.log(DAMPING_RATIOS[1])],
            ]
        )
        return bounds[:, :1] if self.critically_damped else bounds

    def _guess(self, t: np.ndarray, y: np.ndarray) -> np.ndarray | None:
        """The integral guess as ``(log ω, log ζ)``, None unless both gains are positive."""
        kp, kd = integral_guess(t, y)
        if not (kp > 0 and kd > 0):
            return None
        theta = np.array([0.5 * np.log(kp), np.log(kd / (2.0 * np.sqrt(kp)))])
        return theta[:1] if self.critically_damped else theta

    def _grid(self, bounds: np.ndarray) -> list[np.ndarray]:
        """The coarse grid of ``(log ω, log ζ)`` starts (:data:`GRID_RATIOS`)."""
        frequencies = np.linspace(bounds[0, 0] + 1.0, bounds[1, 0] - 2.0, GRID_FREQUENCIES)
        if self.critically_damped:
            return [np.array([w]) for w in frequencies]
        return [np.array([w, np.log(r)]) for w in frequencies for r in GRID_RATIOS]

    def _search(
        self, t: np.ndarray, y: np.ndarray, spacing: float
    ) -> tuple[tuple[float, float], tuple[float, float], int]:
        """Best ``(Kp, Kd)``, the start's ``(Kp, Kd)`` and the number of residual evaluations.

        The search starts from the integral guess; when it ends above the noise level
        (:data:`~taskrec.models.minimum_jerk.NOISE_MARGIN` times the estimated noise), also from
        the best point of the grid, keeping the better end.
        """
        bounds = self._bounds(t, spacing)
        margin = 1e-9 * (bounds[1] - bounds[0])
        evaluations = 0

        def residual(theta: np.ndarray) -> np.ndarray:
            nonlocal evaluations
            evaluations += 1
            kp, kd = self._gains(theta)
            basis = np.column_stack([*pd_basis(t, kp, kd), np.ones_like(t)])
            coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
            return (y - basis @ coef).ravel()

        def refine(theta0: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
            theta0 = np.clip(theta0, bounds[0] + margin, bounds[1] - margin)
            result = least_squares(
                residual,
                theta0,
                bounds=(bounds[0], bounds[1]),
                x_scale="jac",
                ftol=max(TOLERANCE, FTOL_PER_VALUE / y.size),
                xtol=TOLERANCE,
                max_nfev=MAX_EVALUATIONS,
            )
            return float(np.sqrt(2.0 * result.cost / y.size)), result.x, theta0

        noise = float(np.sqrt(np.mean(estimate_noise(y) ** 2)))
        level = max(NOISE_MARGIN * noise, 1e-9 * float(np.max(np.std(y, axis=0))))
        guess = self._guess(t, y)
        best = refine(guess) if guess is not None else None
        if best is None or best[0] > level:
            grid = self._grid(bounds)
            costs = [float(np.sum(residual(g) ** 2)) for g in grid]
            other = refine(grid[int(np.argmin(costs))])
            best = other if best is None or other[0] < best[0] else best
        return self._gains(best[1]), self._gains(best[2]), evaluations
