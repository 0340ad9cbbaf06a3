"""The paper's minimum-jerk model of a human hand motion (eq. 10, 11 of Hak, Mansard & Stasse).

**The profile (eq. 10).** Measured from the onset ``t0``, the jerk is piecewise constant over four
stages, ``K1`` on ``[0, t1)``, ``K2`` on ``[t1, t1+t2)``, ``K3`` on ``[t1+t2, t1+t2+t3)`` and 0
after, and is integrated three times from rest at the start position. Within a stage starting at
``s`` in the state ``(x_s, v_s, a_s)`` with jerk ``K``:

.. math:: x(s + h) = x_s + v_s h + a_s h^2/2 + K h^3/6, \\quad
          v = v_s + a_s h + K h^2/2, \\quad a = a_s + K h.

Stage by stage: ``a1 = K1 t1``, ``v1 = K1 t1²/2``, ``x1 = K1 t1³/6``;
``a2 = a1 + K2 t2``, ``v2 = v1 + a1 t2 + K2 t2²/2``, ``x2 = x1 + v1 t2 + a1 t2²/2 + K2 t2³/6``.

**Continuity at the end (solved for K3 and t3).** A point-to-point movement ends at rest:
``a(T) = a2 + K3 t3 = 0`` and ``v(T) = v2 + a2 t3 + K3 t3²/2 = 0`` with ``T = t1 + t2 + t3``.
The first gives ``K3 t3 = -a2``; substituted in the second, ``v2 + a2 t3 / 2 = 0``, so

.. math:: t_3 = -2 v_2 / a_2, \\qquad K_3 = -a_2 / t_3 = a_2^2 / (2 v_2),

and the end position is ``x3 = x2 + v2 t3 + a2 t3²/3 = x2 + v2 t3 / 3``. A positive ``t3``
exists iff ``a2`` and ``v2`` have opposite signs: for ``K1 > 0``, ``a2 < 0`` and ``v2 > 0``, i.e.

.. math:: -K_1 t_1 (t_1 + 2 t_2) / t_2^2 < K_2 < -K_1 t_1 / t_2

(the mirror image for ``K1 < 0``); any other ``(t1, t2, K1, K2)`` is refused. On the valid set
the velocity keeps the sign of ``K1`` throughout, so each coordinate moves monotonically.

**The same set, by three durations.** Write ``ρ = -a2 / a1 > 0`` (peak deceleration over peak
acceleration). Then ``K2 = -(1 + ρ) K1 t1 / t2``, ``v2 = a1 (t1 + t2 (1 - ρ)) / 2`` and
``t3 = (t1 + t2 (1 - ρ)) / ρ``, that is ``ρ = (t1 + t2) / (t2 + t3)``, ``K3 = ρ K1 t1 / t3``:
every triple of positive durations gives exactly one valid profile per ``K1``, and every valid
profile arises this way. The fit therefore searches positive ``(t1, t2, t3)`` (by their logs)
and never meets an invalid parameter set. Since the profile is linear in ``K1`` for given
durations, the start position and ``K1`` are solved linearly (variable projection). The peak
velocity is reached in stage 2, where the acceleration crosses 0, at ``t1 + t2 / (1 + ρ)``; it
is ``v1 + a1 t2 / (2 (1 + ρ))``.

**The fit (eq. 11).** The paper minimizes ``‖p* - p_x‖² + K1² + K2²`` over
``x = (dt1, dt2, K1, K2)``, "to limit K1 and K2 so that the trajectory obtained by integrating
the jerk is reasonable". As written the two terms have different units (m² against (m/s³)²) and
the jerk term would dominate: a 0.3 m reach in 0.9 s has jerks of 10–30 m/s³, a millimetre of
misfit is 1e-6 m². We keep the paper's penalty on ``K1`` and ``K2`` but make it commensurate:
a jerk ``K`` sustained over a reach of duration ``D`` moves it by about ``K D³ / 60`` (60 is the
Flash–Hogan peak jerk in units of amplitude / D³), and that length is weighed against the *mean*
squared residual,

.. math:: \\frac1T \\sum_k (p^*_k - p_x(t_k))^2
          + λ^2 \\Big(\\big(\\tfrac{K_1 D^3}{60}\\big)^2 + \\big(\\tfrac{K_2 D^3}{60}\\big)^2\\Big),

with ``D`` the first guess of the duration and ``λ = regularization`` (default ``1e-4``): jerks
as large as a reach of amplitude ``A`` needs cost as much as a misfit of ``λ A`` rms (30 µm for
0.3 m), negligible, while a hundred times larger jerks cost as much as 3 mm rms. What the
penalty prevents is a first stage that shrinks to nothing while its jerk grows without bound (a
step of acceleration), which the positions alone barely penalize: fitted to an exponential decay
(largest velocity at the first sample), ``λ = 0`` gives ``t1 = 1.7 ms`` and ``K1 = 2e5 m/s³``,
``λ = 1e-4`` gives 37 ms and 290 m/s³, ``λ = 1e-3`` 78 ms and 59 m/s³. The price is a bias of
the stage durations, since the penalty trades a smaller ``K1`` for a longer first stage rather
than a shorter reach: on a noise-free 0.3 m reach ``λ = 1e-4`` moves ``t0`` by 0.06 ms, ``t1``
by 0.14 ms, ``K1`` by 0.1 % and the end by 0.6 µm; ``λ = 1e-3`` by 5 ms, 10 ms, 7 % and 50 µm.
``K3`` is not penalized (as in the paper), so a large ``λ`` lets the third stage collapse into
an abrupt stop instead. The onset ``t0`` (not before the first sample: a reach starts at rest)
and the start position are unpenalized parameters.

**Per axis or along the movement direction.** ``mode="axis"`` fits each coordinate with its own
``(t0, t1, t2, t3, K1)`` and start, as the paper does. ``mode="direction"`` projects the
trajectory onto the unit vector ``u`` from the start plateau to the end plateau, fits the 1-D
profile ``s(t)`` and maps it back to ``c + u s(t)``, where ``c`` is the least-squares constant of
the part of the trajectory off ``u``: a straight-line reach with one timing.

The optimizer (:func:`scipy.optimize.least_squares`, trust region) starts from the Flash–Hogan
first guess of onset and duration (:func:`taskrec.models.minimum_jerk.estimate_reach`) split into
stages by the first of :data:`START_SHAPES`. When the misfit stays above the noise level (see
:data:`taskrec.models.minimum_jerk.NOISE_MARGIN`) the other shapes are tried too and the best fit
is kept. (On synthetic reaches, Flash–Hogan reaches and exponential decays the first start was
always within 1e-3 of the best.)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import least_squares

from taskrec.errors import TaskrecError
from taskrec.models.base import Fit, ReachGuess, ReachParams, TemporalModel, fit_quality
from taskrec.models.minimum_jerk import NOISE_MARGIN, ReachEstimate, check_reach, estimate_reach
from taskrec.velocity import estimate_noise

MODES = ("axis", "direction")
#: Default weight ``λ`` of the jerk penalty (see the module documentation).
REGULARIZATION = 1e-4
#: Peak jerk of the Flash–Hogan reach in units of ``|xf - x0| / D³`` (third derivative of the
#: profile at 0): a reach of duration ``D`` with jerks about ``K`` moves by about ``K D³ / 60``.
JERK_TO_AMPLITUDE = 60.0
#: Stage durations ``(t1, t2, t3)`` as shares of the guessed duration, one fit from each.
#: The first approximates the Flash–Hogan acceleration (peak at 21 % of the movement) by a
#: symmetric triangle wave; the others let the deceleration or the acceleration last longer.
START_SHAPES = ((0.2, 0.6, 0.2), (0.15, 0.45, 0.4), (0.35, 0.45, 0.2))
#: Shortest stage the fit considers, as a share of the guessed duration.
MIN_STAGE_SHARE = 1e-3


@dataclass(frozen=True)
class JerkStages:
    """A four-stage jerk profile closed at rest (eq. 10), times from the onset.

    Attributes:
        t1, t2, t3: Stage durations [s], positive.
        k1, k2, k3: Jerks ``K1, K2, K3`` of the three stages [units/s³].
    """

    t1: float
    t2: float
    t3: float
    k1: float
    k2: float
    k3: float

    @classmethod
    def close(cls, t1: float, t2: float, k1: float, k2: float) -> JerkStages:
        """The profile ending at rest after ``(t1, t2, K1, K2)``: ``t3 = -2 v2/a2``,
        ``K3 = -a2/t3``. Raises :class:`TaskrecError` when no positive ``t3`` exists."""
        if not (t1 > 0 and t2 > 0 and np.isfinite(t1) and np.isfinite(t2)):
            raise TaskrecError(f"jerk stages need positive durations, got t1={t1}, t2={t2}")
        a1, v1 = k1 * t1, k1 * t1**2 / 2
        a2, v2 = a1 + k2 * t2, v1 + a1 * t2 + k2 * t2**2 / 2
        if not (a2 * v2 < 0 and np.isfinite(a2 * v2)):
            raise TaskrecError(
                f"no positive t3 brings (t1={t1:g}, t2={t2:g}, K1={k1:g}, K2={k2:g}) to rest: "
                "K2 must lie strictly between -K1 t1 (t1 + 2 t2) / t2² and -K1 t1 / t2"
            )
        t3 = -2.0 * v2 / a2
        return cls(t1, t2, t3, k1, k2, -a2 / t3)

    @classmethod
    def from_durations(cls, t1: float, t2: float, t3: float, k1: float) -> JerkStages:
        """The profile with stage durations ``(t1, t2, t3)`` (all positive) and first jerk ``K1``:
        ``ρ = (t1+t2)/(t2+t3)``, ``K2 = -(1+ρ) K1 t1/t2``, ``K3 = ρ K1 t1/t3``."""
        if not (t1 > 0 and t2 > 0 and t3 > 0):
            raise TaskrecError(
                f"jerk stages need positive durations, got t1={t1}, t2={t2}, t3={t3}"
            )
        rho = (t1 + t2) / (t2 + t3)
        return cls(t1, t2, t3, k1, -(1.0 + rho) * k1 * t1 / t2, rho * k1 * t1 / t3)

    @property
    def duration(self) -> float:
        """``t1 + t2 + t3`` [s]."""
        return self.t1 + self.t2 + self.t3

    @property
    def deceleration_ratio(self) -> float:
        """``ρ = -a2 / a1``: peak deceleration over peak acceleration."""
        return (self.t1 + self.t2) / (self.t2 + self.t3)

    def stage_states(self) -> tuple[np.ndarray, np.ndarray]:
        """Start times ``(5,)`` and states ``(5, 4)`` = (position, velocity, acceleration, jerk)
        of: rest before the onset, the three stages, rest after the end."""
        t1, t2, t3, k1, k2, k3 = self.t1, self.t2, self.t3, self.k1, self.k2, self.k3
        a1, v1, x1 = k1 * t1, k1 * t1**2 / 2, k1 * t1**3 / 6
        a2 = a1 + k2 * t2
        v2 = v1 + a1 * t2 + k2 * t2**2 / 2
        x2 = x1 + v1 * t2 + a1 * t2**2 / 2 + k2 * t2**3 / 6
        x3 = x2 + v2 * t3 + a2 * t3**2 / 2 + k3 * t3**3 / 6
        starts = np.array([0.0, 0.0, t1, t1 + t2, t1 + t2 + t3])
        states = np.array(
            [[0, 0, 0, 0], [0, 0, 0, k1], [x1, v1, a1, k2], [x2, v2, a2, k3], [x3, 0, 0, 0]],
            dtype=float,
        )
        return starts, states

    @property
    def displacement(self) -> float:
        """Position reached at rest, from the start [units] (``x2 + v2 t3 / 3``)."""
        return float(self.stage_states()[1][4, 0])

    @property
    def peak_velocity_time(self) -> float:
        """Time of the peak velocity from the onset [s]: ``t1 + t2 / (1 + ρ)``."""
        return self.t1 + self.t2 / (1.0 + self.deceleration_ratio)

    @property
    def peak_velocity(self) -> float:
        """Signed peak velocity [units/s]: ``v1 + a1 t2 / (2 (1 + ρ))``."""
        a1 = self.k1 * self.t1
        return a1 * self.t1 / 2 + a1 * self.t2 / (2.0 * (1.0 + self.deceleration_ratio))

    def _stage_at(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """State at the start of the stage each ``tau`` falls in (``(T, 4)``) and the time since
        that start (``(T,)``); before the onset, the rest state and 0."""
        starts, states = self.stage_states()
        stage = np.searchsorted(starts[1:], tau, side="right")  # 0: before onset ... 4: at rest
        return states[stage], np.maximum(tau - starts[stage], 0.0)

    def kinematics(self, tau: np.ndarray) -> np.ndarray:
        """Position, velocity, acceleration and jerk at times ``tau`` [s] from the onset.

        Args:
            tau: Times from the onset, shape ``(T,)`` (negative: before the onset, at rest).

        Returns:
            Shape ``(T, 4)``; the position is relative to the start.
        """
        state, h = self._stage_at(np.asarray(tau, dtype=float))
        x, v, a, k = state.T
        return np.column_stack(
            [x + h * (v + h * (a / 2 + h * k / 6)), v + h * (a + h * k / 2), a + h * k, k]
        )

    def position(self, tau: np.ndarray) -> np.ndarray:
        """Position relative to the start at times ``tau`` [s] from the onset, shape ``(T,)``
        (the first column of :meth:`kinematics`, computed alone)."""
        state, h = self._stage_at(np.asarray(tau, dtype=float))
        x, v, a, k = state.T
        return x + h * (v + h * (a / 2 + h * k / 6))


@dataclass(frozen=True)
class ProfileFit:
    """One coordinate's fit of eq. (11).

    Attributes:
        onset: ``t0`` [s] from the first sample.
        stages: The fitted profile.
        start: Start position (units of the coordinate).
        cost: The minimized objective (mean squared residual plus the penalty).
        evaluations: Residual evaluations over all starts.
    """

    onset: float
    stages: JerkStages
    start: float
    cost: float
    evaluations: int

    def kinematics(self, t: np.ndarray) -> np.ndarray:
        """Position (absolute), velocity, acceleration, jerk at times ``t``, shape ``(T, 4)``."""
        out = self.stages.kinematics(t - self.onset)
        out[:, 0] += self.start
        return out


def _solve_start_and_jerk(
    unit_position: np.ndarray, x: np.ndarray, penalty: float
) -> tuple[float, float]:
    """``(start, K1)`` minimizing ``Σ (x - start - K1 g)² + penalty K1²`` (``g``: the position
    for ``K1 = 1``), by centering: ``K1 = Σ(g-ḡ)(x-x̄) / (Σ(g-ḡ)² + penalty)``."""
    g_mean, x_mean = float(unit_position.mean()), float(x.mean())
    g = unit_position - g_mean
    denominator = float(g @ g) + penalty
    k1 = float(g @ (x - x_mean)) / denominator if denominator > 0 else 0.0
    return x_mean - k1 * g_mean, k1


def fit_profile(
    t: np.ndarray,
    x: np.ndarray,
    guess: ReachEstimate,
    regularization: float,
    shapes: tuple[tuple[float, float, float], ...] = START_SHAPES,
) -> ProfileFit:
    """Fit eq. (11) to one coordinate ``x`` (shape ``(T,)``) at times ``t`` [s] from 0.

    Searches ``θ = (t0, log t1, log t2, log t3)`` by bounded trust-region least squares from each
    of ``shapes``; for each ``θ`` the start and ``K1`` are solved linearly with the penalty (see
    the module documentation).
    """
    n = len(t)
    scale = guess.duration
    jerk_weight = regularization * scale**3 / JERK_TO_AMPLITUDE  # λ D³ / 60
    span = float(t[-1] - t[0])
    lower = np.array([t[0], *[np.log(MIN_STAGE_SHARE * scale)] * 3])
    upper = np.array([t[-1], *[np.log(4.0 * span + scale)] * 3])
    evaluations = 0

    def solve(theta: np.ndarray) -> tuple[JerkStages, float, float, np.ndarray]:
        """Unit profile (``K1 = 1``), start, ``K1`` and the misfit ``x - start - K1 g``."""
        t1, t2, t3 = np.exp(theta[1:])
        unit = JerkStages.from_durations(float(t1), float(t2), float(t3), 1.0)
        g = unit.position(t - theta[0])
        penalty = n * jerk_weight**2 * (1.0 + unit.k2**2)
        start, k1 = _solve_start_and_jerk(g, x, penalty)
        return unit, start, k1, x - start - k1 * g

    def residual(theta: np.ndarray) -> np.ndarray:
        nonlocal evaluations
        evaluations += 1
        unit, _, k1, misfit = solve(theta)
        penalty = jerk_weight * k1 * np.array([1.0, unit.k2])
        return np.concatenate([misfit / np.sqrt(n), penalty])

    best: tuple[float, np.ndarray] | None = None
    margin = 1e-9 * (upper - lower)
    noise = float(estimate_noise(x[:, None])[0])
    for shares in shapes:
        theta0 = np.array([guess.onset, *np.log(np.asarray(shares) * scale)])
        theta0 = np.clip(theta0, lower + margin, upper - margin)
        result = least_squares(residual, theta0, bounds=(lower, upper), x_scale="jac")
        cost = 2.0 * float(result.cost)
        if best is None or cost < best[0]:
            best = (cost, result.x)
        if np.sqrt(np.sum(result.fun[:n] ** 2)) <= NOISE_MARGIN * noise:
            break  # the misfit is at the noise level: no other start can do much better
    assert best is not None
    cost, theta = best
    unit, start, k1, _ = solve(theta)
    stages = JerkStages.from_durations(unit.t1, unit.t2, unit.t3, k1)
    return ProfileFit(float(theta[0]), stages, start, cost, evaluations)


@dataclass(frozen=True)
class JerkStagesParams(ReachParams):
    """A four-stage jerk reach (eq. 10): :class:`~taskrec.models.base.ReachParams` and the
    stages. Scalars along the direction in ``"direction"`` mode, arrays of shape ``(m,)`` (one
    profile per coordinate) in ``"axis"`` mode.

    Attributes:
        t1: Duration of the first stage [s] (jerk ``K1``); ``t2``, ``t3`` likewise.
        K1: Jerk of the first stage [units/s³]; ``K2``, ``K3`` likewise.
        direction: Unit vector of the movement (``"direction"`` mode), None in ``"axis"`` mode.
        mode: ``"axis"`` or ``"direction"``.
        regularization: The jerk penalty's weight ``λ`` the fit used.
    """

    t1: float | np.ndarray
    t2: float | np.ndarray
    t3: float | np.ndarray
    K1: float | np.ndarray
    K2: float | np.ndarray
    K3: float | np.ndarray
    direction: np.ndarray | None
    mode: str
    regularization: float


class JerkStagesModel(TemporalModel):
    """The paper's four-stage minimum-jerk reach (eq. 10), fitted by eq. (11).

    Args:
        mode: ``"axis"`` (each coordinate its own profile) or ``"direction"`` (one profile along
            the straight line from start to end).
        regularization: Weight ``λ ≥ 0`` of the jerk penalty (see the module documentation).

    The fit's ``params`` (arrays of shape ``(m,)`` per coordinate in ``"axis"`` mode, scalars
    along the direction in ``"direction"`` mode): ``t0`` (onset [s] from the first sample),
    ``t1``, ``t2``, ``t3`` [s], ``K1``, ``K2``, ``K3`` [units/s³], ``duration`` (``t1+t2+t3``),
    ``peak_velocity`` (signed [units/s]) and ``peak_velocity_time`` [s]; always ``start`` and
    ``end`` (shape ``(m,)``), ``peak_speed`` (largest ``‖v‖`` at the samples), ``mode``,
    ``regularization``, ``first_guess`` (:class:`~taskrec.models.base.ReachGuess`) and, in
    ``"direction"`` mode, ``direction`` (unit vector): a :class:`JerkStagesParams`. ``extra``
    holds ``jerk``, ``acceleration`` and ``velocity`` at the samples (``(T, m)``) and ``stages``
    (the :class:`JerkStages` per fitted profile), enough to draw the jerk profile and the
    trajectory (the paper's Fig. 8).
    """

    name = "jerk_stages"

    def __init__(self, mode: str = "axis", regularization: float = REGULARIZATION) -> None:
        if mode not in MODES:
            raise TaskrecError(f"unknown jerk-stages mode '{mode}' (known: {', '.join(MODES)})")
        if not (regularization >= 0 and np.isfinite(regularization)):
            raise TaskrecError(f"regularization must be finite and >= 0, got {regularization}")
        self.mode = mode
        self.regularization = regularization

    def fit(self, t: np.ndarray, y: np.ndarray, period: float | None = None) -> Fit:
        t, y = check_reach(t, y)
        guess = estimate_reach(t, y)
        if self.mode == "direction":
            profiles, kinematics, extra_params = self._fit_direction(t, y, guess)
        else:
            profiles = [
                fit_profile(t, y[:, d], guess, self.regularization) for d in range(y.shape[1])
            ]
            kinematics = np.stack([p.kinematics(t) for p in profiles], axis=2)  # (T, 4, m)
        fitted = kinematics[:, 0, :]
        rms, score = fit_quality(y, fitted)
        if self.mode == "axis":
            start = np.array([p.start for p in profiles])
            extra_params = {
                "start": start,
                "end": start + np.array([p.stages.displacement for p in profiles]),
            }
        stages = self._stage_params(profiles, squeeze=self.mode == "direction")
        params = JerkStagesParams(
            **stages,
            start=extra_params["start"],
            end=extra_params["end"],
            direction=extra_params.get("direction"),
            peak_speed=float(np.max(np.linalg.norm(kinematics[:, 1, :], axis=1))),
            mode=self.mode,
            regularization=self.regularization,
            first_guess=ReachGuess(guess.onset, guess.duration),
        )
        extra = {
            "velocity": kinematics[:, 1, :],
            "acceleration": kinematics[:, 2, :],
            "jerk": kinematics[:, 3, :],
            "stages": [p.stages for p in profiles],
        }
        evaluations = sum(p.evaluations for p in profiles)
        return Fit(self.name, params, fitted, rms, score, evaluations, extra)

    def _fit_direction(
        self, t: np.ndarray, y: np.ndarray, guess: ReachEstimate
    ) -> tuple[list[ProfileFit], np.ndarray, dict[str, np.ndarray]]:
        """Fit the progress along ``u`` and map back to ``c + u s(t)``; kinematics ``(T, 4, m)``."""
        u = guess.direction
        progress = (y - guess.start) @ u
        along = estimate_reach(t, progress[:, None])
        profile = fit_profile(t, progress, along, self.regularization)
        off_line = y - np.outer(y @ u, u)
        offset = off_line.mean(axis=0)  # least-squares constant of the part off the line
        base = guess.start @ u
        kinematics = profile.kinematics(t)[:, :, None] * u[None, None, :]
        kinematics[:, 0, :] += offset + base * u
        start = offset + (base + profile.start) * u
        end = start + profile.stages.displacement * u
        return [profile], kinematics, {"start": start, "end": end, "direction": u}

    @staticmethod
    def _stage_params(profiles: list[ProfileFit], squeeze: bool) -> dict[str, Any]:
        """``t0, t1, t2, t3, K1, K2, K3, duration, peak_velocity, peak_velocity_time``."""
        values = {
            "t0": [p.onset for p in profiles],
            "t1": [p.stages.t1 for p in profiles],
            "t2": [p.stages.t2 for p in profiles],
            "t3": [p.stages.t3 for p in profiles],
            "K1": [p.stages.k1 for p in profiles],
            "K2": [p.stages.k2 for p in profiles],
            "K3": [p.stages.k3 for p in profiles],
            "duration": [p.stages.duration for p in profiles],
            "peak_velocity": [p.stages.peak_velocity for p in profiles],
            "peak_velocity_time": [p.onset + p.stages.peak_velocity_time for p in profiles],
        }
        if squeeze:
            return {key: float(v[0]) for key, v in values.items()}
        return {key: np.array(v) for key, v in values.items()}
