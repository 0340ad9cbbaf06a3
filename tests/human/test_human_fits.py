"""Minimum-jerk fits of hand movements and the bounds of what such models reach."""

from __future__ import annotations

import numpy as np
import pytest

from taskrec.human.analysis import ClipAnalysis
from taskrec.human.fits import (
    MODEL_KEYS,
    REACH_R2,
    fit_movement,
    isotonic,
    monotone_bound,
    reach_timing,
    straight_line_bound,
    why_below,
)
from taskrec.human.movements import Movement
from taskrec.human.paths import BodyPaths
from taskrec.human.report import clip_report
from taskrec.models.minimum_jerk import minimum_jerk_position


def test_every_reaching_segment_of_the_punch_fits_the_papers_model(punch: ClipAnalysis) -> None:
    reaching = punch.reaching_segments()
    assert [punch.segments[k].hand for k in reaching] == ["right_hand", "right_hand"]
    for k in reaching:
        assert punch.fits[k].fits["jerk_stages"].r2 >= REACH_R2
        assert punch.fits[k].fits["jerk_stages"].residual_rms < 0.02  # m


def test_straight_line_models_below_the_threshold_are_explained_by_the_bound(
    punch: ClipAnalysis,
) -> None:
    """The strike curves (the fist goes out and snaps back along x): no straight-line model
    can explain much more than 95 % of it (its window, with the rest around it, has 95.2 % of
    its variance along its principal axis, where the per-axis model explains 99 %), and the
    report says why Flash–Hogan stays below R² 0.95."""
    strike = punch.reaching_segments()[0]
    fits = punch.fits[strike]
    assert fits.line_bound < 0.96 < fits.fits["jerk_stages"].r2
    for key in ("jerk_stages_direction", "flash_hogan"):
        assert fits.fits[key].r2 <= fits.line_bound + 1e-9
    assert fits.fits["flash_hogan"].r2 < REACH_R2
    report = clip_report(punch)["segments"][strike]
    assert "flash_hogan" in report["below_reach_r2"]
    assert "jerk_stages" not in report["below_reach_r2"]


def test_no_model_beats_its_bound_on_any_segment(punch: ClipAnalysis) -> None:
    for fits in punch.fits:
        assert fits.fits["jerk_stages"].r2 <= fits.monotone_bound + 1e-6
        assert fits.fits["flash_hogan"].r2 <= min(fits.line_bound, fits.monotone_bound) + 1e-6


def test_bounds_of_simple_paths() -> None:
    s = np.linspace(0.0, 1.0, 50)
    line = np.outer(s, [0.3, -0.2, 0.1])
    assert straight_line_bound(line) == pytest.approx(1.0)
    assert monotone_bound(line) == pytest.approx(1.0)
    there_and_back = np.column_stack([np.sin(np.pi * s), s, 0 * s])
    assert monotone_bound(there_and_back) < 0.9
    assert straight_line_bound(there_and_back) < 0.9


def test_isotonic_regression_matches_brute_force_on_a_small_case() -> None:
    y = np.array([1.0, 3.0, 2.0, 2.0, 5.0, 4.0])
    fit = isotonic(y)
    assert np.all(np.diff(fit) >= 0)
    np.testing.assert_allclose(fit, [1.0, 7 / 3, 7 / 3, 7 / 3, 4.5, 4.5])


def test_a_straight_minimum_jerk_reach_is_fitted_with_its_timing() -> None:
    """Every model explains a straight minimum-jerk reach, and its onset, end and peak-velocity
    times are the reach's (0.3 s, 1.1 s, midway)."""
    t = np.arange(0.0, 1.4, 0.01)
    tau = np.clip((t - 0.3) / 0.8, 0.0, 1.0)
    path = np.outer(minimum_jerk_position(tau), [0.3, 0.2, -0.1]) + np.array([0.1, -0.2, 0.3])
    paths = BodyPaths(t, "pelvis", {"right_hand": path}, {})
    fits = fit_movement(paths, Movement("right_hand", 20, 120, 70, 1.0, 0.1, False))
    # The window is the movement and a quarter of its length of rest on each side (clipped to
    # the record): 20 - 25 -> 0 and 120 + 25 -> 139.
    assert (fits.window.start, fits.window.stop) == (0, 140)
    assert fits.line_bound == pytest.approx(1.0) and fits.monotone_bound == pytest.approx(1.0)
    for key in MODEL_KEYS:
        assert fits.fits[key].r2 > 0.999, key
        assert why_below(fits, key) is None
    timing = reach_timing(fits.fits["flash_hogan"], t[fits.window])
    assert timing["onset"] == pytest.approx(0.3, abs=0.02)
    assert timing["end"] == pytest.approx(1.1, abs=0.02)
    assert timing["peak_velocity_time"] == pytest.approx(0.7, abs=0.02)
