"""Step 1 of recognition (:mod:`taskrec.recognition.pipeline`): what the motion shows before any
task is looked for — its joint velocities and their noise (:mod:`taskrec.velocity`), estimated
from every sample and kept on the decision grid, and the samples where a joint sits at a
position limit."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from taskrec.motion import Motion
from taskrec.recognition.settings import RecognitionSettings
from taskrec.robot import Robot, position_limits
from taskrec.velocity import JointVelocity, decision_grid, joint_velocities, on_grid


@dataclass
class Observation:
    """A motion's velocities on the decision grid.

    Attributes:
        motion: The motion's samples on the decision grid.
        full_rate: The joint velocities estimated from every sample.
        grid: Indices of the decision samples in the full-rate motion, shape ``(T,)``.
        velocity: ``full_rate`` on the decision grid.
        at_limit: Per joint that reaches a position or a velocity limit, the decision samples
            whose velocity it constrains, shape ``(T,)`` (bool; :func:`limit_samples`,
            :func:`velocity_limit_samples`).
        stops: Times [s] from the first sample at which a moving joint is stopped by a
            position limit (:func:`limit_stops`), shape ``(S,)``, at full rate: a bound stops a
            joint within a control step, which the decision grid may skip.
    """

    motion: Motion
    full_rate: JointVelocity
    grid: np.ndarray
    velocity: JointVelocity
    at_limit: dict[str, np.ndarray]
    stops: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def t(self) -> np.ndarray:
        """Times of the decision samples from the first one [s], shape ``(T,)``."""
        return self.motion.t - self.motion.t[0]


def observe(robot: Robot, motion: Motion, settings: RecognitionSettings) -> Observation:
    """Velocities of ``motion`` (checked against ``robot``) and its decision grid (spacing
    ``settings.decision_step``), with the samples at joint limits."""
    full_rate = joint_velocities(robot, motion, settings.window)
    grid = decision_grid(len(motion), motion.dt, settings.decision_step)
    velocity = on_grid(full_rate, grid)
    at_limit = limit_samples(robot, motion, full_rate, settings.resolution)
    position_limited = dict(at_limit)
    for name, flags in velocity_limit_samples(robot, full_rate).items():
        at_limit[name] = at_limit[name] | flags if name in at_limit else flags
    on_decisions = {name: flags[grid] for name, flags in at_limit.items()}
    stops = limit_stops(robot, motion, full_rate, position_limited, settings)
    decided = Motion(motion.t[grid], motion.q[grid], motion.robot, motion.joint_names)
    return Observation(decided, full_rate, grid, velocity, on_decisions, stops)


#: Share of a joint's velocity limit within which its velocity counts as saturated (the
#: controllers' own QP tolerances are far below it; a free joint is rarely this close).
VELOCITY_LIMIT_SHARE = 1e-3


def velocity_limit_samples(robot: Robot, velocity: JointVelocity) -> dict[str, np.ndarray]:
    """For each 1-DoF joint whose speed sits at its velocity limit (the model's
    ``velocityLimit``, within :data:`VELOCITY_LIMIT_SHARE` of it plus 3 σ of the velocity
    noise, on either side), the samples where it does, shape ``(T,)`` (bool). There the
    controller's velocity bound, not the tasks, sets the joint's velocity (pink, placo and the
    SoT clamp it): like a joint at a position limit, it is a prior constraint on those samples
    only. A speed beyond the limit is no saturation: whatever made the motion did not enforce
    that bound."""
    limits = np.asarray(robot.model.velocityLimit, dtype=float)
    out: dict[str, np.ndarray] = {}
    for jid in range(1, robot.model.njoints):
        joint = robot.model.joints[jid]
        if joint.nv != 1:
            continue
        iv = joint.idx_v
        limit = float(limits[iv])
        if not (np.isfinite(limit) and limit > 0):
            continue
        tol = VELOCITY_LIMIT_SHARE * limit + 3.0 * velocity.sigma_v[..., iv]
        # At the bound, not beyond it: a joint faster than its limit has no clamp active.
        flags = np.abs(np.abs(velocity.v[:, iv]) - limit) <= tol
        if np.any(flags):
            out[robot.model.names[jid]] = flags
    return out


def limit_samples(
    robot: Robot, motion: Motion, velocity: JointVelocity, resolution: float = 0.0
) -> dict[str, np.ndarray]:
    """For each 1-DoF joint that reaches a position limit, the samples whose velocity it
    constrains, shape ``(T,)`` (bool): those at the limit and the ones just before, since the
    forward difference ``v_k`` of the step that reaches it is clamped. At the limit means
    within 3 σ of the joint's noise plus ``resolution`` [rad] (the smallest variation
    recognition counts as motion): a controller's bound stops a joint on its limit to within
    its own numerical tolerance (TSID's viable acceleration bound, 4.5e-8 rad short of it on a
    dev draw), which no encoder tells from the limit."""
    lower, upper = position_limits(robot.model)
    out: dict[str, np.ndarray] = {}
    for jid in range(1, robot.model.njoints):
        joint = robot.model.joints[jid]
        if joint.nq != 1:
            continue
        iq, iv = joint.idx_q, joint.idx_v
        tol = max(1e-9, 3.0 * float(velocity.sigma_q[iv]) + resolution)
        q = motion.q[:, iq]
        at_limit = (q <= lower[iq] + tol) | (q >= upper[iq] - tol)
        at_limit[:-1] |= at_limit[1:]
        if np.any(at_limit):
            out[robot.model.names[jid]] = at_limit
    return out


def limit_stops(
    robot: Robot,
    motion: Motion,
    velocity: JointVelocity,
    at_limit: dict[str, np.ndarray],
    settings: RecognitionSettings,
) -> np.ndarray:
    """Times [s] from the first sample at which a joint arrives at a position limit while it
    moves, shape ``(S,)``: the first sample of each run of ``at_limit`` (:func:`limit_samples`,
    full rate) after the motion's first, where the joint travelled over the decision step
    before it by more than ``moving_snr`` times its noise plus ``resolution`` (the test of a
    moving feature). There the bound stops the joint, an impulse of acceleration that no task's
    law and no regularizer's has; a joint that rests on its limit, and that noise takes on and
    off it, is stopped by nothing."""
    lag = max(1, round(settings.decision_step / motion.dt)) if len(motion) > 1 else 1
    found: list[float] = []
    for name, flags in at_limit.items():
        joint = robot.model.joints[robot.model.getJointId(name)]
        noise = settings.moving_snr * float(velocity.sigma_q[joint.idx_v]) + settings.resolution
        q = motion.q[:, joint.idx_q]
        arrivals = np.flatnonzero(flags[1:] & ~flags[:-1]) + 1
        for k in arrivals.tolist():
            if abs(q[k] - q[max(0, k - lag)]) > noise:
                found.append(float(motion.t[k] - motion.t[0]))
    return np.array(sorted(found))
