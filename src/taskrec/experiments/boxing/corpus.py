"""Drawing boxing sequences: a seeded punch chain and phase lengths turned into a scheduled stack
file (one ``set`` event per phase) with its ground-truth phases."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from taskrec.control.stackfile import scenario_from_dict
from taskrec.errors import TaskrecError
from taskrec.experiments.boxing.punches import (
    GAZE_POINT,
    GUARD,
    GUARD_GAIN,
    GUARD_OFFSET,
    PUNCH_GAIN,
    PUNCH_HAND,
    PUNCH_OFFSET,
    PUNCHES,
    BoxingSettings,
)
from taskrec.motion import Motion
from taskrec.robot import Robot
from taskrec.robots import load_robot


@dataclass(frozen=True)
class Phase:
    """One phase of a boxing sequence: one stack instance.

    Attributes:
        label: ``jab``, ``cross``, ``hook``, ``uppercut`` or ``guard``.
        state: The stack instance: the punch, ``guard:<punch>`` for a return, ``guard:start``.
        start: Start time [s] (the event's instant; 0 for the first phase).
        end: End time [s] (the next phase's start, or the motion's end).
        hand: Frame re-targeted at the start (``both`` for the first phase).
        target: The moved hand's new target [m], world frame, shape ``(3,)`` (the left hand's
            for the first phase).
    """

    label: str
    state: str
    start: float
    end: float
    hand: str
    target: tuple[float, float, float]


@dataclass
class BoxingSequence:
    """A generated sequence: its stack file and its ground-truth phases.

    Attributes:
        stack: Stack-file content (:func:`taskrec.control.stackfile.scenario_from_dict`), with
            events.
        phases: Phases in time order, contiguous, covering ``[0, duration]``.
        seed: Seed of the sequence's own random generator.
    """

    stack: dict[str, Any]
    phases: list[Phase]
    seed: int = 0

    @property
    def labels(self) -> list[str]:
        """Phase labels in time order."""
        return [p.label for p in self.phases]

    @property
    def states(self) -> list[str]:
        """Phase states (stack instances) in time order."""
        return [p.state for p in self.phases]

    @property
    def duration(self) -> float:
        """Length of the motion [s]."""
        return float(self.stack["duration"])

    def simulate(self, noisy: bool = True) -> tuple[Robot, Motion, list[str]]:
        """Run the stack file: the robot, the motion (with its encoder noise unless
        ``noisy=False``) and the contact frames."""
        scenario = scenario_from_dict(self.stack)
        return scenario.robot, scenario.simulate(noisy), list(scenario.contacts)


def guard_points(robot: Robot) -> dict[str, np.ndarray]:
    """Each hand's guard point [m], world frame, shape ``(3,)``: its position in the
    half-sitting posture plus ``GUARD_OFFSET``."""
    data = robot.compute_kinematics(robot.posture("half_sitting"), robot.model.createData())
    return {
        hand: data.oMf[robot.frame_id(hand)].translation + np.asarray(offset)
        for hand, offset in GUARD_OFFSET.items()
    }


def boxing_sequence(
    seed: int, settings: BoxingSettings | None = None, robot: Robot | None = None
) -> BoxingSequence:
    """Draw one boxing sequence.

    Args:
        seed: Seed of the sequence's random generator (same seed, same sequence).
        settings: :class:`BoxingSettings`.
        robot: Talos (loaded when None).

    Returns:
        The stack file (guard phase, then ``settings.punches`` punch / guard pairs) and its
        phases.
    """
    settings = settings or BoxingSettings()
    settings.check()
    robot = robot or load_robot("talos")
    rng = np.random.default_rng(seed)
    guard = guard_points(robot)
    punches = _draw_punches(rng, settings)
    low, high = settings.phase_range
    lengths = rng.uniform(low, high, size=1 + 2 * len(punches))
    jitter = rng.uniform(-settings.jitter, settings.jitter, size=(len(punches), 3))
    dt = settings.dt
    times = np.round(np.round(np.concatenate([[0.0], np.cumsum(lengths)]) / dt) * dt, 9)
    phases, events = _phases_and_events(punches, times, guard, jitter)
    stack = _stack_file(settings, guard, float(times[-1]), events)
    if settings.sigma > 0:
        stack["noise"] = {"joints": float(settings.sigma), "free_flyer": 0.0, "seed": int(seed)}
    return BoxingSequence(stack, phases, int(seed))


def _draw_punches(rng: np.random.Generator, settings: BoxingSettings) -> list[str]:
    """``settings.punches`` punch types drawn along the Markov chain of ``settings``."""
    start = np.asarray(settings.start, float)
    matrix = np.asarray(settings.transitions, float)
    punches: list[str] = []
    for _ in range(settings.punches):
        probs = start if not punches else matrix[PUNCHES.index(punches[-1])]
        punches.append(PUNCHES[int(rng.choice(len(PUNCHES), p=probs))])
    return punches


def _phases_and_events(
    punches: list[str],
    times: np.ndarray,
    guard: dict[str, np.ndarray],
    jitter: np.ndarray,
) -> tuple[list[Phase], list[dict[str, Any]]]:
    """The phases and the stack file's ``set`` events of a punch sequence.

    ``times``: phase boundaries [s], shape ``(2 len(punches) + 2,)`` from 0 to the duration;
    ``guard``: each hand's guard point [m]; ``jitter``: each punch's target jitter [m],
    ``(len(punches), 3)``.
    """
    left = _point(guard["left_hand"])
    phases = [Phase(GUARD, f"{GUARD}:start", 0.0, float(times[1]), "both", left)]
    events: list[dict[str, Any]] = []
    for k, punch in enumerate(punches):
        hand = PUNCH_HAND[punch]
        target = guard[hand] + np.asarray(PUNCH_OFFSET[punch]) + jitter[k]
        hit, back = float(times[1 + 2 * k]), float(times[2 + 2 * k])
        events.append(_set(hit, hand, target, PUNCH_GAIN[punch]))
        events.append(_set(back, hand, guard[hand], GUARD_GAIN))
        phases.append(Phase(punch, punch, hit, back, hand, _point(target)))
        end = float(times[3 + 2 * k])
        phases.append(Phase(GUARD, f"{GUARD}:{punch}", back, end, hand, _point(guard[hand])))
    return phases, events


def _stack_file(
    settings: BoxingSettings,
    guard: dict[str, np.ndarray],
    duration: float,
    events: list[dict[str, Any]],
) -> dict[str, Any]:
    """The stack-file content: torso upright, both hands at their guard ``guard`` [m], CoM xy
    hold and gaze at the opponent, for ``duration`` [s], re-targeted by ``events``."""
    return {
        "robot": "talos",
        "posture": "half_sitting",
        "dt": settings.dt,
        "duration": duration,
        "contacts": ["left_foot", "right_foot"],
        "transition": settings.transition,
        "tasks": [
            {"name": "torso_upright", "kind": "orientation", "frames": ["torso"], "gain": 5.0},
            *(
                {
                    "name": hand,  # the task is named after its frame
                    "kind": "position",
                    "frames": [hand],
                    "gain": GUARD_GAIN,
                    "target": [float(v) for v in guard[hand]],
                }
                for hand in ("left_hand", "right_hand")
            ),
            {"name": "balance", "kind": "com", "dims": [0, 1], "gain": 5.0},
            {
                "name": "look",
                "kind": "gaze",
                "frames": ["head"],
                "gain": 3.0,
                "point": list(GAZE_POINT),
            },
        ],
        "events": events,
    }


def boxing_corpus(
    count: int, seed: int = 0, settings: BoxingSettings | None = None
) -> list[BoxingSequence]:
    """``count`` sequences; sequence ``i`` is drawn with seed ``[seed, i]`` (reproducible, and
    independent of ``count``)."""
    if count < 1:
        raise TaskrecError(f"a boxing corpus needs at least one sequence, got {count}")
    robot = load_robot("talos")
    seeds = np.random.SeedSequence(seed).spawn(count)
    return [boxing_sequence(int(s.generate_state(1)[0]), settings, robot) for s in seeds]


def _set(time: float, hand: str, target: np.ndarray, gain: float) -> dict[str, Any]:
    """A stack-file event re-targeting ``hand`` at ``time`` [s] to ``target`` [m]."""
    return {"at": time, "set": hand, "target": [float(v) for v in target], "gain": gain}


def _point(value: np.ndarray) -> tuple[float, float, float]:
    """``value`` ``(3,)`` as a tuple of floats."""
    return (float(value[0]), float(value[1]), float(value[2]))
