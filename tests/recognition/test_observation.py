"""The decision grid recognition decides on (:mod:`taskrec.recognition.observation`)."""

from __future__ import annotations

import numpy as np
import pytest

import taskrec
from taskrec.control.examples import example_stack


def test_deciding_on_a_subsample_gives_the_full_rate_result(talos: taskrec.Robot) -> None:
    """The decision grid (every 50 ms) against every sample, on a noisy two-task reach."""
    from taskrec.control.simulate import EncoderNoise, add_encoder_noise
    from taskrec.recognition.settings import RecognitionSettings

    scenario = taskrec.load_stack_file(example_stack("paper_reach_task.yaml"))
    clean = taskrec.simulate(talos, scenario.q0, scenario.stack, scenario.dt, 3.0)
    motion = add_encoder_noise(talos, clean, EncoderNoise(joints=1e-4, free_flyer=0.0, seed=4))
    feet = ["left_foot", "right_foot"]
    grid = taskrec.recognize(talos, motion, feet)
    full = taskrec.recognize(talos, motion, feet, settings=RecognitionSettings(decision_step=0))
    assert grid.info["decision_samples"] < full.info["decision_samples"] == len(motion)
    assert [t.name for t in grid.tasks] == [t.name for t in full.tasks]
    for a, b in zip(grid.moving, full.moving, strict=True):
        assert a.gain == pytest.approx(b.gain, rel=5e-3)
        np.testing.assert_allclose(a.target, b.target, atol=2e-4)
