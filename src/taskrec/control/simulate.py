"""Kinematic simulation: run a stack of tasks forward in time and record the motion."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from taskrec.arguments import (
    require,
    require_array,
    require_callable,
    require_items,
    require_number,
    require_optional,
)
from taskrec.control.controller import StackOfTasks
from taskrec.control.schedule import Event, Timeline
from taskrec.errors import TaskrecError
from taskrec.motion import Motion
from taskrec.robot import Robot, position_limits

#: Longest simulation accepted (10 hours at 200 Hz), to refuse absurd durations up front.
MAX_STEPS = 7_200_000


@dataclass(frozen=True)
class EncoderNoise:
    """Measurement noise added to recorded configurations (not to the control loop).

    White Gaussian by default. Real encoders and estimated bases add two departures from it:
    noise correlated from sample to sample (a filtered estimate, a slowly drifting offset), and
    the encoder's resolution.

    Attributes:
        joints: Standard deviation on every actuated joint [rad, or m for prismatic joints].
        free_flyer: Standard deviation on the free-flyer root: per translation axis [m] and per
            rotation axis [rad] (applied in the root's local frame through ``pin.integrate``).
        seed: Seed of the random generator, for reproducible noise.
        correlation: Coefficient ``ρ`` in ``[0, 1)`` of a first-order autoregressive noise,
            ``n_k = ρ n_(k-1) + sqrt(1 - ρ²) w_k`` with ``w`` white: the standard deviations above
            are kept, and the noise is correlated over about ``1 / (1 - ρ)`` samples (0: white).
        quantization: Resolution of the one-dof joints' encoders [rad or m]: each such
            recorded value is rounded to a multiple of it, after the noise (0: none).
    """

    joints: float = 0.0
    free_flyer: float = 0.0
    seed: int | None = 0
    correlation: float = 0.0
    quantization: float = 0.0

    def __post_init__(self) -> None:
        for name in ("joints", "free_flyer", "correlation", "quantization"):
            require_number(getattr(self, name), f"noise '{name}'")
        if self.seed is not None and (
            isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0
        ):
            raise TaskrecError(f"noise 'seed' must be a non-negative integer, got {self.seed!r}")
        for name in ("joints", "free_flyer", "quantization"):
            value = getattr(self, name)
            if not np.isfinite(value) or value < 0:
                raise TaskrecError(f"noise '{name}' must be finite and >= 0, got {value!r}")
        if not (np.isfinite(self.correlation) and 0.0 <= self.correlation < 1.0):
            raise TaskrecError(f"noise 'correlation' must be in [0, 1), got {self.correlation!r}")


def simulate(
    robot: Robot,
    q0: np.ndarray,
    stack: StackOfTasks,
    dt: float,
    duration: float,
    noise: EncoderNoise | None = None,
    events: Sequence[Event] = (),
    transition: float = 0.0,
    progress: Callable[[int, int], None] | None = None,
) -> Motion:
    """Integrate ``q̇ = stack.velocity(q)`` on the configuration manifold from ``q0``.

    Each control step computes ``q̇`` at ``q_k`` and sets ``q_{k+1} = integrate(q_k, q̇ dt)``
    (``pin.integrate``: exact on the free flyer's SE(3)), so a task alone in the stack sees its
    error multiplied by ``(1 - λ dt)`` per step, up to the curvature of its kinematics.

    Args:
        robot: The robot.
        q0: Initial configuration, shape ``(nq,)``.
        stack: The stack of tasks (its targets are absolute).
        dt: Control period [s], > 0.
        duration: Length of the motion [s]; the motion has ``round(duration/dt) + 1`` samples.
        noise: Encoder noise added to the recorded samples (the control loop stays noise-free).
        events: Changes of the stack in time order (:mod:`taskrec.schedule`); ``stack`` itself is
            left as it was.
        transition: Time constant [s] of the continuous switch at each event (0: abrupt).
        progress: Called as ``progress(steps_done, steps)`` about every 1 % of the steps and
            at the end (for a progress bar).

    Returns:
        The motion, with ``t = k·dt``.
    """
    _check_types(robot, stack, noise, events, progress)
    q = robot.check_configuration(require_array(q0, "q0"), "initial configuration")
    steps = _step_count(
        require_number(dt, "dt", "a number of seconds"),
        require_number(duration, "duration", "a number of seconds"),
    )
    transition = require_number(transition, "transition", "a number of seconds")
    if not (np.isfinite(transition) and transition >= 0):
        raise TaskrecError(f"transition must be a finite time >= 0 s, got {transition!r}")
    check_gains(stack, dt)
    _check_within_limits(robot, q)
    timeline = Timeline(robot, stack, events, q, transition) if events else None
    samples = _integrate(robot, q, stack, timeline, dt, steps, progress)
    motion = Motion(np.arange(steps + 1) * dt, samples, robot.name, robot.joint_names)
    if noise is not None:
        motion = add_encoder_noise(robot, motion, noise)
    return motion


def _check_types(
    robot: Robot,
    stack: StackOfTasks,
    noise: EncoderNoise | None,
    events: Sequence[Event],
    progress: Callable[[int, int], None] | None,
) -> None:
    """``TypeError`` for an argument of :func:`simulate` of the wrong Python type (``q0`` and
    the numbers are checked where they are read)."""
    require(robot, Robot, "robot", "a taskrec Robot (taskrec.load_robot)")
    require(stack, StackOfTasks, "stack", "a taskrec StackOfTasks (taskrec.load_stack_file)")
    require_optional(noise, EncoderNoise, "noise", "a taskrec EncoderNoise")
    require_items(
        events, Event, "events", "a list of events", "an Event (taskrec.control.schedule)"
    )
    if progress is not None:
        require_callable(progress, "progress", "a function progress(done, steps) or None")


def _step_count(dt: float, duration: float) -> int:
    """The number of control steps of a run, refusing a bad period or duration."""
    if not (np.isfinite(dt) and dt > 0):
        raise TaskrecError(f"dt must be a positive number of seconds, got {dt!r}")
    if not (np.isfinite(duration) and duration > 0):
        raise TaskrecError(f"duration must be a positive number of seconds, got {duration!r}")
    steps = round(duration / dt)
    if steps < 1:
        raise TaskrecError(f"duration {duration} s is shorter than one step of {dt} s")
    if steps > MAX_STEPS:
        raise TaskrecError(
            f"{steps} steps (duration {duration:g} s / dt {dt:g} s) is more than {MAX_STEPS}"
        )
    return int(steps)


def _check_within_limits(robot: Robot, q: np.ndarray) -> None:
    """Refuse an initial configuration outside the joint position limits."""
    lo, hi = position_limits(robot.model)
    outside = np.flatnonzero((q < lo) | (q > hi))
    if outside.size:
        names = robot.configuration_names()
        raise TaskrecError(
            "initial configuration is outside the joint limits at "
            + ", ".join(names[i] for i in outside[:4])
            + (" ..." if outside.size > 4 else "")
        )


def _integrate(
    robot: Robot,
    q: np.ndarray,
    stack: StackOfTasks,
    timeline: Timeline | None,
    dt: float,
    steps: int,
    progress: Callable[[int, int], None] | None,
) -> np.ndarray:
    """The configurations of ``steps`` control steps from ``q``, shape ``(steps + 1, nq)``."""
    lo, hi = position_limits(robot.model)
    data = robot.model.createData()
    samples = np.empty((steps + 1, robot.nq))
    samples[0] = q
    every = max(1, steps // 100)
    for k in range(steps):
        if timeline is None:
            qdot = stack.velocity(q, dt, data)
            q = pin.integrate(robot.model, q, qdot * dt)
        else:
            qdot = timeline.velocity(q, k * dt, dt, data)
            # The decaying transition term is added to a law that respects the limits.
            q = np.clip(pin.integrate(robot.model, q, qdot * dt), lo, hi)
        samples[k + 1] = q
        if progress is not None and ((k + 1) % every == 0 or k + 1 == steps):
            progress(k + 1, steps)
    return samples


def check_gains(stack: StackOfTasks, dt: float) -> None:
    """Refuse a task whose ``gain · dt >= 1``: the discrete loop multiplies its error by
    ``(1 - gain · dt)`` per step, which must stay in ``[0, 1)`` not to overshoot or diverge."""
    for task in stack.tasks:
        if task.gain * dt >= 1.0:
            raise TaskrecError(
                f"task '{task.name}': gain x dt = {task.gain:g} x {dt:g} s >= 1, the discrete "
                f"loop would overshoot or diverge; use a gain below {1 / dt:g} 1/s or a smaller dt"
            )


def add_encoder_noise(robot: Robot, motion: Motion, noise: EncoderNoise) -> Motion:
    """A copy of ``motion`` with noise on the joints and, separately, the free flyer: Gaussian,
    correlated in time when ``noise.correlation > 0``, then rounded to the encoders'
    ``noise.quantization`` on the one-dof joints."""
    rng = np.random.default_rng(noise.seed)
    tangent = np.zeros((len(motion.t), robot.nv))
    offset = 0
    if robot.has_free_flyer:
        tangent[:, :6] = noise.free_flyer * rng.standard_normal((len(motion.t), 6))
        offset = 6
    tangent[:, offset:] = noise.joints * rng.standard_normal((len(motion.t), robot.nv - offset))
    if noise.correlation > 0:
        tangent = _autoregressive(tangent, noise.correlation)
    noisy = np.array(
        [pin.integrate(robot.model, q, dv) for q, dv in zip(motion.q, tangent, strict=True)]
    )
    if noise.quantization > 0:
        one_dof = _one_dof_coordinates(robot)
        noisy[:, one_dof] = noise.quantization * np.round(noisy[:, one_dof] / noise.quantization)
    return Motion(motion.t.copy(), noisy, motion.robot, list(motion.joint_names))


def _autoregressive(white: np.ndarray, rho: float) -> np.ndarray:
    """``n_k = ρ n_(k-1) + sqrt(1 - ρ²) w_k`` along axis 0, started at ``n_0 = w_0``: the same
    stationary variance as the white samples ``w`` ``(T, n)``."""
    out = np.empty_like(white)
    out[0] = white[0]
    scale = np.sqrt(1.0 - rho * rho)
    for k in range(1, len(white)):
        out[k] = rho * out[k - 1] + scale * white[k]
    return out


def _one_dof_coordinates(robot: Robot) -> np.ndarray:
    """Configuration indices of the joints with one coordinate (an encoder's reading)."""
    model = robot.model
    return np.array(
        [model.joints[j].idx_q for j in range(1, model.njoints) if model.joints[j].nq == 1],
        dtype=np.intp,
    )


def task_errors(robot: Robot, motion: Motion, stack: StackOfTasks) -> dict[str, np.ndarray]:
    """Each task's error along a motion: name -> array of shape ``(T, dim)``."""
    data = robot.model.createData()
    out: dict[str, list[np.ndarray]] = {t.name: [] for t in stack.tasks}
    for q in motion.q:
        robot.compute_kinematics(q, data)
        for task in stack.tasks:
            out[task.name].append(task.error(robot, data))
    return {name: np.array(values) for name, values in out.items()}
