"""Our own stack of tasks run with other settings than recognition assumes.

A :class:`ControllerVariant` is the SoT controller of :mod:`taskrec.control` with another damping
of its pseudo-inverse (``damping``, ``damping_threshold`` of
:class:`taskrec.control.controller.SolverSettings`), run at a control period and logged at a
(coarser) period that is a whole multiple of it: control at 1 ms logged at 5 ms keeps every 5th
sample. :func:`simulate_variant` re-simulates a drawn :class:`RandomScenario`'s stack (same
entries, same targets, same initial posture) under the variant. Nothing of the variant is told
to recognition: a benchmark on these motions can fail where recognition leans on the defaults.

Gains. Each task is given a gain ``λ`` [1/s], applied at every control step ``dt_c``: alone in
the stack its error is multiplied by ``(1 - λ dt_c)`` per control step, hence by
``(1 - λ dt_c)^m`` per logged sample, ``m = dt_log / dt_c``. Recognition reports the *discrete*
gain at the motion's sampling period, ``ĝ`` with ``e_{k+1} = (1 - ĝ dt_log) e_k``; the gain it
should find is therefore :func:`logged_gain`, ``(1 - (1 - λ dt_c)^m) / dt_log``, which is ``λ``
itself when the motion is logged at its control period (the default scenarios). The continuous
rate ``-ln(1 - λ dt_c) / dt_c`` [1/s] is the same for both and is given by
:func:`continuous_rate`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from taskrec.control.controller import SolverSettings
from taskrec.control.simulate import simulate
from taskrec.errors import TaskrecError
from taskrec.experiments.scenarios import RandomScenario
from taskrec.motion import Motion
from taskrec.robot import Robot

#: Relative tolerance on ``log_period / control_period`` being a whole number.
_RATIO_TOLERANCE = 1e-9


@dataclass(frozen=True)
class ControllerVariant:
    """Settings of our SoT controller for generating a motion.

    Attributes:
        damping: ``μ0`` of the damped pseudo-inverse at a zero singular value (dimensionless,
            in the task's units per rad); 0 inverts exactly down to the rank tolerance.
        damping_threshold: Singular values of ``J_i P_{i-1}`` below this are damped
            [task units/rad].
        control_period: Period of the control loop [s] (None: the scenario's own, 5 ms).
        log_period: Period of the recorded motion [s], a whole multiple of the control period
            (None: the control period).
        velocity_limits: Also clamp joint velocities at the model's limits.
    """

    damping: float = SolverSettings().damping
    damping_threshold: float = SolverSettings().damping_threshold
    control_period: float | None = None
    log_period: float | None = None
    velocity_limits: bool = False

    def __post_init__(self) -> None:
        if not (math.isfinite(self.damping) and self.damping >= 0):
            raise TaskrecError(f"damping must be finite and >= 0, got {self.damping!r}")
        if not (math.isfinite(self.damping_threshold) and self.damping_threshold >= 0):
            raise TaskrecError(
                f"damping_threshold must be finite and >= 0, got {self.damping_threshold!r}"
            )
        for name in ("control_period", "log_period"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value > 0):
                raise TaskrecError(f"{name} must be a positive number of seconds, got {value!r}")

    @property
    def is_default(self) -> bool:
        """True when this is the scenarios' own controller (default settings, 5 ms, no
        subsampling): the drawn motion is then the variant's motion."""
        return self == ControllerVariant()

    def settings(self) -> SolverSettings:
        """The solver settings of the variant (the defaults for everything but the damping)."""
        return SolverSettings(
            damping=self.damping,
            damping_threshold=self.damping_threshold,
            velocity_limits=self.velocity_limits,
        )

    def periods(self, scenario_dt: float) -> tuple[float, float, int]:
        """``(control period [s], log period [s], samples per logged sample)`` for a scenario
        drawn at ``scenario_dt`` [s]."""
        control = scenario_dt if self.control_period is None else self.control_period
        log = control if self.log_period is None else self.log_period
        ratio = log / control
        every = round(ratio)
        if every < 1 or abs(ratio - every) > _RATIO_TOLERANCE * max(1.0, ratio):
            raise TaskrecError(
                f"log period {log:g} s is not a whole multiple of the control period {control:g} s"
            )
        return control, log, every

    def describe(self, scenario_dt: float) -> str:
        """One line: damping, threshold, control and log periods [ms]."""
        control, log, every = self.periods(scenario_dt)
        return (
            f"taskrec SoT, damping {self.damping:g} below σ {self.damping_threshold:g}, "
            f"control {control * 1e3:g} ms, logged every {every} ({log * 1e3:g} ms)"
            + (", velocity limits on" if self.velocity_limits else "")
        )


def logged_gain(gain: float, control_period: float, log_period: float) -> float:
    """The discrete gain [1/s] at ``log_period`` [s] of a task given ``gain`` [1/s] at
    ``control_period`` [s] (module doc): ``(1 - (1 - gain·dt_c)^m) / dt_log``,
    exactly ``gain`` when the periods are equal."""
    if log_period == control_period:
        return float(gain)
    every = log_period / control_period
    return float((1.0 - (1.0 - gain * control_period) ** every) / log_period)


def continuous_rate(gain: float, period: float) -> float:
    """The continuous decay rate [1/s] of a discrete gain ``gain`` [1/s] at ``period`` [s]."""
    return float(-math.log1p(-gain * period) / period)


def subsample(motion: Motion, every: int) -> Motion:
    """Every ``every``-th sample of ``motion`` (the first and, when it falls on the grid, the
    last), times kept as recorded."""
    if every < 1:
        raise TaskrecError(f"subsampling step must be >= 1, got {every}")
    keep = np.arange(0, len(motion.t), every)
    return Motion(motion.t[keep].copy(), motion.q[keep].copy(), motion.robot, motion.joint_names)


def simulate_variant(robot: Robot, scenario: RandomScenario, variant: ControllerVariant) -> Motion:
    """The motion of ``scenario``'s stack (contacts, then its entries, built at ``q0``) run
    under ``variant``: simulated at the control period for the scenario's duration with the
    variant's solver settings, then subsampled to the log period. Joint limits stay enforced,
    and a motion that reaches them is returned as it is (not rejected)."""
    control, _, every = variant.periods(scenario.dt)
    stack = scenario.build_stack(robot, dt=control)
    stack.settings = variant.settings()
    motion = simulate(robot, scenario.q0, stack, control, scenario.duration)
    return subsample(motion, every)
