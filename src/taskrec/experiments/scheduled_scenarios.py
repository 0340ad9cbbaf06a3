"""Random scheduled motions on Talos, with the truth a segmentation is judged against.

A drawn motion keeps both feet fixed, the torso upright and the CoM over the feet (holds), and
drives the hands and the gaze through a schedule: at ``t = 0`` one or two hands start reaching
(targets 8–20 cm from the hand's start, mostly forward, outward and up; gains in [2, 8] s⁻¹);
then 2–4 events, 0.6–1.0 s apart, each re-target a hand (at least 8 cm from its previous
target, sometimes with a new gain), push a hand task, or push a gaze task at a point 0.15–0.4
rad to a side. Every event changes what moves, so every switch is observable in
principle. Draws that come within 1 cm of a joint limit (a limit is a constraint of its own,
which makes a switch no task made) or let a foot drift by more than 1 mm are rejected.

The truth of a segment is its stack: the tasks in the controller then. A task *moves* in a
segment when it has somewhere to go and goes: its error at the start of the segment (after the
switch's settling time), the distance to its target, and the error's RMS distance from that
first value, its travel, both exceed :data:`MOVING`. One whose travel or distance to target is
below :data:`STILL` does not move: still, or a hold that other tasks disturb and that pulls
its feature back to where it started (the recognizer reports it as a hold). In between, it is
counted neither way (a judge cannot ask a recognizer to see or not see a 0.3 mm drift).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from taskrec.control.schedule import Timeline
from taskrec.control.simulate import task_errors
from taskrec.control.stackfile import Scenario, scenario_from_dict
from taskrec.experiments.scenario_checks import LIMIT_MARGIN, contact_drift
from taskrec.motion import Motion
from taskrec.robot import Robot, limit_margin

CONTACTS = ("left_foot", "right_foot")
DT = 0.005
#: Gap between events [s].
EVENT_GAP = (0.6, 1.0)
#: Number of events after the start.
EVENT_COUNT = (2, 4)
#: Hand offsets [m] and gains [1/s].
OFFSET_RANGE = (0.08, 0.20)
GAIN_RANGE = (2.0, 8.0)
#: Smallest distance between a hand's successive targets [m].
MIN_STEP = 0.08
#: Travel and distance to target above which a task moves in a segment, and either below
#: which it does not [m, rad] (module doc).
MOVING = 1e-3
STILL = 1e-4
#: Time after a switch that the truth ignores (the continuous switch settles) [s].
SETTLE = 0.15
MAX_ATTEMPTS = 100
_HANDS = ("left_hand", "right_hand")
#: Reaching directions are biased forward (+x), outward and up (+z), where Talos's arms have
#: room; targets are offsets from the hand's initial position, so a hand stays near its start.
_DIRECTION_MEAN = {
    "left_hand": np.array([0.6, 0.25, 0.3]),
    "right_hand": np.array([0.6, -0.25, 0.3]),
}
_DIRECTION_SPREAD = 0.35


@dataclass
class TrueSegment:
    """One segment of a drawn motion: ``start``/``end`` [s], the keys (kind:frame) of the tasks
    that move, are still, or are ambiguous in it, and the frames in contact."""

    start: float
    end: float
    moving: list[str]
    still: list[str]
    ambiguous: list[str]
    contacts: list[str] = field(default_factory=list)


@dataclass
class ScheduledScenario:
    """A drawn scheduled motion: its stack file, simulation and truth."""

    content: dict[str, Any]
    scenario: Scenario
    motion: Motion
    switches: list[float]
    segments: list[TrueSegment]
    attempts: int


def task_key(entry: dict[str, Any]) -> str:
    """``kind:frames`` (with ``[dims]`` for position-like kinds), as the recognizer names
    candidates of the default library (e.g. ``position:left_hand``)."""
    kind = entry["kind"]
    frames = ",".join(entry.get("frames", []))
    key = f"{kind}:{frames}" if frames else kind
    if kind == "com":
        key += "[" + "".join(str(d) for d in entry.get("dims", [0, 1, 2])) + "]"
    return key


def random_scheduled(robot: Robot, rng: np.random.Generator) -> ScheduledScenario:
    """Draw an accepted scheduled motion (see the module doc)."""
    data = robot.compute_kinematics(robot.posture("half_sitting"), robot.model.createData())
    start = {h: data.oMf[robot.frame_id(h)].translation.copy() for h in _HANDS}
    for attempt in range(1, MAX_ATTEMPTS + 1):
        content = _draw(rng, start)
        scenario = scenario_from_dict(content)
        motion = scenario.simulate(noisy=False)
        if approaches_limit(robot, motion):
            continue
        errors = task_errors(robot, motion, scenario.stack)
        if contact_drift(errors, len(CONTACTS), scenario.stack) > 1e-3:
            continue
        switches = sorted({e.time for e in scenario.events})
        segments = true_segments(robot, scenario, motion, switches)
        if any(not s.moving for s in segments):
            continue  # a segment where nothing moves cannot show its stack
        return ScheduledScenario(content, scenario, motion, switches, segments, attempt)
    raise RuntimeError(f"no acceptable scheduled motion in {MAX_ATTEMPTS} draws")


def approaches_limit(robot: Robot, motion: Motion, margin: float = LIMIT_MARGIN) -> bool:
    """True when a joint that does not start on a limit comes within ``margin`` [rad, m] of one
    (a joint resting on a limit at the start, like Talos's grippers, may leave it)."""
    return limit_margin(robot.model, motion.q) < margin


def _offset(rng: np.random.Generator, hand: str) -> np.ndarray:
    direction = rng.normal(_DIRECTION_MEAN[hand], _DIRECTION_SPREAD)
    direction /= np.linalg.norm(direction)
    return direction * rng.uniform(*OFFSET_RANGE)


class _Targets:
    """Successive targets [m] of each hand: offsets from its initial position (``start``), each
    at least :data:`MIN_STEP` from the hand's previous target, so that the change shows."""

    def __init__(self, rng: np.random.Generator, start: dict[str, np.ndarray]) -> None:
        self.rng = rng
        self.start = start
        self.last = {hand: start[hand] for hand in _HANDS}

    def next(self, hand: str) -> list[float]:
        """A new target of ``hand``, rounded to 0.1 mm."""
        while True:
            point = self.start[hand] + _offset(self.rng, hand)
            if np.linalg.norm(point - self.last[hand]) >= MIN_STEP:
                self.last[hand] = point
                return list(point.round(4).tolist())


def _gain(rng: np.random.Generator) -> float:
    """A gain [1/s] uniform in :data:`GAIN_RANGE`, rounded to 0.01."""
    return round(float(rng.uniform(*GAIN_RANGE)), 2)


def _hand_task(hand: str, gain: float, target: list[float]) -> dict[str, Any]:
    """The stack-file entry of a hand's position task."""
    return {"name": hand, "kind": "position", "frames": [hand], "gain": gain, "target": target}


def _gaze_event(rng: np.random.Generator, time: float) -> dict[str, Any]:
    """An event at ``time`` [s] pushing a gaze at a point 2 m ahead, to a random side."""
    side = float(rng.choice([-1.0, 1.0]))
    point = [2.0, side * float(rng.uniform(0.3, 0.8)), float(rng.uniform(0.8, 1.6))]
    look = {
        "name": "look",
        "kind": "gaze",
        "frames": ["head"],
        "gain": _gain(rng),
        "point": [round(x, 3) for x in point],
    }
    return {"at": time, "push": look}


def _hand_event(
    rng: np.random.Generator, time: float, targets: _Targets, active: set[str]
) -> dict[str, Any]:
    """An event at ``time`` [s] for a random hand: push its task when it has none (``active``
    gains it), else re-target it, with a new gain half of the time."""
    hand = _HANDS[int(rng.integers(2))]
    if hand not in active:
        active.add(hand)
        return {"at": time, "push": _hand_task(hand, _gain(rng), targets.next(hand))}
    event: dict[str, Any] = {"at": time, "set": hand, "target": targets.next(hand)}
    if rng.random() < 0.5:
        event["gain"] = _gain(rng)
    return event


def _events(
    rng: np.random.Generator, targets: _Targets, active: set[str]
) -> tuple[list[dict[str, Any]], float]:
    """The schedule's events (module doc) and the time of the last one [s]; at most one
    pushes a gaze."""
    events: list[dict[str, Any]] = []
    time = 0.0
    gaze = False
    for _ in range(int(rng.integers(EVENT_COUNT[0], EVENT_COUNT[1] + 1))):
        time = round(time + float(rng.uniform(*EVENT_GAP)), 3)
        roll = rng.random()
        if not gaze and roll < 0.2:
            events.append(_gaze_event(rng, time))
            gaze = True
        else:
            events.append(_hand_event(rng, time, targets, active))
    return events, time


def _draw(rng: np.random.Generator, start: dict[str, np.ndarray]) -> dict[str, Any]:
    """Stack-file content of a random schedule; ``start``: each hand's initial position [m]."""
    targets = _Targets(rng, start)
    first = [h for h in _HANDS if rng.random() < 0.6] or [_HANDS[int(rng.integers(2))]]
    tasks: list[dict[str, Any]] = [
        {"name": "torso", "kind": "orientation", "frames": ["torso"], "gain": 5.0},
    ]
    tasks += [_hand_task(hand, _gain(rng), targets.next(hand)) for hand in first]
    tasks.append({"name": "balance", "kind": "com", "dims": [0, 1], "gain": 5.0})
    events, time = _events(rng, targets, set(first))
    return {
        "robot": "talos",
        "posture": "half_sitting",
        "dt": DT,
        "duration": round(time + float(rng.uniform(*EVENT_GAP)), 3),
        "contacts": list(CONTACTS),
        "tasks": tasks,
        "events": events,
    }


def true_segments(
    robot: Robot, scenario: Scenario, motion: Motion, switches: list[float]
) -> list[TrueSegment]:
    """The true segments of a scheduled motion (see the module doc) between ``switches`` [s]."""
    bounds = [0.0, *switches, float(motion.t[-1])]
    timeline = Timeline(robot, scenario.stack, scenario.events, scenario.q0, scenario.transition)
    data = robot.model.createData()
    segments = []
    for start, end in itertools.pairwise(bounds):
        first = round(start / motion.dt)
        last = round(end / motion.dt)
        robot.compute_kinematics(motion.q[first], data)
        for event in timeline.due(start, motion.dt):
            timeline.apply_event(event, data)
        begin = first + (round(SETTLE / motion.dt) if first > 0 else 0)
        piece = Motion(
            motion.t[begin : last + 1],
            motion.q[begin : last + 1],
            motion.robot,
            list(motion.joint_names),
        )
        errors = task_errors(robot, piece, timeline.stack)
        moving, still, ambiguous = [], [], []
        for task in timeline.stack.tasks[timeline.contacts :]:
            error = errors[task.name]
            # As the recognizer measures a feature's travel: RMS distance from its first value.
            travel = float(np.sqrt(np.mean(np.sum((error - error[0]) ** 2, axis=1))))
            distance = float(np.linalg.norm(error[0]))  # to the target
            key = task_key(task.spec())
            if min(travel, distance) > MOVING:
                moving.append(key)
            elif min(travel, distance) < STILL:
                still.append(key)
            else:
                ambiguous.append(key)
        held = timeline.stack.tasks[: timeline.contacts]
        contacts = [t.name.removeprefix("contact:") for t in held]
        segments.append(TrueSegment(start, end, moving, still, ambiguous, contacts))
    return segments
