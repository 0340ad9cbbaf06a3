"""Random scenarios: reproducible, within the documented ranges, fair, and recognizable."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from taskrec.control.simulate import simulate, task_errors
from taskrec.errors import TaskrecError
from taskrec.experiments.scenarios import (
    CONTACTS,
    GAIN_RANGE,
    POSTURE,
    TASK_COUNT,
    RandomScenario,
    draw_candidates,
    draw_entry,
    draw_holds,
    exclusion,
    random_scenario,
    scenario_rng,
)
from taskrec.recognition.candidates import default_candidates
from taskrec.recognition.pipeline import recognize
from taskrec.robot import Robot, position_limits


@pytest.fixture(scope="module")
def scenario(talos: Robot) -> RandomScenario:
    return random_scenario(talos, scenario_rng(7, 7))


def _candidate(talos: Robot, name: str) -> dict:
    return next(c for c in default_candidates(talos) if c["name"] == name)


def _drawn_stacks(talos: Robot, count: int) -> list[tuple[list[dict], list[bool]]]:
    """Stacks as the generator draws them (before simulation), for many seeds."""
    pool = [c for c in default_candidates(talos) if exclusion([c]) is None]
    q0 = talos.posture(POSTURE)
    data0 = talos.compute_kinematics(q0, talos.model.createData())
    stacks = []
    for seed in range(count):
        rng = scenario_rng(seed, 0)
        size = int(rng.integers(TASK_COUNT[0], TASK_COUNT[1] + 1))
        candidates = draw_candidates(pool, rng, size)
        holds = draw_holds(candidates, rng, 0.25)
        entries = [
            draw_entry(talos, c, rng, q0, data0, h) for c, h in zip(candidates, holds, strict=True)
        ]
        stacks.append((entries, holds))
    return stacks


def test_the_same_seed_gives_the_same_scenario(talos: Robot, scenario: RandomScenario) -> None:
    again = random_scenario(talos, scenario_rng(7, 7))
    assert again.entries == scenario.entries
    assert again.holds == scenario.holds
    np.testing.assert_array_equal(again.motion.q, scenario.motion.q)
    other = random_scenario(talos, scenario_rng(8, 7))
    assert other.entries != scenario.entries


def test_drawn_stacks_have_2_to_6_tasks_in_range_and_no_excluded_combination(
    talos: Robot,
) -> None:
    kinds = set()
    for entries, holds in _drawn_stacks(talos, 300):
        assert TASK_COUNT[0] <= len(entries) <= TASK_COUNT[1]
        assert exclusion(entries) is None
        assert not all(holds)
        for entry, hold in zip(entries, holds, strict=True):
            kinds.add(entry["kind"])
            assert GAIN_RANGE[0] <= entry["gain"] <= GAIN_RANGE[1]
            assert not set(entry.get("frames", [])) & set(CONTACTS)
            if entry["kind"] == "gaze":
                assert not hold and len(entry["point"]) == 3
            else:
                assert ("offset" in entry) == (not hold)
    expected = {"position", "orientation", "pose", "com", "relative_position", "gaze", "posture"}
    assert kinds == expected


@pytest.mark.parametrize(
    "names",
    [
        ("position:right_hand", "pose:right_hand"),
        ("orientation:head", "gaze:head"),
        ("relative_position:left_hand,right_hand", "position:left_hand"),
        ("relative_position:left_hand,right_hand", "pose:right_hand"),
        ("com[xy]", "com"),
        ("orientation:torso", "posture:neck"),
        ("orientation:head", "orientation:torso"),
        ("position:right_foot",),
        ("relative_position:left_foot,right_foot",),
    ],
)
def test_ambiguous_combinations_are_excluded(talos: Robot, names: tuple[str, ...]) -> None:
    assert exclusion([_candidate(talos, n) for n in names]) is not None


def test_compatible_candidates_are_not_excluded(talos: Robot) -> None:
    names = ("position:right_hand", "orientation:left_hand", "gaze:head", "com[xy]")
    entries = [_candidate(talos, n) for n in names]
    entries.append(_candidate(talos, "relative_position:left_hand,right_hand") | {"name": "r"})
    assert exclusion(entries[:4]) is None
    assert exclusion(entries) is not None  # the relative position meets the right hand's position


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
