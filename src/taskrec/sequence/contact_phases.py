"""Contact phases: when each foot (or hand) touches the ground, detected from the motion.

A frame is *in contact* while its lowest contact point is near the ground and nearly still.
Its contact points are the frame itself and, where the robot has them, the frames aliased
``<frame>_toe`` and ``<frame>_heel`` ("left_foot_toe"), or ``<side>_toe`` / ``<side>_heel`` for a
foot ``<side>_foot``: a rolling human foot touches the ground with an edge of its sole, not
with its middle.

- **Ground**: flat, at the :data:`GROUND_QUANTILE` quantile of the lowest point's height over
  the motion (the datasets put it at ``z = 0``; a retargeted file may be offset by centimetres,
  and a foot that floats or sinks by a few millimetres while standing is common).
- **Thresholds** (:class:`ContactTolerance`): a contact starts when the lowest point is within
  ``height`` of the ground and slower than ``speed``, and ends when it rises above
  ``hysteresis · height`` or moves faster than ``hysteresis · speed``. The speed is the smaller
  of the backward and forward differences (a foot is still on one side of the sample where it
  lands or lifts). The defaults were chosen on the benchmark's dev clips
  (:mod:`taskrec.experiments.foot_contacts`) within what the data allows: the speed threshold
  (0.6 m/s) is ten times the skating of retargeted and estimated feet (3–6 cm/s while
  standing), above a pivoting stance foot (0.3–0.7 m/s in a kick) and below a swing foot near
  the ground (1–3.6 m/s in a walk); the height (3 cm) is above the 0–1.6 cm a kinematic foot
  floats while it rolls, and the tiptoe of a box-shaped foot.
- **Shortest phase**: a contact or a swing shorter than ``min_duration`` between two others is
  noise of the thresholds (no human or robot foot lands and lifts within 0.1 s); it is merged
  into its neighbours, shortest first. Phases cut by the motion's ends are kept.

- **Held or captured feet**: the defaults are for captured and retargeted motion. A robot's own
  controller holds a foot to within encoder noise, and there a foot that starts to lift at a
  few cm/s has left the ground. Standing samples (within :data:`HELD_HEIGHT` of the ground) tell
  which: a held foot's displacement over :data:`DRIFT_TIME` is that of noise, no larger than
  from one sample to the next (:data:`DRIFT_RATIO`), while a captured foot skates centimetres.
  Held feet get thresholds scaled to their noise, :data:`NOISE_MULTIPLE` times their standing
  speed and height spread, with the floor :data:`CONTROLLED` (:func:`tolerance_for`).

A contact that slides is still a contact: each phase reports its *slip* (the horizontal
distance its frame travels from where it landed) and its median horizontal speed. The motion is
never refused for it; the tolerance used is in the timeline.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np

from taskrec.errors import TaskrecError
from taskrec.kinematics import frame_positions
from taskrec.motion import Motion
from taskrec.robot import Robot

#: Quantile of the lowest contact point's height taken as the ground's height.
GROUND_QUANTILE = 0.02
#: Half-width [s] of the central differences that give the points' speeds.
SPEED_HALF_WINDOW = 0.01


@dataclass(frozen=True)
class ContactTolerance:
    """The thresholds of contact detection (module doc).

    Attributes:
        height: Height above the ground [m] below which a contact can start.
        speed: Speed [m/s] below which a contact can start.
        hysteresis: Factor (> 1) on both thresholds for a contact to end.
        min_duration: Shortest contact or swing [s] between two others.
    """

    height: float = 0.03
    speed: float = 0.6
    hysteresis: float = 1.2
    min_duration: float = 0.1

    def __post_init__(self) -> None:
        for name in ("height", "speed", "min_duration"):
            value = getattr(self, name)
            if not isinstance(value, int | float) or not np.isfinite(value) or value < 0:
                raise TaskrecError(f"contact tolerance '{name}' must be a number >= 0")
        if not isinstance(self.hysteresis, int | float) or not 1.0 <= self.hysteresis < 1e3:
            raise TaskrecError("contact tolerance 'hysteresis' must be a number in [1, 1000)")


#: Smallest thresholds, for feet held by a robot's controller (module doc): a contact starts
#: within 2 mm of the ground below 5 cm/s.
CONTROLLED = ContactTolerance(height=0.002, speed=0.05, hysteresis=1.5, min_duration=0.1)
#: Height [m] above the ground within which a foot surely stands.
HELD_HEIGHT = 0.002
#: Time [s] over which a standing foot's drift is compared with its sample-to-sample noise.
DRIFT_TIME = 0.2
#: Largest ratio of the drift over DRIFT_TIME to the sample-to-sample displacement (medians) of
#: a held foot: white noise gives 1, a foot skating at 3 cm/s sampled at 30–1000 Hz 6–200.
DRIFT_RATIO = 3.0
#: Thresholds of held feet, in multiples of their standing speed and height spread.
NOISE_MULTIPLE = 4.0


@dataclass(frozen=True)
class ContactPhase:
    """One interval during which a frame touches the ground.

    Attributes:
        frame: The frame (as asked for: an alias such as ``left_foot``, or a frame name).
        start: Time of the first sample in contact [s].
        end: Time of the last sample in contact [s].
        slip: Largest horizontal distance of the frame from where it landed [m].
        speed: Median horizontal speed of the frame during the phase [m/s].
    """

    frame: str
    start: float
    end: float
    slip: float
    speed: float


@dataclass(frozen=True)
class SupportPhase:
    """An interval with one set of frames in contact.

    Attributes:
        start: Time of its first sample [s].
        end: Time of its last sample [s].
        contacts: The frames in contact, in the order they were asked for.
    """

    start: float
    end: float
    contacts: tuple[str, ...]

    @property
    def kind(self) -> str:
        """``double`` (two or more contacts), ``single`` (one) or ``flight`` (none)."""
        return ("flight", "single")[len(self.contacts)] if len(self.contacts) < 2 else "double"


@dataclass(frozen=True)
class Step:
    """A frame lifted off the ground and set down again.

    Attributes:
        frame: The frame that stepped.
        lift_off: Time of the last contact sample before the swing [s].
        touch_down: Time of the first contact sample after it [s].
        length: Horizontal distance between where it left and where it landed [m].
    """

    frame: str
    lift_off: float
    touch_down: float
    length: float


@dataclass(frozen=True)
class ContactTimeline:
    """The contact phases of a motion (module doc).

    Attributes:
        frames: The frames looked at, in order.
        in_contact: Per sample and frame, True in contact, shape ``(T, len(frames))``.
        phases: Every contact phase, in time order.
        support: The support phases (sets of contacts), in time order, covering the motion.
        steps: Every step, in time order.
        ground: The ground's height [m].
        tolerance: The thresholds used.
    """

    frames: tuple[str, ...]
    in_contact: np.ndarray = field(repr=False)
    phases: tuple[ContactPhase, ...]
    support: tuple[SupportPhase, ...]
    steps: tuple[Step, ...]
    ground: float
    tolerance: ContactTolerance

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready summary (the per-sample flags are left out: the phases hold them)."""
        return {
            "frames": list(self.frames),
            "ground": self.ground,
            "tolerance": asdict(self.tolerance),
            "phases": [asdict(p) for p in self.phases],
            "support": [
                {"start": s.start, "end": s.end, "kind": s.kind, "contacts": list(s.contacts)}
                for s in self.support
            ],
            "steps": [asdict(s) for s in self.steps],
        }

    def contacts_between(self, first: int, last: int) -> list[str]:
        """The frames in contact at every sample ``first .. last`` (inclusive)."""
        window = self.in_contact[first : last + 1]
        return [f for i, f in enumerate(self.frames) if bool(window[:, i].all())]

    def changes(self) -> list[int]:
        """Samples where the set of contacts changes (the first sample of each new set)."""
        flags = self.in_contact
        return [k for k in range(1, len(flags)) if (flags[k] != flags[k - 1]).any()]


def contact_points(robot: Robot, frame: str) -> list[str]:
    """The frame and its toe and heel frames where the robot names them (module doc)."""
    side = frame[: -len("_foot")] if frame.endswith("_foot") else frame
    extra = [f"{frame}_toe", f"{frame}_heel", f"{side}_toe", f"{side}_heel"]
    known = [name for name in extra if name in robot.aliases or robot.model.existFrame(name)]
    return [frame, *dict.fromkeys(known)]


def default_contact_frames(robot: Robot) -> list[str]:
    """The feet aliases of ``robot`` (``left_foot``, ``right_foot``) that it has."""
    return [f for f in ("left_foot", "right_foot") if f in robot.aliases]


def detect_contacts(
    robot: Robot,
    motion: Motion,
    frames: Sequence[str] | None = None,
    tolerance: ContactTolerance | None = None,
) -> ContactTimeline:
    """The contact phases of ``frames`` (default: the feet) along ``motion`` (module doc);
    ``tolerance`` defaults to :func:`tolerance_for` the motion."""
    names = list(frames) if frames is not None else default_contact_frames(robot)
    if isinstance(frames, str) or len(set(names)) != len(names):
        raise TaskrecError(f"contact frames must be a list of distinct names, got {frames!r}")
    motion = motion.check_robot(robot)
    points = [contact_points(robot, name) for name in names]
    ids = [robot.frame_id(p) for group in points for p in group]
    positions = frame_positions(robot, motion.q, ids)
    signals = _signals(motion.t, positions, [len(g) for g in points])
    heights = np.concatenate([f.height for f in signals]) if signals else np.zeros(1)
    ground = float(np.quantile(heights, GROUND_QUANTILE)) if names else 0.0
    tolerance = tolerance or tolerance_for(motion.t, signals, ground)
    # A run of n samples lasts n·dt: the fewest samples that last min_duration (to 1 %).
    span = tolerance.min_duration / motion.dt - 0.01 if len(motion) > 1 else 1.0
    min_samples = max(1, math.ceil(span))
    flags = np.zeros((len(motion), len(names)), dtype=bool)
    for i, frame in enumerate(signals):
        state = _hysteresis(frame.height - ground, frame.speed, tolerance)
        flags[:, i] = _merged_short_runs(state, min_samples)
    phases = _phases(motion.t, names, flags, signals)
    support = _support(motion.t, names, flags)
    steps = _steps(motion.t, names, flags, signals)
    return ContactTimeline(tuple(names), flags, phases, support, steps, ground, tolerance)


@dataclass(frozen=True)
class _FrameSignals:
    """What contact detection reads of one frame along the motion.

    Attributes:
        points: Positions of its contact points [m], shape ``(T, P, 3)`` (the frame first).
        lowest: Index of the lowest point per sample, shape ``(T,)``.
        height: Height of that point [m], shape ``(T,)``.
        speed: That point's own speed [m/s], shape ``(T,)`` (not the speed of "the lowest
            point", which jumps when heel and toe swap).
    """

    points: np.ndarray
    lowest: np.ndarray
    height: np.ndarray
    speed: np.ndarray


def tolerance_for(t: np.ndarray, signals: list[_FrameSignals], ground: float) -> ContactTolerance:
    """Thresholds scaled to the noise of feet held by a controller, or the default tolerance for
    captured motion when a standing foot drifts (module doc)."""
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 1.0
    lag = max(2, round(DRIFT_TIME / dt))
    speeds, spreads = [], []
    for frame in signals:
        standing = frame.height - ground < HELD_HEIGHT
        path = frame.points[:, 0]
        near = _standing_steps(path, standing, 1)
        far = _standing_steps(path, standing, lag)
        if len(near) == 0 or len(far) == 0:
            continue
        if np.median(far) > DRIFT_RATIO * np.median(near) + 1e-5:
            return ContactTolerance()
        speeds.append(float(np.median(frame.speed[standing])))
        low, high = np.quantile(frame.height[standing], [0.1, 0.9])
        spreads.append(float(high - low))
    if not speeds:
        return ContactTolerance()
    return replace(
        CONTROLLED,
        speed=max(CONTROLLED.speed, NOISE_MULTIPLE * max(speeds)),
        height=max(CONTROLLED.height, NOISE_MULTIPLE * max(spreads)),
    )


def _standing_steps(path: np.ndarray, standing: np.ndarray, lag: int) -> np.ndarray:
    """Distances [m] ``|p(k + lag) - p(k)|`` of ``path`` ``(T, 3)`` where both samples stand."""
    if len(path) <= lag:
        return np.zeros(0)
    both = standing[:-lag] & standing[lag:]
    return np.linalg.norm(path[lag:][both] - path[:-lag][both], axis=1)


def _signals(t: np.ndarray, positions: np.ndarray, sizes: list[int]) -> list[_FrameSignals]:
    """The signals of each frame, from the positions ``(T, sum(sizes), 3)`` of every contact
    point, ``sizes[i]`` of them for frame ``i``."""
    speeds = _speeds(t, positions)
    rows = np.arange(len(positions))
    found, start = [], 0
    for size in sizes:
        group = slice(start, start + size)
        pick = np.argmin(positions[:, group, 2], axis=1)
        height = positions[:, group, 2][rows, pick]
        found.append(_FrameSignals(positions[:, group], pick, height, speeds[:, group][rows, pick]))
        start += size
    return found


def _speeds(t: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Speeds [m/s] of ``points`` ``(T, P, 3)`` at each sample: the smaller of the backward and
    the forward difference over about ``SPEED_HALF_WINDOW``, shape ``(T, P)``. A foot lands or
    lifts between two samples, so at the first and the last sample of a contact it is still on
    one side: a central difference would blur each event over two samples."""
    n = len(t)
    if n < 2:
        return np.zeros(points.shape[:2])
    dt = float(np.median(np.diff(t)))
    w = max(1, round(SPEED_HALF_WINDOW / dt))
    k = np.arange(n)
    ahead, behind = np.minimum(k + w, n - 1), np.maximum(k - w, 0)
    forward = _difference_speed(t, points, k, ahead)
    backward = _difference_speed(t, points, behind, k)
    forward[ahead == k] = np.inf  # no difference at the last sample (nor the first, below)
    backward[behind == k] = np.inf
    return np.minimum(forward, backward)


def _difference_speed(
    t: np.ndarray, points: np.ndarray, a: np.ndarray, b: np.ndarray
) -> np.ndarray:
    """``|points[b] - points[a]| / (t[b] - t[a])`` per sample and point (inf where a == b)."""
    span = np.where(b > a, t[b] - t[a], np.inf)
    return np.linalg.norm(points[b] - points[a], axis=2) / span[:, None]


def _hysteresis(height: np.ndarray, speed: np.ndarray, tol: ContactTolerance) -> np.ndarray:
    """In contact per sample: starts below both thresholds, ends above either one times the
    hysteresis factor."""
    starts = (height <= tol.height) & (speed <= tol.speed)
    ends = (height > tol.hysteresis * tol.height) | (speed > tol.hysteresis * tol.speed)
    state, out = False, np.zeros(len(height), dtype=bool)
    for k in range(len(height)):
        state = bool(starts[k]) if not state else not bool(ends[k])
        out[k] = state
    return out


def _runs(flags: np.ndarray) -> list[tuple[int, int]]:
    """``(first, last)`` samples of each run of equal values of ``flags``, in order."""
    edges = np.flatnonzero(np.diff(flags.astype(np.int8))) + 1
    bounds = [0, *edges.tolist(), len(flags)]
    return [(a, b - 1) for a, b in itertools.pairwise(bounds)]


def _merged_short_runs(flags: np.ndarray, min_samples: int) -> np.ndarray:
    """``flags`` with every interior run shorter than ``min_samples`` flipped (merged into its
    neighbours), shortest first; runs that touch the motion's ends are kept."""
    flags = flags.copy()
    while True:
        interior = _runs(flags)[1:-1]
        short = [(b - a + 1, a, b) for a, b in interior if b - a + 1 < min_samples]
        if not short:
            return flags
        _, a, b = min(short)
        flags[a : b + 1] = ~flags[a : b + 1]


def _phases(
    t: np.ndarray, names: list[str], flags: np.ndarray, signals: list[_FrameSignals]
) -> tuple[ContactPhase, ...]:
    """The contact phases of every frame, in time order, with their slip and speed."""
    found = []
    for i, name in enumerate(names):
        for a, b in _runs(flags[:, i]):
            if flags[a, i]:
                slip, speed = _slip(t[a : b + 1], signals[i], slice(a, b + 1))
                found.append(ContactPhase(name, float(t[a]), float(t[b]), slip, speed))
    return tuple(sorted(found, key=lambda p: (p.start, names.index(p.frame))))


def _slip(t: np.ndarray, frame: _FrameSignals, span: slice) -> tuple[float, float]:
    """Slip [m] and median horizontal speed [m/s] of a contact over the samples ``span``: each
    contact point's horizontal travel while it is the lowest one (a foot that rolls from heel to
    toe bears on still points one after the other, and does not slip), the largest of them."""
    lowest = frame.lowest[span]
    points = frame.points[span, :, :2]
    slip, speeds = 0.0, []
    for p in np.unique(lowest):
        bearing = np.flatnonzero(lowest == p)
        xy = points[bearing, p]
        slip = max(slip, float(np.linalg.norm(xy - xy[0], axis=1).max()))
        steps = np.flatnonzero(np.diff(bearing) == 1)  # consecutive samples on this point
        moved = np.linalg.norm(xy[steps + 1] - xy[steps], axis=1)
        speeds += (moved / np.diff(t[bearing])[steps]).tolist()
    return slip, float(np.median(speeds)) if speeds else 0.0


def _support(t: np.ndarray, names: list[str], flags: np.ndarray) -> tuple[SupportPhase, ...]:
    """Runs of one set of contacts, covering the motion."""
    code = flags.astype(np.int64) @ (1 << np.arange(len(names), dtype=np.int64))
    phases = []
    for a, b in _runs(code):
        held = tuple(n for n, f in zip(names, flags[a], strict=True) if f)
        phases.append(SupportPhase(float(t[a]), float(t[b]), held))
    return tuple(phases)


def _steps(
    t: np.ndarray, names: list[str], flags: np.ndarray, signals: list[_FrameSignals]
) -> tuple[Step, ...]:
    """Each swing between two contacts of one frame, as a step."""
    found = []
    for i, name in enumerate(names):
        runs = _runs(flags[:, i])
        frame = signals[i].points[:, 0, :2]
        for (_, left), (a, _b), (landed, _) in zip(runs, runs[1:], runs[2:], strict=False):
            if flags[a, i]:
                continue
            length = float(np.linalg.norm(frame[landed] - frame[left]))
            found.append(Step(name, float(t[left]), float(t[landed]), length))
    return tuple(sorted(found, key=lambda s: s.lift_off))
