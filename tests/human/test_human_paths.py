"""Hand paths in the body's frame, foot paths in the world, and their speeds."""

from __future__ import annotations

import numpy as np
import pytest

from taskrec.human.episodes import body_frame_motion
from taskrec.human.paths import FEET, HANDS, body_paths, path_speed, speed_noise
from taskrec.robot import Robot

PUNCH = "humanoid3d_punch"


def test_path_speed_of_a_uniform_line_is_its_speed() -> None:
    t = np.linspace(0.0, 1.0, 101)
    path = np.outer(t, [0.3, 0.0, 0.4])  # 0.5 m/s
    np.testing.assert_allclose(path_speed(t, path), 0.5)


def test_speed_noise_is_the_position_noise_through_a_central_difference() -> None:
    rng = np.random.default_rng(3)
    t = np.arange(0.0, 20.0, 0.01)
    sigma = 1e-3
    path = np.outer(np.sin(t), [0.1, 0.2, 0.0]) + rng.normal(scale=sigma, size=(t.size, 3))
    expected = np.sqrt(3 * sigma**2) / (np.sqrt(2.0) * 0.01)
    assert speed_noise(t, path) == pytest.approx(expected, rel=0.15)


def test_hand_paths_are_relative_to_the_pelvis_and_feet_to_the_world(humanoid: Robot) -> None:
    """Holding the free flyer fixed moves the feet in the world but not the hands in the pelvis
    frame."""
    pytest.importorskip("pybullet")
    from taskrec.mocap import load_clip

    motion = load_clip(PUNCH)
    held = body_paths(humanoid, body_frame_motion(motion, slice(0, len(motion))))
    moving = body_paths(humanoid, motion)
    assert held.frame == "pelvis" and tuple(held.hands) == HANDS and tuple(held.feet) == FEET
    assert held.t[0] == 0.0 and held.t.shape == (len(motion),)
    for hand in HANDS:
        np.testing.assert_allclose(held.hands[hand], moving.hands[hand], atol=1e-12)
    drift = max(np.abs(held.feet[f] - moving.feet[f]).max() for f in FEET)
    assert drift > 0.01  # m: the body moves in the world during the punch
