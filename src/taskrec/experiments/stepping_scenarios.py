"""Random stepping motions of Talos from taskrec's own stack of tasks, with their truth.

A drawn motion takes 1–3 steps (or as many as asked), alternating feet (the first one
drawn). Each step is four phases, each one an event of the schedule
(:mod:`taskrec.control.schedule`):

1. **shift**: the CoM task (``com[xy]``, just below the contacts) is re-targeted over the
   support foot (:data:`SUPPORT_MARGIN` inside it, towards the other foot), for
   :data:`SHIFT_TIME`;
2. **lift**: the swing foot's contact is lifted, and two tasks pushed just below the contacts:
   its position, to a point ``dx`` forward (0.05–0.15 m), ``dy`` sideways (±2 cm) and ``h`` up
   (3–6 cm), gain 6–10 s⁻¹, and its orientation, held (a hold: it does not move);
3. **lower**: the position task is re-targeted :data:`LAND_DEPTH` below the ground,
   at a gain of 2–3 s⁻¹;
4. **land**: when the foot's exponential approach reaches the ground (the time is computed from
   the gain, to the control step) the swing tasks are removed and the contact lands there.

A last shift brings the CoM between the feet. Draws that come near a joint limit, whose
contacts drift by more than 1 mm while they hold, or with a phase shorter than
:data:`SHORTEST_PHASE`, are rejected. The truth of each phase is its
stack's moving tasks and its contacts
(:func:`taskrec.experiments.scheduled_scenarios.true_segments`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from taskrec.control.stackfile import scenario_from_dict
from taskrec.experiments.scheduled_scenarios import (
    MAX_ATTEMPTS,
    ScheduledScenario,
    TrueSegment,
    approaches_limit,
    true_segments,
)
from taskrec.kinematics import frame_positions
from taskrec.motion import Motion
from taskrec.robot import Robot

DT = 0.005
FEET = ("left_foot", "right_foot")
#: Time the CoM takes to move over the support foot [s] (gain 5 s⁻¹: 0.7 % left).
SHIFT_TIME = 1.0
#: CoM target inside the support foot's centre, towards the other foot [m].
SUPPORT_MARGIN = 0.015
#: Time the swing foot rises [s].
RISE_TIME = 0.5
#: Depth below the ground of the lowering target [m]: the foot meets the ground moving, at
#: 4–6 cm/s.
LAND_DEPTH = 0.02
#: Gains of the lowering [1/s]: slower than the rise, so that it lasts 0.3–0.7 s.
LOWER_GAIN = (2.0, 3.0)
#: Shortest phase of a drawn motion [s]: segmentation's shortest segment.
SHORTEST_PHASE = 0.3
#: Time the feet stand after the last step while the CoM re-centres [s].
SETTLE_TIME = 1.0


def random_stepping(
    robot: Robot, rng: np.random.Generator, steps: int | None = None
) -> ScheduledScenario:
    """Draw an accepted stepping motion of Talos (see the module doc) of ``steps`` steps (1–3
    drawn when None)."""
    data = robot.compute_kinematics(robot.posture("half_sitting"), robot.model.createData())
    feet = {f: data.oMf[robot.frame_id(f)].translation.copy() for f in FEET}
    for attempt in range(1, MAX_ATTEMPTS + 1):
        content = _landed_on_the_ground(robot, _draw(rng, feet, steps))
        scenario = scenario_from_dict(content)
        motion = scenario.simulate(noisy=False)
        if approaches_limit(robot, motion):
            continue
        switches = sorted({e.time for e in scenario.events})
        if min(np.diff([0.0, *switches, scenario.duration])) < SHORTEST_PHASE:
            continue
        segments = true_segments(robot, scenario, motion, switches)
        if any(not s.moving for s in segments) or stance_drift(robot, motion, segments) > 1e-3:
            continue
        return ScheduledScenario(content, scenario, motion, switches, segments, attempt)
    raise RuntimeError(f"no acceptable stepping motion in {MAX_ATTEMPTS} draws")


def _landed_on_the_ground(robot: Robot, content: dict[str, Any]) -> dict[str, Any]:
    """``content`` with each ``land`` event (and all that follow it) moved to the first control
    step at which the simulated swing foot reaches the ground: the lowering's switch is
    continuous (:mod:`taskrec.control.schedule`), so the instant cannot be computed in advance.
    One simulation per step."""
    for index, event in enumerate(content["events"]):
        if "land" not in event:
            continue
        lowered = next(e["at"] for e in reversed(content["events"][:index]) if "gain" in e)
        before = [e for e in content["events"] if e["at"] < event["at"]]
        trial = {**content, "events": before, "duration": round(lowered + 1.5, 3)}
        motion = scenario_from_dict(trial).simulate(noisy=False)
        heights = frame_positions(robot, motion.q, [robot.frame_id(event["land"])])[:, 0, 2]
        below = np.flatnonzero((motion.t > lowered) & (heights <= 0.0))
        if len(below) == 0:
            continue
        planned = event["at"]
        shift = round(float(motion.t[below[0]]) - planned, 3)
        for later in content["events"]:
            if later["at"] >= planned:
                later["at"] = round(later["at"] + shift, 3)
        content["duration"] = round(content["duration"] + shift, 3)
    return content


def stance_drift(robot: Robot, motion: Motion, segments: list[TrueSegment]) -> float:
    """Largest distance [m] a foot moves while it is a contact, within one true segment."""
    ids = [robot.frame_id(f) for f in FEET]
    positions = frame_positions(robot, motion.q, ids)
    drift = 0.0
    for segment in segments:
        first, last = round(segment.start / motion.dt), round(segment.end / motion.dt)
        for foot in segment.contacts:
            path = positions[first : last + 1, FEET.index(foot)]
            drift = max(drift, float(np.linalg.norm(path - path[0], axis=1).max()))
    return drift


def _draw(
    rng: np.random.Generator, feet: dict[str, np.ndarray], steps: int | None = None
) -> dict[str, Any]:
    """Stack-file content of a random stepping schedule of ``steps`` steps (drawn when None);
    ``feet``: their initial positions."""
    where = {f: p.copy() for f, p in feet.items()}
    swing = FEET[int(rng.integers(2))]
    events: list[dict[str, Any]] = []
    time = 0.0
    for _ in range(int(rng.integers(1, 4)) if steps is None else steps):
        support = FEET[1 - FEET.index(swing)]
        step, time = _step(rng, swing, support, where, time)
        events += step
        swing = support
    middle = (where[FEET[0]][:2] + where[FEET[1]][:2]) / 2
    events.append({"at": time, "set": "balance", "target": _rounded(middle)})
    first = events.pop(0)  # the first shift is the CoM task's own target at t = 0
    tasks = [
        {"name": "balance", "kind": "com", "dims": [0, 1], "gain": 5.0, "target": first["target"]},
        {"name": "torso", "kind": "orientation", "frames": ["torso"], "gain": 5.0},
    ]
    return {
        "robot": "talos",
        "posture": "half_sitting",
        "dt": DT,
        "duration": round(time + SETTLE_TIME, 3),
        "contacts": list(FEET),
        "tasks": tasks,
        "events": events,
    }


def _step(
    rng: np.random.Generator,
    swing: str,
    support: str,
    where: dict[str, np.ndarray],
    time: float,
) -> tuple[list[dict[str, Any]], float]:
    """The events of one step of ``swing`` from ``time`` [s] (module doc), ``where`` updated to
    where it lands; returns them and the time of the landing."""
    inward = np.sign(where[swing][1] - where[support][1]) * SUPPORT_MARGIN
    over = where[support][:2] + np.array([0.0, inward])
    dx, dy, h = rng.uniform(0.05, 0.15), rng.uniform(-0.02, 0.02), rng.uniform(0.03, 0.06)
    gain = round(float(rng.uniform(6.0, 10.0)), 2)
    lift = round(time + SHIFT_TIME, 3)
    lower = round(lift + RISE_TIME, 3)
    # The controller is discrete (e_{k+1} = (1 - λΔt) e_k, the task exact below the contacts):
    # the rise reaches ``height``, and the lowering towards ``-LAND_DEPTH`` crosses the ground
    # after ``steps`` control steps, where the foot lands.
    height = h * (1.0 - (1.0 - gain * DT) ** round(RISE_TIME / DT))
    down_gain = round(float(rng.uniform(*LOWER_GAIN)), 2)
    ratio = LAND_DEPTH / (height + LAND_DEPTH)
    steps = math.ceil(math.log(ratio) / math.log(1.0 - down_gain * DT))
    land = round(lower + steps * DT, 3)
    name = f"swing:{swing}"
    target = where[swing] + np.array([dx, dy, h])
    events = [
        {"at": time, "set": "balance", "target": _rounded(over)},
        {"at": lift, "lift": swing},
        {"at": lift, "push": _swing_task(name, swing, gain, target), "priority": 1},
        {"at": lift, "push": _hold_task(f"{name}:orientation", swing), "priority": 2},
        {
            "at": lower,
            "set": name,
            "target": _rounded(np.array([target[0], target[1], -LAND_DEPTH])),
            "gain": down_gain,
        },
        {"at": land, "remove": name},
        {"at": land, "remove": f"{name}:orientation"},
        {"at": land, "land": swing},
    ]
    where[swing] = where[swing] + np.array([dx, dy, 0.0])
    return events, land


def _swing_task(name: str, foot: str, gain: float, target: np.ndarray) -> dict[str, Any]:
    return {
        "name": name,
        "kind": "position",
        "frames": [foot],
        "gain": gain,
        "target": _rounded(target),
    }


def _hold_task(name: str, foot: str) -> dict[str, Any]:
    return {
        "name": name,
        "kind": "orientation",
        "frames": [foot],
        "gain": 5.0,
        "offset": [0.0, 0.0, 0.0],
    }


def _rounded(values: np.ndarray) -> list[float]:
    return [round(float(v), 5) for v in values]
