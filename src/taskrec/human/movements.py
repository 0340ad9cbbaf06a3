"""Hand movements: a clip's hand paths cut into movements by a speed threshold with hysteresis.

From the hand's speed ``s(t)`` (central differences) and its noise floor ``f = 5 σ_s`` (``σ_s``
the speed noise that the position noise, estimated from the data's fourth differences, gives to
a central difference), a movement

* is *entered* at a speed peak above ``max(f, peak_share · S)``, with ``S`` the largest hand speed
  of the clip (both hands): a movement is significant relative to the clip's main movement;
* is *left*, on both sides of its peak, where the speed falls back to
  ``max(f, rest_share · s_peak)`` (10 % of the movement's own peak, the usual onset criterion
  of reaching studies), or at the speed valley shared with the next movement;
* merges with a neighbouring peak when the valley between them stays above
  ``valley_share`` (half) of the smaller peak: a curved movement's speed wobbles, two movements'
  speed dips.

A movement that reaches the first or last sample with the speed still above the threshold is
*truncated* (the clip cut the movement).

The speeds are those of the hand paths in the body frame (:attr:`~taskrec.human.paths.BodyPaths.
frame`: the pelvis frame of a motion of the human model, the pelvis's heading frame of a point
capture whose pelvis is mapped, :mod:`taskrec.human.capture`), so that a walking or turning body's
hands come back to rest between movements and the movements do not merge.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from taskrec.errors import TaskrecError
from taskrec.human.paths import BodyPaths, path_speed, speed_noise

#: How :func:`segment_hands` cuts movements, in words (for the report).
_METHOD = (
    "speed threshold with hysteresis: enter at a peak above max(noise floor, "
    "peak_share x the clip's largest hand speed), leave where the speed falls to "
    "max(noise floor, rest_share x the movement's peak) or at the valley shared with the "
    "next movement"
)


@dataclass(frozen=True)
class MovementSettings:
    """Thresholds of the hysteresis segmentation into hand movements (see the module doc).

    Attributes:
        peak_share: A movement's peak speed must exceed this share of the clip's largest hand
            speed.
        rest_share: A movement starts and ends where its speed falls to this share of its peak.
        valley_share: Two speed peaks belong to one movement when the valley between them stays
            above this share of the smaller one.
        noise_multiple: The noise floor is this many standard deviations of the speed noise.
    """

    peak_share: float = 0.25
    rest_share: float = 0.1
    valley_share: float = 0.5
    noise_multiple: float = 5.0

    def __post_init__(self) -> None:
        for name in ("peak_share", "rest_share", "valley_share"):
            value = getattr(self, name)
            if not 0.0 < value < 1.0:
                raise TaskrecError(f"segmentation '{name}' must lie in (0, 1), got {value!r}")
        if not self.noise_multiple >= 0:
            raise TaskrecError(
                f"segmentation 'noise_multiple' must be >= 0, got {self.noise_multiple!r}"
            )


@dataclass(frozen=True)
class Movement:
    """One hand movement (a segment of the clip).

    Attributes:
        hand: The hand's alias.
        start: Index of the first sample (the onset).
        stop: Index of the last sample (the end), inclusive.
        peak: Index of the largest speed.
        peak_speed: That speed [m/s].
        rest_speed: The speed threshold of its onset and end [m/s].
        truncated: True when the clip cuts the movement (its speed at a record end is above
            ``rest_speed``).
    """

    hand: str
    start: int
    stop: int
    peak: int
    peak_speed: float
    rest_speed: float
    truncated: bool

    @property
    def samples(self) -> slice:
        """The movement's samples, ``start`` to ``stop`` included, as a slice."""
        return slice(self.start, self.stop + 1)


@dataclass(frozen=True)
class MovementThresholds:
    """The thresholds :func:`segment_hands` used on a clip.

    Attributes:
        settings: The shares of the hysteresis.
        largest_hand_speed: The clip's largest hand speed ``S`` [m/s], both hands.
        entry_speed: The largest entry threshold, ``max(peak_share · S, noise floors)`` [m/s].
        noise_floor: Hand alias -> its noise floor ``f`` [m/s].
    """

    settings: MovementSettings
    largest_hand_speed: float
    entry_speed: float
    noise_floor: dict[str, float]

    def to_dict(self) -> dict[str, object]:
        """The thresholds as the report's JSON-ready ``segmentation`` entry."""
        settings = self.settings
        return {
            "method": _METHOD,
            "settings": {
                "peak_share": settings.peak_share,
                "rest_share": settings.rest_share,
                "valley_share": settings.valley_share,
                "noise_multiple": settings.noise_multiple,
            },
            "largest_hand_speed": self.largest_hand_speed,
            "entry_speed": self.entry_speed,
            "noise_floor": self.noise_floor,
        }


def _walk_to_rest(speed: np.ndarray, peak: int, step: int, rest: float, bound: int) -> int:
    """From ``peak``, step by ``step`` until the speed is at or below ``rest`` or ``bound``."""
    k = peak
    while k != bound and speed[k] > rest:
        k += step
    return k


def _valley(speed: np.ndarray, left: int, right: int) -> int:
    """Index of the lowest speed between two peaks (both included)."""
    return left + int(np.argmin(speed[left : right + 1]))


def _group_peaks(
    speed: np.ndarray, peaks: np.ndarray, valley_share: float
) -> list[tuple[list[int], int, int]]:
    """Peaks grouped into movements, each ``(peaks, left_bound, right_bound)``: consecutive
    peaks split where the speed between them dips to ``valley_share`` of the smaller one, at
    that valley."""
    groups: list[tuple[list[int], int, int]] = []
    current, left = [int(peaks[0])], 0
    for nxt in peaks[1:]:
        valley = _valley(speed, current[-1], int(nxt))
        if speed[valley] <= valley_share * min(speed[current[-1]], speed[nxt]):
            groups.append((current, left, valley))
            current, left = [int(nxt)], valley
        else:
            current.append(int(nxt))
    groups.append((current, left, len(speed) - 1))
    return groups


def movement_intervals(
    speed: np.ndarray, floor: float, entry: float, settings: MovementSettings
) -> list[tuple[int, int, int, float]]:
    """Movements of a speed profile ``(T,)``: ``(start, peak, stop, rest_speed)`` per movement.

    Args:
        speed: The hand's speed [m/s].
        floor: Noise floor [m/s]: no threshold is below it.
        entry: Speed a peak must exceed to start a movement [m/s].
        settings: The shares of the hysteresis.
    """
    from scipy.signal import find_peaks

    peaks, _ = find_peaks(speed, height=max(entry, floor))
    if peaks.size == 0:
        return []
    intervals = []
    for members, left, right in _group_peaks(speed, peaks, settings.valley_share):
        peak = max(members, key=lambda k: speed[k])
        rest = max(floor, settings.rest_share * float(speed[peak]))
        start = _walk_to_rest(speed, members[0], -1, rest, left)
        stop = _walk_to_rest(speed, members[-1], +1, rest, right)
        intervals.append((start, peak, stop, rest))
    return intervals


def segment_hands(
    paths: BodyPaths, settings: MovementSettings | None = None
) -> tuple[list[Movement], MovementThresholds]:
    """Cut both hands' paths into movements, sorted by start (then hand); also return the
    thresholds used (for the report)."""
    settings = settings or MovementSettings()
    speeds = {hand: path_speed(paths.t, path) for hand, path in paths.hands.items()}
    floors = {
        hand: settings.noise_multiple * speed_noise(paths.t, path)
        for hand, path in paths.hands.items()
    }
    largest = max(float(s.max()) for s in speeds.values())
    entry = settings.peak_share * largest
    movements = []
    last = len(paths.t) - 1
    for hand, speed in speeds.items():
        for start, peak, stop, rest in movement_intervals(speed, floors[hand], entry, settings):
            truncated = (start == 0 and speed[0] > rest) or (stop == last and speed[last] > rest)
            movements.append(
                Movement(hand, start, stop, peak, float(speed[peak]), rest, bool(truncated))
            )
    movements.sort(key=lambda s: (s.start, s.hand))
    thresholds = MovementThresholds(settings, largest, max(entry, *floors.values()), floors)
    return movements, thresholds
