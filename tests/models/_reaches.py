"""Synthetic reaches and decays (100 Hz, 2 s) shared by the minimum-jerk model tests."""

from __future__ import annotations

import numpy as np

from taskrec.models.jerk_stages import JerkStages
from taskrec.models.minimum_jerk import minimum_jerk_profile

RATE = 100.0  # the paper's motion-capture rate [Hz]
T = np.arange(201) / RATE
START = np.array([0.1, -0.2, 0.9])
DIRECTION = np.array([0.6, 0.0, 0.8])
AMPLITUDE = 0.3  # [m]
ONSET = 0.35
SHARES = (0.15, 0.4, 0.35)  # stage durations [s]: an acceleration shorter than the deceleration


def reach_stages(shares: tuple[float, float, float] = SHARES) -> JerkStages:
    """The four-stage profile with these durations that travels :data:`AMPLITUDE`."""
    unit = JerkStages.from_durations(*shares, 1.0)
    return JerkStages.from_durations(*shares, AMPLITUDE / unit.displacement)


def stages_reach(sigma: float = 0.0, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    y = START + np.outer(reach_stages().position(T - ONSET), DIRECTION)
    return y + sigma * rng.standard_normal(y.shape)


def flash_hogan_reach(
    onset: float = 0.3, duration: float = 0.9, sigma: float = 0.0, seed: int = 0
) -> np.ndarray:
    rng = np.random.default_rng(seed)
    phi = minimum_jerk_profile((T - onset) / duration)[0]
    y = START + np.outer(phi, AMPLITUDE * DIRECTION)
    return y + sigma * rng.standard_normal(y.shape)


def decay(sigma: float = 0.0, seed: int = 0) -> np.ndarray:
    """A robot task from ``t = 0``: ``x1 exp(-x2 t) + x3``, velocity largest at the start."""
    rng = np.random.default_rng(seed)
    y = START + np.outer(np.exp(-2.5 * T), AMPLITUDE * DIRECTION)
    return y + sigma * rng.standard_normal(y.shape)


def random_valid_stages(rng: np.random.Generator) -> JerkStages:
    """``(t1, t2, K1, K2)`` drawn with ``K2`` strictly inside its valid interval, closed."""
    t1, t2 = rng.uniform(0.02, 1.0, 2)
    k1 = rng.choice([-1.0, 1.0]) * rng.uniform(0.1, 100.0)
    low, high = -t1 * (t1 + 2 * t2) / t2**2, -t1 / t2  # K2 / K1 bounds
    return JerkStages.close(t1, t2, k1, k1 * rng.uniform(low + 1e-3 * (high - low), high - 1e-3))
