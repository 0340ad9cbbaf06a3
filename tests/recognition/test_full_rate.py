"""Gains and targets from every sample: the tasks whose gain comes from their temporal model are
fitted again at the full rate once the stack is known (``taskrec.recognition.full_rate``)."""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest
from _recognition_cases import simulate_tasks

import taskrec
from taskrec.models.exponential import ExponentialModel
from taskrec.motion import Motion
from taskrec.recognition.candidates import default_candidates
from taskrec.recognition.features import feature_values
from taskrec.robot import Robot
from taskrec.velocity import decision_grid

GAIN = 3.0
HAND = {"kind": "position", "frames": ["right_hand"], "gain": GAIN, "offset": [0.1, -0.05, 0.08]}


@cache
def _talos() -> Robot:
    return taskrec.load_robot("talos")


@cache
def _clean() -> Motion:
    return simulate_tasks(_talos(), [HAND], duration=3.0)


def _noisy(seed: int) -> Motion:
    noise = taskrec.EncoderNoise(joints=1e-3, seed=seed)
    return taskrec.add_encoder_noise(_talos(), _clean(), noise)


def _hand_feature(motion: Motion) -> np.ndarray:
    hand = next(c for c in default_candidates(_talos()) if c.name == "position:right_hand")
    return feature_values(_talos(), motion, [hand])[0]


def _reported_gain(motion: Motion) -> float | None:
    """The hand's recognized gain when its temporal model gave it, else None."""
    result = taskrec.recognize(_talos(), motion)
    task = next(t for t in result.tasks if t.name == "position:right_hand")
    return task.gain if task.estimate == "fit" else None


def test_the_reported_gain_is_the_fit_at_every_sample() -> None:
    motion = _noisy(1)
    t = motion.t - motion.t[0]
    fit = ExponentialModel().fit(t, _hand_feature(motion), period=motion.dt)
    gain = _reported_gain(motion)
    assert gain is not None and gain == pytest.approx(fit.params.gain, rel=1e-9)


def test_the_features_at_every_sample_are_the_grid_s_where_they_meet() -> None:
    motion = _noisy(2)
    result = taskrec.recognize(_talos(), motion)
    grid = decision_grid(len(motion), motion.dt, result.settings.decision_step)
    decided = Motion(motion.t[grid], motion.q[grid], motion.robot, motion.joint_names)
    assert _hand_feature(motion)[grid] == pytest.approx(_hand_feature(decided), abs=1e-12)


def test_every_sample_gives_gains_closer_to_the_truth_than_the_grid() -> None:
    # Encoder noise is white: ten times the samples, about √10 times less gain error (0.36 times
    # over 40 seeds; 20 here).
    full, grid_only = [], []
    for seed in range(1, 21):
        motion = _noisy(seed)
        grid = decision_grid(len(motion), motion.dt, 0.05)
        t = motion.t - motion.t[0]
        on_grid = ExponentialModel().fit(t[grid], _hand_feature(motion)[grid], period=motion.dt)
        gain = _reported_gain(motion)
        if gain is not None:  # not a gain the controller's law gave
            full.append(gain - GAIN)
            grid_only.append(on_grid.params.gain - GAIN)
    assert len(full) >= 15
    assert np.sqrt(np.mean(np.square(full))) < 0.6 * np.sqrt(np.mean(np.square(grid_only)))
