"""Drawing random stacks: within the documented ranges and free of the excluded combinations
(:mod:`taskrec.experiments.scenario_draws`)."""

from __future__ import annotations

import pytest

from taskrec.experiments.scenario_checks import CONTACTS
from taskrec.experiments.scenario_draws import (
    GAIN_RANGE,
    draw_candidates,
    draw_entry,
    draw_holds,
    exclusion,
)
from taskrec.experiments.scenarios import (
    DRAWN_KINDS,
    POSTURE,
    TASK_COUNT,
    scenario_rng,
)
from taskrec.recognition.candidates import default_candidates
from taskrec.robot import Robot


def _library(talos: Robot) -> list[dict]:
    """The default candidates in the mapping form the scenario generator draws from."""
    return [c.to_dict() for c in default_candidates(talos) if c.kind in DRAWN_KINDS]


def _candidate(talos: Robot, name: str) -> dict:
    return next(c for c in _library(talos) if c["name"] == name)


def _drawn_stacks(talos: Robot, count: int) -> list[tuple[list[dict], list[bool]]]:
    """Stacks as the generator draws them (before simulation), for many seeds."""
    pool = [c for c in _library(talos) if exclusion([c]) is None]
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
