"""The acceptance tests of a drawn scenario (:mod:`taskrec.experiments.scenario_checks`) on
hand-made errors and conditioning."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from taskrec.experiments.scenario_checks import _progress, contact_drift, damped


def test_progress_is_the_share_of_the_initial_error_removed() -> None:
    error = np.array([[1.0, 0.0], [0.6, 0.0], [0.25, 0.0]])
    assert _progress(error) == 0.75
    assert _progress(np.zeros((3, 2))) == 0.0  # nothing to remove: no progress


def test_contact_drift_is_the_largest_translation_or_rotation_of_the_first_tasks() -> None:
    errors = {
        "left": np.array([[0.0] * 6, [3e-4, 4e-4, 0.0, 0.0, 0.0, 2e-4]]),
        "right": np.array([[0.0] * 6, [0.0, 0.0, 0.0, 6e-4, 8e-4, 0.0]]),
        "hand": np.full((2, 6), 1.0),  # not a contact: not counted
    }
    stack = SimpleNamespace(tasks=[SimpleNamespace(name=n) for n in ("left", "right", "hand")])
    assert np.isclose(contact_drift(errors, 2, stack), 1e-3)  # the rotation of "right"
    assert np.isclose(contact_drift(errors, 1, stack), 5e-4)


def test_damped_names_the_moving_tasks_below_the_damping_threshold() -> None:
    entries = [{"name": n} for n in ("a", "b", "c", "d")]
    holds = [False, True, False, False]
    conditioning = {"a": 0.05, "b": 0.01, "c": 0.5}  # "d": no free direction left (absent)
    assert damped(entries, holds, conditioning) == ["a"]
