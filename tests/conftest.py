"""Shared fixtures: robots are loaded once per test session (loading a URDF takes ~0.1 s)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from taskrec.robot import Robot, position_limits
from taskrec.robots import load_robot


@pytest.fixture(scope="session")
def talos() -> Robot:
    return load_robot("talos")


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
