"""The law-break test: a Chow test of one control law against one per side."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import taskrec
from taskrec.sequence.law_break import chow_test

STACKS = Path(taskrec.__file__).parent / "data" / "stacks"
FEET = ["left_foot", "right_foot"]


def test_chow_test_finds_a_new_target_and_not_a_continuing_law() -> None:
    rng = np.random.default_rng(1)
    t = np.arange(200) * 0.005
    e = np.column_stack([np.exp(-3 * t), 0.5 * np.exp(-3 * t)])
    same = e, -3 * e + 1e-4 * rng.standard_normal(e.shape)
    assert chow_test(*same, 100).p_value > 1e-3
    retarget = e.copy()
    retarget[100:] = e[100:] + np.array([0.2, 0.0])  # target moved at sample 100
    sdot = -3 * (retarget - np.where(np.arange(200)[:, None] >= 100, [0.2, 0.0], 0.0))
    test = chow_test(retarget, sdot + 1e-4 * rng.standard_normal(e.shape), 100)
    assert test.p_value < 1e-12


def test_a_slowly_curving_misfit_gives_no_break() -> None:
    # A feature that does not follow the law at all, but smoothly: correlated residuals.
    t = np.arange(300) * 0.005
    s = np.column_stack([np.sin(2 * t), np.cos(1.3 * t)])
    sdot = np.column_stack([2 * np.cos(2 * t), -1.3 * np.sin(1.3 * t)])
    assert chow_test(s, sdot, 150).p_value > 1e-6
