"""Random scenarios: reproducible, fair, and recognizable (:mod:`taskrec.experiments.scenarios`)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from taskrec.control.simulate import simulate, task_errors
from taskrec.errors import TaskrecError
from taskrec.experiments.scenario_checks import CONTACTS
from taskrec.experiments.scenarios import (
    RandomScenario,
    random_scenario,
    scenario_rng,
)
from taskrec.recognition.pipeline import recognize
from taskrec.robot import Robot, position_limits


@pytest.fixture(scope="module")
def scenario(talos: Robot) -> RandomScenario:
    return random_scenario(talos, scenario_rng(7, 7))


def test_the_same_seed_gives_the_same_scenario(talos: Robot, scenario: RandomScenario) -> None:
    again = random_scenario(talos, scenario_rng(7, 7))
    assert again.entries == scenario.entries
    assert again.holds == scenario.holds
    np.testing.assert_array_equal(again.motion.q, scenario.motion.q)
    other = random_scenario(talos, scenario_rng(8, 7))
    assert other.entries != scenario.entries


def test_a_scenario_simulates_within_limits_with_the_feet_fixed(
    talos: Robot, scenario: RandomScenario
) -> None:
    stack = scenario.build_stack(talos)
    motion = simulate(talos, scenario.q0, stack, scenario.dt, scenario.duration)
    np.testing.assert_array_equal(motion.q, scenario.motion.q)
    lower, upper = position_limits(talos.model)
    assert np.all(motion.q >= lower) and np.all(motion.q <= upper)
    data = talos.model.createData()
    feet = [talos.frame_id(f) for f in CONTACTS]
    start = [talos.compute_kinematics(motion.q[0], data).oMf[f].copy() for f in feet]
    for q in motion.q[::20]:
        talos.compute_kinematics(q, data)
        for fid, placement in zip(feet, start, strict=True):
            assert np.linalg.norm(data.oMf[fid].translation - placement.translation) < 1e-3
            relative = placement.rotation.T @ data.oMf[fid].rotation
            assert np.linalg.norm(pin.log3(relative)) < 1e-3
    errors = task_errors(talos, motion, stack)
    for entry, hold in zip(scenario.entries, scenario.holds, strict=True):
        error = errors[entry["name"]]
        if hold:
            assert np.linalg.norm(error, axis=1).max() <= 1e-3, entry["name"]
        else:  # it removes at least a third of its initial error
            assert 3.0 * np.linalg.norm(error[0] - error[-1]) >= np.linalg.norm(error[0])


def test_targets_are_the_built_tasks_absolute_specs(talos: Robot, scenario: RandomScenario) -> None:
    built = scenario.build_stack(talos).tasks[len(CONTACTS) :]
    assert [t.spec() for t in built] == scenario.targets
    assert scenario.stack_file()["tasks"] == scenario.entries


def test_a_task_count_outside_2_to_6_is_refused(talos: Robot) -> None:
    with pytest.raises(TaskrecError, match="n_tasks"):
        random_scenario(talos, scenario_rng(0, 0), n_tasks=7)


@pytest.mark.parametrize("index", [7, 0, 1])
def test_noise_free_scenarios_are_recognized_exactly(talos: Robot, index: int) -> None:
    scenario = random_scenario(talos, scenario_rng(7, index), reject_damped=True)
    result = recognize(talos, scenario.motion)
    assert sorted(result.contacts) == sorted(CONTACTS)
    found = {task.name for task in result.tasks if task.moving}
    assert found == {entry["name"] for entry in scenario.moving_entries}
