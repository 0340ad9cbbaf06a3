"""The boxing corpus's punches and guard (targets, gains, Markov chain) and how sequences are
drawn (:class:`BoxingSettings`); the phase labels and states."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from taskrec.errors import TaskrecError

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
    """Refuse a probability matrix (rows: from, ``n`` columns) that is not row-stochastic."""
    if matrix.ndim != 2 or matrix.shape[1] != n or (name != "start" and matrix.shape[0] != n):
        raise TaskrecError(f"{name} must have {n} columns (one per punch type)")
    if np.any(matrix < 0) or not np.allclose(matrix.sum(axis=1), 1.0):
        raise TaskrecError(f"{name}: probabilities must be >= 0 and each row must sum to 1")


def label_of(state: str) -> str:
    """The phase label of a stack-instance state (``guard:jab`` → ``guard``)."""
    return state.split(":", 1)[0]
