"""A generated boxing corpus: random punch sequences on Talos, as scheduled stack files.

Each sequence (section V.B and Fig. 10 of the paper: a long motion as a sequence of stack
instances) starts with both hands raised to a guard, then alternates a punch and a return to
the guard. Every phase is one stack instance: the stack is the same throughout (torso upright
hold, both hands' position tasks, CoM xy hold, gaze at the opponent), and a phase starts by
re-targeting (``set``) one hand:

==========  =====  ===============================================  ==========
punch       hand   nominal target minus guard [m] (world x, y, z)   gain [1/s]
==========  =====  ===============================================  ==========
jab         left   (0.2, 0.0, 0.08): straight forward and up a bit  9
cross       right  (0.2, 0.0, 0.08): straight forward and up a bit  9
hook        left   (0.12, -0.12, 0.15): forward, inward and up      8
uppercut    right  (0.1, 0.0, 0.2): upward and forward              8
==========  =====  ===============================================  ==========

x points forward (towards the opponent), y to the robot's left, z up, in the world frame. The
guard is each hand at ``GUARD_OFFSET`` from its position in the half-sitting posture; a return
to the guard re-targets the punching hand to its guard point (an absolute target, so that
nothing drifts along a sequence) with gain ``GUARD_GAIN``. The offsets keep Talos inside its
joint limits with every jitter (see :func:`taskrec.robots.limit_margin`): the torso pitch
saturates first, as the hips flex to keep the CoM over the feet while the torso stays
upright, and most for a straight punch aimed low and outward (a jab at (0.2, 0.08, 0.0) from
the guard reaches it).

Punch types follow a Markov chain (``PUNCH_START``, ``PUNCH_TRANSITIONS``); each phase lasts a
random time in ``phase_range`` seconds, and each punch's target is its nominal offset plus a
uniform jitter of ``± jitter`` m per axis. All randomness comes from one seeded generator, so a
seed gives the same corpus.

Each phase has a **label** (``jab``, ``cross``, ``hook``, ``uppercut``, ``guard``) and a
**state**, the stack instance it is: a punch's state is its label; a return to the guard is
``guard:<punch>`` (the hand it moves back and where from depend on the punch) and the first
phase, both hands going to the guard, is ``guard:start``. :func:`label_of` maps a state to its
label. Keeping the returns apart keeps each state's emission unimodal, and lets the chain over
states carry the punch-to-punch transitions (punch → its return → next punch).

Labelling (:func:`boxing_accuracy`): each sequence is simulated, segmented
(:func:`taskrec.segmentation.segment`), each segment described by where its recognized stack
takes both hands (:func:`taskrec.transitions.segment_descriptors`, ``FEATURES``) and given the
state of the true phase it overlaps most; a :class:`taskrec.transitions.TransitionModel` trained
on some sequences labels the segments of the others by Viterbi decoding.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from taskrec.control.stackfile import scenario_from_dict
from taskrec.errors import TaskrecError
from taskrec.motion import Motion
from taskrec.robot import Robot
from taskrec.robots import load_robot
from taskrec.sequence.segmentation import Segment, segment
from taskrec.sequence.transitions import (
    DEFAULT_OUTLIER,
    DEFAULT_PRIOR,
    TransitionModel,
    align_states,
    segment_descriptors,
    time_accuracy,
)

#: Punch types, in the order of the rows and columns of ``PUNCH_TRANSITIONS``.
PUNCHES: tuple[str, ...] = ("jab", "cross", "hook", "uppercut")
#: Label of every return to the guard (and of the first phase).
GUARD = "guard"
#: Every phase label.
LABELS: tuple[str, ...] = (*PUNCHES, GUARD)
#: Hand frame each punch moves.
PUNCH_HAND: dict[str, str] = {
    "jab": "left_hand",
    "cross": "right_hand",
    "hook": "left_hand",
    "uppercut": "right_hand",
}
#: Nominal punch target minus the hand's guard point [m], world frame (x forward, z up).
PUNCH_OFFSET: dict[str, tuple[float, float, float]] = {
    "jab": (0.2, 0.0, 0.08),
    "cross": (0.2, 0.0, 0.08),
    "hook": (0.12, -0.12, 0.15),
    "uppercut": (0.1, 0.0, 0.2),
}
#: Gain [1/s] of the hand's position task during each punch.
PUNCH_GAIN: dict[str, float] = {"jab": 9.0, "cross": 9.0, "hook": 8.0, "uppercut": 8.0}
#: Guard point of each hand minus its position in the half-sitting posture [m], world frame.
GUARD_OFFSET: dict[str, tuple[float, float, float]] = {
    "left_hand": (0.15, 0.05, 0.15),
    "right_hand": (0.15, -0.05, 0.15),
}
#: Gain [1/s] of the hands' position tasks in the guard and on the way back to it.
GUARD_GAIN = 6.0
#: Probability of the first punch, in the order of ``PUNCHES``.
PUNCH_START: tuple[float, ...] = (0.6, 0.2, 0.1, 0.1)
#: ``PUNCH_TRANSITIONS[i][j]``: probability that punch ``PUNCHES[j]`` follows ``PUNCHES[i]``
#: (rows sum to 1): a jab is mostly followed by a cross (the one-two), a cross by a hook, a hook
#: by an uppercut, an uppercut by a jab.
PUNCH_TRANSITIONS: tuple[tuple[float, ...], ...] = (
    (0.2, 0.5, 0.2, 0.1),
    (0.2, 0.1, 0.5, 0.2),
    (0.2, 0.2, 0.1, 0.5),
    (0.5, 0.2, 0.2, 0.1),
)
#: Gazed point [m], world frame: the opponent's head.
GAZE_POINT = (2.0, 0.0, 1.4)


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
        stack: Stack-file content (:func:`taskrec.stackfile.scenario_from_dict`), with events.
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


@dataclass(frozen=True)
class BoxingSettings:
    """How sequences are drawn.

    Attributes:
        punches: Number of punches per sequence (each followed by a return to the guard).
        phase_range: Shortest and longest phase [s]; each phase's length is uniform in it.
        jitter: Half-width [m] of the uniform jitter added per axis to each punch's target.
        dt: Control period [s] of the stack files.
        sigma: Encoder noise [rad] of the stack files (0: noise-free).
        transition: Time constant [s] of the continuous switch at each event.
        start: Probability of each first punch (order of ``PUNCHES``).
        transitions: Punch-to-punch transition matrix (rows: from, columns: to).
    """

    punches: int = 4
    phase_range: tuple[float, float] = (0.5, 0.8)
    jitter: float = 0.03
    dt: float = 0.01
    sigma: float = 0.0
    transition: float = 0.02
    start: tuple[float, ...] = PUNCH_START
    transitions: tuple[tuple[float, ...], ...] = PUNCH_TRANSITIONS

    def check(self) -> None:
        """Refuse settings that cannot give a sequence, with a one-line error."""
        if self.punches < 1:
            raise TaskrecError(f"a boxing sequence needs at least one punch, got {self.punches}")
        low, high = self.phase_range
        if not (0 < low <= high):
            raise TaskrecError(f"phase_range must be 0 < shortest <= longest, got {low}, {high}")
        if self.jitter < 0 or self.sigma < 0 or self.dt <= 0:
            raise TaskrecError("jitter and sigma must be >= 0 and dt > 0")
        _check_stochastic(np.asarray(self.start, float)[None, :], "start", len(PUNCHES))
        _check_stochastic(np.asarray(self.transitions, float), "transitions", len(PUNCHES))


def _check_stochastic(matrix: np.ndarray, name: str, n: int) -> None:
    if matrix.ndim != 2 or matrix.shape[1] != n or (name != "start" and matrix.shape[0] != n):
        raise TaskrecError(f"{name} must have {n} columns (one per punch type)")
    if np.any(matrix < 0) or not np.allclose(matrix.sum(axis=1), 1.0):
        raise TaskrecError(f"{name}: probabilities must be >= 0 and each row must sum to 1")


def label_of(state: str) -> str:
    """The phase label of a stack-instance state (``guard:jab`` → ``guard``)."""
    return state.split(":", 1)[0]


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
    low, high = settings.phase_range
    start = np.asarray(settings.start, float)
    matrix = np.asarray(settings.transitions, float)

    punches: list[str] = []
    for _ in range(settings.punches):
        probs = start if not punches else matrix[PUNCHES.index(punches[-1])]
        punches.append(PUNCHES[int(rng.choice(len(PUNCHES), p=probs))])
    lengths = rng.uniform(low, high, size=1 + 2 * len(punches))
    jitter = rng.uniform(-settings.jitter, settings.jitter, size=(len(punches), 3))

    dt = settings.dt
    times = np.round(np.round(np.concatenate([[0.0], np.cumsum(lengths)]) / dt) * dt, 9)
    duration = float(times[-1])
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

    stack: dict[str, Any] = {
        "robot": "talos",
        "posture": "half_sitting",
        "dt": dt,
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
    if settings.sigma > 0:
        stack["noise"] = {"joints": float(settings.sigma), "free_flyer": 0.0, "seed": int(seed)}
    return BoxingSequence(stack, phases, int(seed))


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
    return {"at": time, "set": hand, "target": [float(v) for v in target], "gain": gain}


def _point(value: np.ndarray) -> tuple[float, float, float]:
    return (float(value[0]), float(value[1]), float(value[2]))


#: Frames whose displacement describes a segment (:func:`taskrec.transitions.segment_descriptors`).
DESCRIBED_FRAMES: tuple[str, ...] = ("left_hand", "right_hand")
#: Names of the descriptor's coordinates.
FEATURES: tuple[str, ...] = tuple(f"{f}.{a}" for f in DESCRIBED_FRAMES for a in "xyz")


@dataclass
class DescribedSequence:
    """A simulated, segmented and described boxing sequence.

    Attributes:
        sequence: The generated sequence.
        segments: Segments found by :func:`taskrec.segmentation.segment`.
        descriptors: Their descriptors, shape ``(len(segments), 6)`` [m] (``FEATURES``).
        states: Each segment's true state (largest time overlap).
        seconds: Time spent simulating, segmenting and describing [s].
    """

    sequence: BoxingSequence
    segments: list[Segment]
    descriptors: np.ndarray
    states: list[str]
    seconds: float = 0.0

    @property
    def phases(self) -> list[tuple[float, float, str]]:
        """True phases as ``(start, end, state)`` [s]."""
        return [(p.start, p.end, p.state) for p in self.sequence.phases]


def describe_sequence(sequence: BoxingSequence, noisy: bool = True) -> DescribedSequence:
    """Simulate ``sequence``, segment its motion (:func:`taskrec.segmentation.segment`, with
    the feet as contacts), describe each segment from its recognized stack and align the
    segments with the true phases."""
    began = time.perf_counter()
    robot, motion, contacts = sequence.simulate(noisy)
    result = segment(robot, motion, contacts=contacts)
    descriptors = segment_descriptors(robot, motion, result.segments, DESCRIBED_FRAMES)
    phases = [(p.start, p.end, p.state) for p in sequence.phases]
    states = align_states(result.segments, phases)
    return DescribedSequence(
        sequence, result.segments, descriptors, states, time.perf_counter() - began
    )


def train_model(
    described: list[DescribedSequence],
    prior: float = DEFAULT_PRIOR,
    outlier: float = DEFAULT_OUTLIER,
) -> TransitionModel:
    """A :class:`taskrec.transitions.TransitionModel` over the states of ``described``.

    Emissions are fitted on the segments' descriptors and aligned true states; start and
    transition probabilities are counted on the true phase sequences (on a sequence's aligned
    segment states instead when one of its phases has no segment of its own anywhere in the
    training set, which happens only where the segmentation missed switches). ``prior``:
    pseudo-count of the start and transition probabilities; ``outlier``: weight of each state's
    broad component.
    """
    if not described:
        raise TaskrecError("no training sequences (empty corpus)")
    known = {state for d in described for state in d.states}
    chains = [d.sequence.states if set(d.sequence.states) <= known else d.states for d in described]
    return TransitionModel.fit(
        [d.descriptors for d in described],
        [d.states for d in described],
        FEATURES,
        prior,
        outlier=outlier,
        chains=chains,
    )


def boxing_accuracy(
    n_train: int = 20,
    n_test: int = 10,
    sigma: float = 0.0,
    seed: int = 0,
    settings: BoxingSettings | None = None,
    outlier: float = DEFAULT_OUTLIER,
) -> dict[str, Any]:
    """Train the transition model on generated sequences and label held-out ones.

    Sequences ``0 .. n_train - 1`` of :func:`boxing_corpus` (``seed``) train, the next
    ``n_test`` are held out. Each is simulated with encoder noise ``sigma`` [rad], segmented,
    described, and its segments aligned with the true phases (:func:`describe_sequence`).

    Args:
        n_train: Training sequences (>= 1).
        n_test: Held-out sequences (>= 1).
        sigma: Encoder noise [rad] (replaces ``settings.sigma``).
        seed: Corpus seed.
        settings: How sequences are drawn (:class:`BoxingSettings`).
        outlier: Weight of each state's broad emission component (0: one Gaussian per state).

    Returns:
        ``accuracy`` (share of held-out segments whose Viterbi label is their true label),
        ``accuracy_no_transitions`` (each segment labelled alone,
        :meth:`taskrec.transitions.TransitionModel.classify`), the same for states
        (``state_accuracy``, ``state_accuracy_no_transitions``: the punch a guard returns from
        must be right too), ``time_accuracy`` and ``time_accuracy_no_transitions`` (share of
        the held-out time labelled right, which also counts segmentation errors), ``segments``
        and ``phases`` (held-out counts: equal when the segmentation found every switch and no
        other), ``seconds`` (wall time), the corpus sizes and settings, ``mistakes`` (each
        held-out segment mislabelled with or without transitions: sequence index in the corpus,
        start and end [s], true state, both predictions, recognized moving tasks) and ``model``
        (the trained model as a dict).
    """
    if n_train < 1 or n_test < 1:
        raise TaskrecError(
            f"need at least one training and one test sequence ({n_train}, {n_test})"
        )
    began = time.perf_counter()
    settings = replace(settings or BoxingSettings(), sigma=float(sigma))
    corpus = boxing_corpus(n_train + n_test, seed, settings)
    described = [describe_sequence(s) for s in corpus]
    train, test = described[:n_train], described[n_train:]
    model = train_model(train, outlier=outlier)
    known = set(model.states)
    counts = {"hmm": [0, 0, 0.0], "alone": [0, 0, 0.0]}  # labels right, states right, time
    total_time = 0.0
    n_segments = 0
    unseen = 0
    mistakes: list[dict[str, Any]] = []
    for index, item in enumerate(test):
        unseen += sum(s not in known for s in item.states)
        predictions = {
            "hmm": model.predict(item.descriptors),
            "alone": model.classify(item.descriptors),
        }
        n_segments += len(item.states)
        for seg, truth, hmm, alone in zip(
            item.segments, item.states, predictions["hmm"], predictions["alone"], strict=True
        ):
            if label_of(hmm) != label_of(truth) or label_of(alone) != label_of(truth):
                mistakes.append(
                    {
                        "sequence": n_train + index,
                        "start": seg.start,
                        "end": seg.end,
                        "state": truth,
                        "hmm": hmm,
                        "alone": alone,
                        "tasks": [t.name for t in seg.result.moving],
                    }
                )
        truth_phases = [(a, b, label_of(s)) for a, b, s in item.phases]
        for key, predicted in predictions.items():
            counts[key][0] += sum(
                label_of(p) == label_of(t) for p, t in zip(predicted, item.states, strict=True)
            )
            counts[key][1] += sum(p == t for p, t in zip(predicted, item.states, strict=True))
            right, _ = time_accuracy(item.segments, [label_of(p) for p in predicted], truth_phases)
            counts[key][2] += right
        total_time += sum(seg.end - seg.start for seg in item.segments)
    return {
        "accuracy": counts["hmm"][0] / n_segments,
        "accuracy_no_transitions": counts["alone"][0] / n_segments,
        "state_accuracy": counts["hmm"][1] / n_segments,
        "state_accuracy_no_transitions": counts["alone"][1] / n_segments,
        "time_accuracy": counts["hmm"][2] / total_time,
        "time_accuracy_no_transitions": counts["alone"][2] / total_time,
        "segments": n_segments,
        "phases": sum(len(item.sequence.phases) for item in test),
        "unseen_states": unseen,
        "n_train": n_train,
        "n_test": n_test,
        "sigma": float(sigma),
        "seed": seed,
        "punches": settings.punches,
        "dt": settings.dt,
        "outlier": model.outlier,
        "seconds": time.perf_counter() - began,
        "mistakes": mistakes,
        "model": model.to_dict(),
    }
