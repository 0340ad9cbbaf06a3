"""The stream's buffer: checked samples, forward differences, and what trimming keeps."""

from __future__ import annotations

import itertools

import numpy as np
import pinocchio as pin
import pytest

from taskrec.errors import MotionError
from taskrec.recognition.pipeline import MIN_SAMPLES
from taskrec.robot import Robot
from taskrec.sequence.stream_buffer import SampleBuffer


def _filled(robot: Robot, count: int, window: float, dt: float = 0.01) -> SampleBuffer:
    buffer = SampleBuffer(robot, window)
    rng = np.random.default_rng(0)
    q = robot.posture()
    for k in range(count):
        v = np.zeros(robot.nv)
        v[6:] = 0.01 * rng.standard_normal(robot.nv - 6)
        q = pin.integrate(robot.model, q, v)
        buffer.append(*buffer.check(k * dt, q))
    return buffer


def test_velocities_are_forward_differences_with_the_last_repeated(talos: Robot) -> None:
    buffer = _filled(talos, 5, window=1.0)
    assert buffer.step == pytest.approx(0.01)
    expected = pin.difference(talos.model, buffer.q[1], buffer.q[2]) / (buffer.t[2] - buffer.t[1])
    np.testing.assert_allclose(buffer.raw[1], expected)
    motion, raw = buffer.motion(since=1)
    assert len(motion) == 4 and motion.t[0] == buffer.t[1]
    np.testing.assert_array_equal(raw[-1], raw[-2])
    with pytest.raises(MotionError, match="from the second sample"):
        _ = SampleBuffer(talos, 1.0).step
    with pytest.raises(MotionError, match=r"sample 5: time 0\.01 s does not increase"):
        buffer.check(0.01, buffer.q[-1])


def test_trim_keeps_the_window_and_the_sample_before_the_segment_start(talos: Robot) -> None:
    window = 1.005  # the window starts between samples 198 (1.98 s) and 199 (1.99 s)
    for keep, offset in ((0, 199), (150, 199), (250, 199), (199, 198)):
        buffer = _filled(talos, 300, window)
        buffer.trim(keep)  # ``keep``: stream index of the current segment's first sample
        assert (buffer.offset, buffer.samples) == (offset, 300), keep
        assert buffer.t[0] == pytest.approx(offset * 0.01)
    short = _filled(talos, 2 * MIN_SAMPLES, window=0.01)
    short.trim(keep=0)  # never fewer than 2 * MIN_SAMPLES samples
    assert len(short) == 2 * MIN_SAMPLES


def test_the_kept_rows_follow_appends_and_trims(talos: Robot) -> None:
    """Samples trimmed as they arrive (as the stream does; the rows' block is regrown and
    compacted many times): the buffer holds the last samples and their forward differences."""
    rng = np.random.default_rng(1)
    buffer, q, configurations = SampleBuffer(talos, 0.5), talos.posture(), []
    for k in range(700):
        v = np.zeros(talos.nv)
        v[6:] = 0.01 * rng.standard_normal(talos.nv - 6)
        q = pin.integrate(talos.model, q, v)
        configurations.append(q)
        buffer.append(*buffer.check(k * 0.01, q))
        buffer.trim(keep=k)
    kept = np.array(configurations[buffer.offset :])
    assert buffer.offset == 649 and buffer.samples == 700
    np.testing.assert_array_equal(buffer.q, kept)
    motion, raw = buffer.motion()
    np.testing.assert_array_equal(motion.q, kept)
    expected = [pin.difference(talos.model, a, b) / 0.01 for a, b in itertools.pairwise(kept)]
    np.testing.assert_allclose(raw[:-1], expected, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(raw[-1], raw[-2])
