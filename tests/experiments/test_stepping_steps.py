"""The number of steps of a drawn stepping motion
(:func:`taskrec.experiments.stepping_scenarios.random_stepping`)."""

from __future__ import annotations

import numpy as np

from taskrec.experiments.stepping_scenarios import random_stepping
from taskrec.robot import Robot


def _landings(content: dict[str, object]) -> list[str]:
    events = content["events"]
    assert isinstance(events, list)
    return [event["land"] for event in events if "land" in event]


def test_asked_steps_alternate_feet(talos: Robot) -> None:
    drawn = random_stepping(talos, np.random.default_rng([0, 0]), steps=2)
    feet = _landings(drawn.content)
    assert len(feet) == 2 and feet[0] != feet[1]
    assert len(drawn.switches) == 3 * 2  # lift, lower, land (the next shift starts there)


def test_drawn_steps_are_unchanged_by_the_option(talos: Robot) -> None:
    drawn = random_stepping(talos, np.random.default_rng([0, 1]))
    again = random_stepping(talos, np.random.default_rng([0, 1]), steps=None)
    assert drawn.content == again.content and 1 <= len(_landings(drawn.content)) <= 3
