"""Motions no candidate library explains: every joint follows its own random smooth spline.

No controller made them, so no task of any library is behind them: a recognizer that says
``explained`` on one has explained a motion by directions it happens to move in. Each motion
starts at the robot's reference posture, with the base fixed there; each one-dof joint follows
a cubic spline through knots drawn every ``knot_spacing`` seconds, uniformly within
``amplitude`` of its start, clipped to its position limits, with zero velocity at both ends.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from taskrec.motion import Motion
from taskrec.robot import Robot, position_limits


@dataclass(frozen=True)
class SplineDraw:
    """How random spline motions are drawn (module doc).

    Attributes:
        duration: Length of a motion [s].
        dt: Sampling period [s].
        knot_spacing: Time between two knots [s].
        amplitude: Largest knot offset from the start [rad] (or [m] for prismatic joints).
    """

    duration: float = 4.0
    dt: float = 0.005
    knot_spacing: float = 0.8
    amplitude: float = 0.3


def spline_motion(robot: Robot, rng: np.random.Generator, draw: SplineDraw | None = None) -> Motion:
    """One random spline motion of ``robot`` (module doc), drawn from ``rng``."""
    from scipy.interpolate import CubicSpline

    draw = draw or SplineDraw()
    q0 = robot.posture()
    t = np.arange(0.0, draw.duration + 0.5 * draw.dt, draw.dt)
    knots = np.linspace(0.0, t[-1], max(2, round(t[-1] / draw.knot_spacing) + 1))
    first = 7 if robot.has_free_flyer else 0
    joints = np.arange(first, robot.nq)
    offsets = rng.uniform(-draw.amplitude, draw.amplitude, size=(len(knots), len(joints)))
    offsets[0] = 0.0
    spline = CubicSpline(knots, q0[joints] + offsets, bc_type="clamped")
    q = np.tile(q0, (len(t), 1))
    lower, upper = position_limits(robot.model)
    q[:, joints] = np.clip(spline(t), lower[joints], upper[joints])
    return Motion(t, q, robot.name, robot.joint_names)


def spline_rng(seed: int, index: int) -> np.random.Generator:
    """The generator of motion ``index`` of the series ``seed``."""
    return np.random.default_rng(np.random.SeedSequence([seed, index]))
