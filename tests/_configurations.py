"""Random configurations of a robot, for tests of kinematics."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from taskrec.robot import Robot, position_limits


def random_configuration(robot: Robot, rng: np.random.Generator, spread: float = 1.0) -> np.ndarray:
    """A random configuration: bounded joints uniform in (a fraction ``spread`` of) their range
    around the default posture, a random root placement."""
    q = robot.posture()
    lo, hi = position_limits(robot.model)
    bounded = np.isfinite(lo)
    mid = q[bounded]
    q[bounded] = np.clip(
        mid + spread * (rng.uniform(lo[bounded], hi[bounded]) - mid), lo[bounded], hi[bounded]
    )
    if robot.has_free_flyer:
        q[:3] += rng.normal(scale=0.3, size=3)
        q[3:7] = pin.Quaternion(pin.exp3(rng.normal(scale=0.5, size=3))).coeffs()
    return q
