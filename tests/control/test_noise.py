"""Encoder noise: white by default, correlated in time (AR(1)) or quantized on request."""

from __future__ import annotations

import numpy as np
import pytest

from taskrec.control.simulate import EncoderNoise, add_encoder_noise
from taskrec.control.stackfile import scenario_from_dict
from taskrec.errors import StackFileError, TaskrecError
from taskrec.motion import Motion
from taskrec.robot import Robot

SAMPLES = 4000


def _still(robot: Robot) -> Motion:
    q = np.tile(robot.posture(), (SAMPLES, 1))
    return Motion(np.arange(SAMPLES) * 0.005, q, robot.name, robot.joint_names)


def _lag_one(x: np.ndarray) -> float:
    """Lag-one autocorrelation of each column of ``x``, averaged."""
    x = x - x.mean(axis=0)
    return float(np.mean(np.sum(x[1:] * x[:-1], axis=0) / np.sum(x * x, axis=0)))


def test_correlated_noise_keeps_its_sigma_and_has_the_asked_correlation(talos: Robot) -> None:
    motion = _still(talos)
    white = add_encoder_noise(talos, motion, EncoderNoise(joints=1e-3, seed=4))
    red = add_encoder_noise(talos, motion, EncoderNoise(joints=1e-3, seed=4, correlation=0.9))
    white_n, red_n = white.q[:, 7:] - motion.q[:, 7:], red.q[:, 7:] - motion.q[:, 7:]
    assert abs(_lag_one(white_n)) < 0.05
    assert _lag_one(red_n) == pytest.approx(0.9, abs=0.02)
    assert np.std(red_n) == pytest.approx(1e-3, rel=0.1)
    np.testing.assert_array_equal(red_n[0], white_n[0])  # the same draws, filtered
    np.testing.assert_array_equal(red.q[:, :3], motion.q[:, :3])  # no free-flyer noise asked


def test_quantized_joints_sit_on_the_encoder_grid_and_the_base_is_not_rounded(
    talos: Robot,
) -> None:
    step = 2 * np.pi / 2**14  # a 14-bit encoder
    motion = _still(talos)
    noise = EncoderNoise(joints=1e-3, free_flyer=1e-3, seed=1, quantization=step)
    read = add_encoder_noise(talos, motion, noise)
    joints = read.q[:, 7:]
    np.testing.assert_allclose(joints / step, np.round(joints / step), atol=1e-9)
    assert np.max(np.abs(joints - motion.q[:, 7:])) <= 4e-3 + step  # noise, then rounding
    assert not np.allclose(read.q[:, :3] / step, np.round(read.q[:, :3] / step))


def test_default_noise_is_unchanged_white_noise(talos: Robot) -> None:
    motion = _still(talos)
    plain = add_encoder_noise(talos, motion, EncoderNoise(joints=1e-3, seed=7))
    rng = np.random.default_rng(7)
    rng.standard_normal((SAMPLES, 6))  # the free-flyer draws come first
    expected = 1e-3 * rng.standard_normal((SAMPLES, talos.nv - 6))
    np.testing.assert_allclose(plain.q[:, 7:] - motion.q[:, 7:], expected, atol=1e-15)


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        ({"correlation": 1.0}, "correlation"),
        ({"correlation": -0.1}, "correlation"),
        ({"quantization": -1e-4}, "quantization"),
        ({"quantization": np.inf}, "quantization"),
    ],
)
def test_bad_noise_is_refused(fields: dict, message: str) -> None:
    with pytest.raises(TaskrecError, match=message):
        EncoderNoise(joints=1e-4, **fields)


def test_stack_files_take_the_noise_models() -> None:
    base = {
        "robot": "talos",
        "duration": 1.0,
        "tasks": [{"kind": "com", "dims": [0, 1], "gain": 1.0}],
    }
    noise = {"joints": 1e-4, "seed": 2, "correlation": 0.5, "quantization": 1e-5}
    scenario = scenario_from_dict({**base, "noise": noise})
    assert scenario.noise == EncoderNoise(1e-4, 0.0, 2, 0.5, 1e-5)
    with pytest.raises(StackFileError, match="correlation, quantization"):
        scenario_from_dict({**base, "noise": {"joints": 1e-4, "drift": 1.0}})
