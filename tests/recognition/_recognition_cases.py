"""Simulated motions shared by the recognition tests: stacks on Talos with both feet fixed,
the shipped examples, and the paper's look-alike pair (cached for the session)."""

from __future__ import annotations

from typing import Any

import taskrec
from taskrec.control.examples import example_stack
from taskrec.control.stackfile import scenario_from_dict
from taskrec.motion import Motion
from taskrec.recognition.result import RecognitionResult

FEET = ["left_foot", "right_foot"]

#: Dev draw 6 of ``benchmarks/recognition.py`` (series 0): its true moving tasks, the same for
#: every generator (torso and neck postures, both hands' orientations, the CoM).
DEV_DRAW_6_MOVING = frozenset(
    {"posture:torso", "posture:neck", "orientation:left_hand", "orientation:right_hand", "com"}
)


def simulate_tasks(
    robot: taskrec.Robot, tasks: list[dict[str, Any]], noise: float = 0.0, duration: float = 3.0
) -> Motion:
    """The motion of ``tasks`` below both feet (5 ms steps), with encoder noise σ ``noise``."""
    scenario = scenario_from_dict(
        {"robot": "talos", "dt": 0.005, "duration": duration, "contacts": FEET, "tasks": tasks}
    )
    motion = taskrec.simulate(robot, scenario.q0, scenario.stack, scenario.dt, scenario.duration)
    if noise:
        motion = taskrec.add_encoder_noise(robot, motion, taskrec.EncoderNoise(noise, seed=3))
    return motion


def simulate_example(robot: taskrec.Robot, name: str, noise: float = 0.0) -> Motion:
    """The motion of a shipped stack file, with encoder noise σ ``noise``."""
    scenario = taskrec.load_stack_file(example_stack(name))
    motion = taskrec.simulate(robot, scenario.q0, scenario.stack, scenario.dt, scenario.duration)
    if noise:
        motion = taskrec.add_encoder_noise(robot, motion, taskrec.EncoderNoise(noise, seed=1))
    return motion


def moving_names(result: RecognitionResult) -> set[str]:
    """Names of the recognized moving tasks."""
    return {task.name for task in result.moving}


_LOOK_ALIKE: dict[str, dict[str, Motion]] = {}


def look_alike_motions(robot: taskrec.Robot) -> dict[str, Motion]:
    """The paper's reach without and with the left hand's task (``no_task``, ``task``),
    simulated once per robot and session."""
    if robot.name not in _LOOK_ALIKE:
        _LOOK_ALIKE[robot.name] = {
            name: simulate_example(robot, f"paper_reach_{name}.yaml")
            for name in ("no_task", "task")
        }
    return _LOOK_ALIKE[robot.name]
