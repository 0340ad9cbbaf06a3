"""The damping law of the controller, estimated from the motion (taskrec.recognition.damping)."""

from __future__ import annotations

import math
from functools import cache

import pytest

import taskrec
from taskrec.control.controller import SolverSettings
from taskrec.experiments.controller_variants import ControllerVariant, simulate_variant
from taskrec.experiments.scenarios import RandomScenario, random_scenario, scenario_rng
from taskrec.motion import Motion
from taskrec.recognition.damping import SPREAD_LAWS, candidate_laws
from taskrec.robot import Robot


@cache
def _talos() -> Robot:
    return taskrec.load_robot("talos")


@cache
def _scenario(index: int) -> RandomScenario:
    return random_scenario(_talos(), scenario_rng(0, index))  # dev seeds


def _moving(result: taskrec.RecognitionResult) -> list[str]:
    return sorted(t.name for t in result.tasks if t.moving)


def _truth(scenario: RandomScenario) -> list[str]:
    return sorted(e["name"] for e in scenario.moving_entries)


def _damped(index: int, damping: float, threshold: float) -> Motion:
    variant = ControllerVariant(damping=damping, damping_threshold=threshold)
    return simulate_variant(_talos(), _scenario(index), variant)


def test_the_family_holds_variable_and_constant_damping() -> None:
    laws = candidate_laws()
    assert SolverSettings(damping=0.1, damping_threshold=0.1) in laws
    assert any(math.isinf(law.damping_threshold) for law in laws)
    assert all(law.damping > 0 for law in laws)
    assert set(SPREAD_LAWS) <= set(laws)


def test_a_motion_nothing_damps_keeps_no_damping() -> None:
    result = taskrec.recognize(_talos(), _scenario(0).motion)
    law = result.info["damping_law"]
    assert law["estimated"] and law["damping"] == 0.0
    assert _moving(result) == _truth(_scenario(0))


@pytest.mark.parametrize(("damping", "threshold"), [(0.2, 0.1), (0.1, 1e9)])
def test_the_damping_of_another_controller_is_found(damping: float, threshold: float) -> None:
    # Scenario 3 has a task the controller damps low in the stack: under no damping it fails
    # the law test, under the true law it passes. Damped everywhere (a constant damping), the
    # stack follows the law less closely: the damped elbow is found without evidence, so it is
    # left out of the stack (listed as unsupported) and the verdict is partial.
    result = taskrec.recognize(_talos(), _damped(3, damping, threshold))
    law = result.info["damping_law"]
    assert law["estimated"] and law["estimate"]["adopted"]
    assert law["damping"] == pytest.approx(damping)
    unsupported = [t.name for t in result.unsupported]
    assert sorted(_moving(result) + unsupported) == _truth(_scenario(3))
    assert result.complete == (not unsupported)


def test_a_given_law_is_used_as_given() -> None:
    given = SolverSettings(damping=0.05, damping_threshold=0.2)
    settings = taskrec.RecognitionSettings(controller=given)
    result = taskrec.recognize(_talos(), _scenario(0).motion, settings=settings)
    law = result.info["damping_law"]
    assert not law["estimated"] and "estimate" not in law
    assert (law["damping"], law["damping_threshold"]) == (0.05, 0.2)
