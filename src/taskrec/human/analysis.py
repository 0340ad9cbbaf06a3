"""Human task recognition on motion-capture clips (section V.A of Hak, Mansard & Stasse, 2010).

A clip is several movements of a whole body that walks, turns and leans, so the pipeline first
looks at the hands *relative to the body*, cuts the clip into hand movements, fits the paper's
minimum-jerk model to each, and recognizes the tasks of each movement separately.

**Hand paths.** A hand's path is its frame origin in the pelvis frame,
``p(t) = R_pelvis(t)ᵀ (p_hand(t) - p_pelvis(t))`` [m], shape ``(T, 3)``: what the arm does,
without the stepping and turning of the body. (The torso frame is the other natural choice; on
the punch clip the chest's own rotation bends the punching hand's path in the torso frame, where
the paper's model fits the strike to R² 0.968 against 0.994 in the pelvis frame.)

**Segmentation: a speed threshold with hysteresis.** From the hand's speed ``s(t)`` (central
differences) and its noise floor ``f = 5 σ_s`` (``σ_s`` the speed noise that the position noise,
estimated from the data's fourth differences, gives to a central difference), a movement

* is *entered* at a speed peak above ``max(f, peak_share · S)``, with ``S`` the largest hand speed
  of the clip (both hands): a movement is significant relative to the clip's main movement;
* is *left*, on both sides of its peak, where the speed falls back to
  ``max(f, rest_share · s_peak)`` (10 % of the movement's own peak, the usual onset criterion
  of reaching studies), or at the speed valley shared with the next movement;
* merges with a neighbouring peak when the valley between them stays above
  ``valley_share`` (half) of the smaller peak: a curved movement's speed wobbles, two movements'
  speed dips.

A segment that reaches the first or last sample with the speed still above the threshold is
*truncated* (the clip cut the movement).

**Fits.** Each segment's path is fitted by the paper's four-stage jerk model per coordinate
(:class:`taskrec.models.JerkStagesModel`, ``mode="axis"``), by the same model along the
straight line from start to end (``mode="direction"``) and by the Flash–Hogan reach
(:class:`taskrec.models.FlashHoganModel`); each reports R² and the RMS residual [m]. Two bounds
say what a model *can* reach on a path, whatever its parameters: a straight-line model (Flash–
Hogan, direction) at most the share of the path's variance along its principal axis
(:func:`straight_line_bound`), a per-coordinate model at most what a monotone function explains
in each coordinate (:func:`monotone_bound`: the paper's stages keep the velocity's sign).

**Recognition per episode.** A segment, or two simultaneous segments of the two hands (each
one's speed peak within the other: a punch and the other hand's counter-swing), form an
*episode*. Its samples are recognized with the paper's model over the
human candidates (:data:`HUMAN_CANDIDATES`: both hands' positions, the head, both feet and the
centre of mass) in the body's frame: the free flyer is held at its first value over the episode
(:func:`body_frame_motion`), so the world is the pelvis frame at the episode's start, and the
pelvis is passed as the contact (its six rows are exactly the free flyer's, which no longer
move). The feet that stay within :data:`SUPPORT_TOLERANCE` in the world are reported as the
support. A human is not a stack of six position tasks, so the stack is never complete; the
*task* of the episode is the first candidate selected (the one the model explains best among
those explaining a significant share, the paper's rule), and a segment is a *reaching segment*
when its hand is that task.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from scipy.signal import find_peaks

from taskrec.errors import TaskrecError
from taskrec.models.base import Fit, TemporalModel
from taskrec.models.flash_hogan import FlashHoganModel
from taskrec.models.jerk_stages import JerkStagesModel
from taskrec.models.minimum_jerk import MIN_SAMPLES as MIN_FIT_SAMPLES
from taskrec.motion import Motion
from taskrec.outputs import figure_png, write_file
from taskrec.recognition.pipeline import MIN_SAMPLES as MIN_RECOGNITION_SAMPLES
from taskrec.recognition.pipeline import recognize
from taskrec.recognition.priority import movement_span
from taskrec.recognition.result import RecognitionResult
from taskrec.recognition.settings import RecognitionSettings
from taskrec.robot import Robot
from taskrec.velocity import estimate_noise

#: Frame the hand paths are expressed in.
REFERENCE_FRAME = "pelvis"
#: The hands whose movements are segmented (frame aliases of the human model).
HANDS = ("right_hand", "left_hand")
#: The feet whose support is reported.
FEET = ("right_foot", "left_foot")
#: The human model's candidate tasks: wrists (hand positions), head, feet, centre of mass.
HUMAN_CANDIDATES: tuple[dict[str, Any], ...] = (
    {"kind": "position", "frames": ["right_hand"]},
    {"kind": "position", "frames": ["left_hand"]},
    {"kind": "position", "frames": ["head"]},
    {"kind": "position", "frames": ["right_foot"]},
    {"kind": "position", "frames": ["left_foot"]},
    {"kind": "com", "dims": [0, 1, 2]},
)
#: R² a minimum-jerk fit must reach for a segment to count as a minimum-jerk reach.
REACH_R2 = 0.95
#: Largest displacement [m] of a foot in the world over an episode for it to count as support.
SUPPORT_TOLERANCE = 0.03
#: Keys of the fitted models in reports (:func:`fit_models`), and their labels.
MODEL_KEYS = ("jerk_stages", "jerk_stages_direction", "flash_hogan")
MODEL_LABELS = {
    "jerk_stages": "four-stage jerk, per axis (paper)",
    "jerk_stages_direction": "four-stage jerk, along the line",
    "flash_hogan": "Flash–Hogan",
}
DPI = 120
_AXIS_NAMES = "xyz"


def fit_models() -> dict[str, TemporalModel]:
    """The minimum-jerk models every segment is fitted with, by report key."""
    return {
        "jerk_stages": JerkStagesModel(mode="axis"),
        "jerk_stages_direction": JerkStagesModel(mode="direction"),
        "flash_hogan": FlashHoganModel(),
    }


# --- hand paths and speeds ----------------------------------------------------------------------


@dataclass
class BodyPaths:
    """A clip's hand paths in the body's frame and foot paths in the world.

    Attributes:
        t: Sample times [s] from 0, shape ``(T,)``.
        frame: The frame the hands are expressed in (alias of the human model).
        hands: Hand alias -> origin in ``frame``, shape ``(T, 3)`` [m].
        feet: Foot alias -> origin in the world, shape ``(T, 3)`` [m].
    """

    t: np.ndarray
    frame: str
    hands: dict[str, np.ndarray]
    feet: dict[str, np.ndarray]


def frame_paths(
    robot: Robot, motion: Motion, frames: tuple[str, ...], reference: str | None
) -> dict[str, np.ndarray]:
    """Origins of ``frames`` along ``motion`` in the frame ``reference`` (the world when None),
    each of shape ``(T, 3)`` [m]."""
    data = robot.model.createData()
    ids = {name: robot.frame_id(name) for name in frames}
    ref_id = None if reference is None else robot.frame_id(reference)
    out = {name: np.empty((len(motion), 3)) for name in frames}
    for k, q in enumerate(motion.q):
        robot.compute_kinematics(q, data)
        base = data.oMf[ref_id] if ref_id is not None else None
        for name, fid in ids.items():
            p = data.oMf[fid].translation
            out[name][k] = p if base is None else base.rotation.T @ (p - base.translation)
    return out


def body_paths(robot: Robot, motion: Motion, frame: str = REFERENCE_FRAME) -> BodyPaths:
    """The hand paths of ``motion`` in ``frame`` and its foot paths in the world."""
    motion = motion.check_robot(robot)
    hands = frame_paths(robot, motion, HANDS, frame)
    feet = frame_paths(robot, motion, FEET, None)
    return BodyPaths(motion.t - motion.t[0], frame, hands, feet)


def path_speed(t: np.ndarray, path: np.ndarray) -> np.ndarray:
    """Speed [m/s] of a path ``(T, 3)`` sampled at ``t``, by central differences, ``(T,)``."""
    return np.linalg.norm(np.gradient(path, t, axis=0), axis=1)


def speed_noise(t: np.ndarray, path: np.ndarray) -> float:
    """Standard deviation [m/s] that the path's position noise gives to its central-difference
    speed: ``√(Σ σ_d²) / (√2 Δt)``, with ``σ_d`` the noise of each coordinate estimated from its
    fourth differences (:func:`taskrec.velocity.estimate_noise`)."""
    sigma = estimate_noise(path)
    dt = float(np.median(np.diff(t)))
    return float(np.sqrt(np.sum(sigma**2)) / (np.sqrt(2.0) * dt))


# --- segmentation -------------------------------------------------------------------------------


@dataclass(frozen=True)
class SegmentationSettings:
    """Thresholds of the hysteresis segmentation (see the module doc).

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
class Segment:
    """One hand movement.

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
        """The segment's samples, ``start`` to ``stop`` included, as a slice."""
        return slice(self.start, self.stop + 1)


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
    speed: np.ndarray, floor: float, entry: float, settings: SegmentationSettings
) -> list[tuple[int, int, int, float]]:
    """Movements of a speed profile ``(T,)``: ``(start, peak, stop, rest_speed)`` per movement.

    Args:
        speed: The hand's speed [m/s].
        floor: Noise floor [m/s]: no threshold is below it.
        entry: Speed a peak must exceed to start a movement [m/s].
        settings: The shares of the hysteresis.
    """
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
    paths: BodyPaths, settings: SegmentationSettings | None = None
) -> tuple[list[Segment], dict[str, Any]]:
    """Segment both hands' movements; also return the thresholds used (for the report)."""
    settings = settings or SegmentationSettings()
    speeds = {hand: path_speed(paths.t, path) for hand, path in paths.hands.items()}
    floors = {
        hand: settings.noise_multiple * speed_noise(paths.t, path)
        for hand, path in paths.hands.items()
    }
    largest = max(float(s.max()) for s in speeds.values())
    entry = settings.peak_share * largest
    segments = []
    last = len(paths.t) - 1
    for hand, speed in speeds.items():
        for start, peak, stop, rest in movement_intervals(speed, floors[hand], entry, settings):
            truncated = (start == 0 and speed[0] > rest) or (stop == last and speed[last] > rest)
            segments.append(
                Segment(hand, start, stop, peak, float(speed[peak]), rest, bool(truncated))
            )
    segments.sort(key=lambda s: (s.start, s.hand))
    info = {
        "method": "speed threshold with hysteresis: enter at a peak above max(noise floor, "
        "peak_share x the clip's largest hand speed), leave where the speed falls to "
        "max(noise floor, rest_share x the movement's peak) or at the valley shared with the "
        "next movement",
        "settings": {
            "peak_share": settings.peak_share,
            "rest_share": settings.rest_share,
            "valley_share": settings.valley_share,
            "noise_multiple": settings.noise_multiple,
        },
        "largest_hand_speed": largest,
        "entry_speed": max(entry, *floors.values()),
        "noise_floor": floors,
    }
    return segments, info


def fit_window(segment: Segment, samples: int) -> slice:
    """The samples a segment is fitted on: the segment, widened symmetrically (within the
    record) to the fewest samples a minimum-jerk fit needs."""
    start, stop = segment.start, segment.stop
    while stop - start + 1 < MIN_FIT_SAMPLES and (start > 0 or stop < samples - 1):
        start, stop = max(0, start - 1), min(samples - 1, stop + 1)
    return slice(start, stop + 1)


# --- fits and what bounds them ------------------------------------------------------------------


def straight_line_bound(path: np.ndarray) -> float:
    """Largest R² any straight-line model can reach on ``path`` ``(T, 3)``: the share of its
    variance along its first principal axis."""
    centred = path - path.mean(axis=0)
    values = np.linalg.eigvalsh(centred.T @ centred)
    total = float(values.sum())
    return float(values[-1] / total) if total > 0 else 1.0


def isotonic(y: np.ndarray) -> np.ndarray:
    """The non-decreasing sequence closest to ``y`` ``(T,)`` in least squares (pool adjacent
    violators)."""
    values: list[float] = []
    weights: list[int] = []
    for v in np.asarray(y, dtype=float):
        values.append(float(v))
        weights.append(1)
        while len(values) > 1 and values[-2] > values[-1]:
            w = weights[-2] + weights[-1]
            values[-2] = (values[-2] * weights[-2] + values[-1] * weights[-1]) / w
            weights[-2] = w
            values.pop()
            weights.pop()
    return np.repeat(values, weights)


def monotone_bound(path: np.ndarray) -> float:
    """Largest R² a model whose every coordinate is monotone in time can reach on ``path``
    ``(T, 3)`` (the paper's four-stage profile per axis is): each coordinate's best
    non-decreasing or non-increasing fit."""
    residual = 0.0
    for y in path.T:
        rising = float(np.sum((y - isotonic(y)) ** 2))
        falling = float(np.sum((y + isotonic(-y)) ** 2))
        residual += min(rising, falling)
    variation = float(np.sum((path - path.mean(axis=0)) ** 2))
    return 1.0 - residual / variation if variation > 0 else 1.0


@dataclass
class SegmentFits:
    """A segment's minimum-jerk fits and the bounds of what such models can reach.

    Attributes:
        window: The samples fitted.
        fits: Model key (:data:`MODEL_KEYS`) -> fit of the path over ``window``.
        line_bound: :func:`straight_line_bound` of the path over ``window``.
        monotone_bound: :func:`monotone_bound` of the path over ``window``.
    """

    window: slice
    fits: dict[str, Fit]
    line_bound: float
    monotone_bound: float


def fit_segment(paths: BodyPaths, segment: Segment) -> SegmentFits:
    """Fit every model of :func:`fit_models` to a segment's path."""
    window = fit_window(segment, len(paths.t))
    t, y = paths.t[window], paths.hands[segment.hand][window]
    fits = {key: model.fit(t, y) for key, model in fit_models().items()}
    return SegmentFits(window, fits, straight_line_bound(y), monotone_bound(y))


def reach_timing(fit: Fit, t: np.ndarray) -> dict[str, float]:
    """Onset, end and peak-velocity times [s, same origin as ``t``] of a fit over the samples
    ``t`` ``(T,)``; the peak of a per-axis fit is where its speed is largest (on a 1 ms grid)."""
    onset, duration = movement_span(fit)
    end = onset + duration
    peak = fit.params.get("peak_velocity_time")
    if peak is None or np.ndim(peak) > 0:
        peak = onset + _axis_peak_time(fit, max(end - onset, 1e-3))
    return {"onset": t[0] + onset, "end": t[0] + end, "peak_velocity_time": t[0] + float(peak)}


def _axis_peak_time(fit: Fit, span: float) -> float:
    """Time from the earliest onset of the largest speed of a per-axis jerk-stages fit [s]."""
    onsets = np.atleast_1d(np.asarray(fit.params["t0"], dtype=float))
    first = float(onsets.min())
    grid = first + np.linspace(0.0, span, max(int(span / 1e-3), 2))
    velocity = np.column_stack(
        [
            stage.kinematics(grid - t0)[:, 1]
            for stage, t0 in zip(fit.extra["stages"], onsets, strict=True)
        ]
    )
    return float(grid[int(np.argmax(np.linalg.norm(velocity, axis=1)))] - first)


# --- recognition per episode --------------------------------------------------------------------


def body_frame_motion(motion: Motion, samples: slice) -> Motion:
    """The samples of ``motion`` with the free flyer held at its first value: the body seen
    from its pelvis (the world is the pelvis frame at the first sample)."""
    q = motion.q[samples].copy()
    q[:, :7] = q[0, :7]
    return Motion(motion.t[samples], q, motion.robot, list(motion.joint_names))


def recognition_window(start: int, stop: int, samples: int) -> slice:
    """Samples ``start..stop`` widened symmetrically (within the record) to the fewest samples
    recognition accepts."""
    while stop - start + 1 < MIN_RECOGNITION_SAMPLES and (start > 0 or stop < samples - 1):
        start, stop = max(0, start - 1), min(samples - 1, stop + 1)
    return slice(start, stop + 1)


def support_feet(paths: BodyPaths, samples: slice) -> dict[str, float]:
    """Each foot's largest displacement in the world over ``samples`` [m]."""
    return {
        foot: float(np.max(np.linalg.norm(path[samples] - path[samples][0], axis=1)))
        for foot, path in paths.feet.items()
    }


@dataclass
class Episode:
    """One hand movement, or two simultaneous ones, recognized together.

    Attributes:
        start: First sample.
        stop: Last sample (inclusive).
        segments: Indices of its segments in the clip's segment list.
        window: The samples recognized (``start..stop`` widened to recognition's minimum).
        result: Recognition on the body-frame motion of ``window``; None when recognition
            refused it (``error`` says why).
        foot_motion: Foot alias -> largest displacement in the world over ``window`` [m].
        error: Recognition's one-line refusal, or None.
    """

    start: int
    stop: int
    segments: list[int]
    window: slice
    result: RecognitionResult | None
    foot_motion: dict[str, float]
    error: str | None = None

    @property
    def task(self) -> str | None:
        """Name of the task selected first (the episode's task), None when none is."""
        if self.result is None:
            return None
        first = [t for t in self.result.tasks if t.selected == 1]
        return first[0].name if first else None

    @property
    def support(self) -> list[str]:
        """The feet that stay within :data:`SUPPORT_TOLERANCE` in the world."""
        return [foot for foot, d in self.foot_motion.items() if d <= SUPPORT_TOLERANCE]


def simultaneous(a: Segment, b: Segment) -> bool:
    """True for two movements of different hands whose speed peaks each fall within the other."""
    return a.hand != b.hand and a.start <= b.peak <= a.stop and b.start <= a.peak <= b.stop


def group_segments(segments: list[Segment]) -> list[tuple[int, int, list[int]]]:
    """Episodes: each segment alone, or with the other hand's simultaneous one
    (:func:`simultaneous`); ``(start, stop, indices)`` per episode, by start. A hand's segments
    do not overlap, so a segment has at most one simultaneous partner."""
    groups: list[tuple[int, int, list[int]]] = []
    taken: set[int] = set()
    for k, seg in enumerate(segments):
        if k in taken:
            continue
        partners = [
            j
            for j in range(k + 1, len(segments))
            if j not in taken and simultaneous(seg, segments[j])
        ]
        members = [k, *partners[:1]]
        taken.update(members)
        start = min(segments[j].start for j in members)
        stop = max(segments[j].stop for j in members)
        groups.append((start, stop, members))
    return groups


def hand_candidate(hand: str) -> str:
    """Name of a hand's position candidate."""
    return f"position:{hand}"


def recognize_episode(
    robot: Robot,
    motion: Motion,
    paths: BodyPaths,
    group: tuple[int, int, list[int]],
    settings: RecognitionSettings | None = None,
) -> Episode:
    """Recognize one episode's tasks (see the module doc) with the paper's model; an episode
    recognition refuses (too short, or not moving beyond its estimated noise) keeps the
    refusal's message instead of a result."""
    start, stop, members = group
    window = recognition_window(start, stop, len(motion))
    feet = support_feet(paths, window)
    try:
        result = recognize(
            robot,
            body_frame_motion(motion, window),
            contacts=[REFERENCE_FRAME],
            candidates=[dict(c) for c in HUMAN_CANDIDATES],
            model=JerkStagesModel(mode="axis"),
            settings=settings,
        )
    except TaskrecError as exc:
        return Episode(start, stop, members, window, None, feet, str(exc))
    return Episode(start, stop, members, window, result, feet)


# --- a whole clip -------------------------------------------------------------------------------


@dataclass
class ClipAnalysis:
    """Everything the pipeline finds in one clip.

    Attributes:
        clip: The clip's name.
        motion: The clip (times from 0).
        paths: Hand paths in the body frame, foot paths in the world.
        segments: The hand movements, by start.
        fits: The fits of each segment (same order).
        episodes: The episodes (one or two simultaneous segments) and their recognition.
        segmentation: Thresholds of the segmentation (see :func:`segment_hands`).
        seconds: Time the analysis took [s].
        episode_of: Segment index -> index of its episode.
    """

    clip: str
    motion: Motion
    paths: BodyPaths
    segments: list[Segment]
    fits: list[SegmentFits]
    episodes: list[Episode]
    segmentation: dict[str, Any]
    seconds: float = 0.0
    episode_of: dict[int, int] = field(default_factory=dict)

    def is_reaching(self, index: int) -> bool:
        """True when segment ``index``'s hand is the task of its episode."""
        episode = self.episodes[self.episode_of[index]]
        return episode.task == hand_candidate(self.segments[index].hand)

    def reaching_segments(self) -> list[int]:
        """Indices of the segments whose hand is their episode's task."""
        return [k for k in range(len(self.segments)) if self.is_reaching(k)]


def analyze_clip(
    robot: Robot,
    motion: Motion,
    clip: str,
    segmentation: SegmentationSettings | None = None,
    recognition: RecognitionSettings | None = None,
) -> ClipAnalysis:
    """Segment a clip's hand movements, fit them and recognize each episode's tasks."""
    started = time.perf_counter()
    motion = motion.check_robot(robot)
    paths = body_paths(robot, motion)
    segments, info = segment_hands(paths, segmentation)
    fits = [fit_segment(paths, seg) for seg in segments]
    episodes, episode_of = [], {}
    for e, group in enumerate(group_segments(segments)):
        episodes.append(recognize_episode(robot, motion, paths, group, recognition))
        episode_of.update({k: e for k in group[2]})
    analysis = ClipAnalysis(clip, motion, paths, segments, fits, episodes, info)
    analysis.episode_of = episode_of
    analysis.seconds = time.perf_counter() - started
    return analysis


# --- report -------------------------------------------------------------------------------------


#: Parameters of a four-stage jerk fit (eq. 10) kept in the report, per axis or along the line.
STAGE_PARAMS = ("t0", "t1", "t2", "t3", "K1", "K2", "K3")


def _fit_report(fit: Fit, t: np.ndarray) -> dict[str, Any]:
    """R², RMS [m], timing [s] and, for the four-stage models, the stages (``t0`` from the
    fitted window's first sample [s], ``t1..t3`` [s], ``K1..K3`` [m/s³])."""
    report = {"r2": float(fit.r2), "rms_m": float(fit.residual_rms), **reach_timing(fit, t)}
    if fit.model == "jerk_stages":
        report["stages"] = {key: _jsonable(fit.params[key]) for key in STAGE_PARAMS}
    return report


def _why_below(fits: SegmentFits, key: str) -> str | None:
    """Why a model's fit stays below :data:`REACH_R2`, when a bound explains it."""
    if fits.fits[key].r2 >= REACH_R2:
        return None
    if key != "jerk_stages" and fits.line_bound < REACH_R2:
        return (
            f"the path is not straight: no straight-line model can exceed R² "
            f"{fits.line_bound:.3f} (variance share of its principal axis)"
        )
    if fits.monotone_bound < REACH_R2:
        return (
            f"a coordinate reverses direction: no per-axis monotone model can exceed R² "
            f"{fits.monotone_bound:.3f}"
        )
    return "the speed profile is not a single bell (timing or shape of the stages)"


def segment_report(analysis: ClipAnalysis, index: int) -> dict[str, Any]:
    """One segment as a JSON-ready dict."""
    seg, fits = analysis.segments[index], analysis.fits[index]
    t = analysis.paths.t
    window_t = t[fits.window]
    return {
        "index": index,
        "hand": seg.hand,
        "start": seg.start,
        "stop": seg.stop,
        "t_start": float(t[seg.start]),
        "t_stop": float(t[seg.stop]),
        "peak_speed": seg.peak_speed,
        "peak_time": float(t[seg.peak]),
        "rest_speed": seg.rest_speed,
        "truncated": seg.truncated,
        "fitted_samples": [fits.window.start, fits.window.stop - 1],
        "episode": analysis.episode_of[index],
        "reaching": analysis.is_reaching(index),
        "fits": {key: _fit_report(fits.fits[key], window_t) for key in MODEL_KEYS},
        "straight_line_r2_bound": fits.line_bound,
        "monotone_r2_bound": fits.monotone_bound,
        "below_reach_r2": {
            key: why for key in MODEL_KEYS if (why := _why_below(fits, key)) is not None
        },
    }


def episode_report(analysis: ClipAnalysis, index: int) -> dict[str, Any]:
    """One episode as a JSON-ready dict (its recognized tasks in selection order)."""
    episode = analysis.episodes[index]
    t = analysis.paths.t
    result = episode.result
    tasks = [] if result is None else sorted(result.tasks, key=lambda task: task.selected)
    return {
        "index": index,
        "start": episode.start,
        "stop": episode.stop,
        "t_start": float(t[episode.start]),
        "t_stop": float(t[episode.stop]),
        "recognized_samples": [episode.window.start, episode.window.stop - 1],
        "segments": episode.segments,
        "task": episode.task,
        "recognized": [
            {
                "name": task.name,
                "selected": task.selected,
                "explained": task.explained,
                "r2": None if task.score is None else 1.0 - task.score,
                "moving": task.moving,
            }
            for task in tasks
        ],
        "remaining_motion": None if result is None else result.remaining_motion[-1],
        "complete": False if result is None else result.complete,
        "error": episode.error,
        "foot_motion_m": episode.foot_motion,
        "support": episode.support,
        "recognition_s": 0.0 if result is None else float(result.info.get("seconds", 0.0)),
    }


def clip_report(analysis: ClipAnalysis) -> dict[str, Any]:
    """The per-clip report: segmentation, segments with their fits, episodes with their tasks."""
    reaching = analysis.reaching_segments()
    tasks = [e.task for e in analysis.episodes if e.task is not None]
    return {
        "clip": analysis.clip,
        "samples": len(analysis.motion),
        "dt": analysis.motion.dt,
        "duration": analysis.motion.duration,
        "frame": analysis.paths.frame,
        "reach_r2": REACH_R2,
        "models": MODEL_LABELS,
        "segmentation": analysis.segmentation,
        "segments": [segment_report(analysis, k) for k in range(len(analysis.segments))],
        "episodes": [episode_report(analysis, e) for e in range(len(analysis.episodes))],
        "tasks": list(dict.fromkeys(tasks)),
        "reaching_segments": reaching,
        "reaching_r2_min": {
            key: min((analysis.fits[k].fits[key].r2 for k in reaching), default=None)
            for key in MODEL_KEYS
        },
        "runtime_s": analysis.seconds,
    }


# --- figures ------------------------------------------------------------------------------------


def featured_segment(analysis: ClipAnalysis) -> int | None:
    """The segment fig. 8 shows: the fastest reaching segment, else the fastest one."""
    pool = analysis.reaching_segments() or list(range(len(analysis.segments)))
    if not pool:
        return None
    return max(pool, key=lambda k: analysis.segments[k].peak_speed)


def _fine_kinematics(fit: Fit, key: str, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Position ``(N, 3)`` and jerk ``(N, 3)`` of a fit on a fine grid ``t`` [s from the window's
    first sample]."""
    params = fit.params
    if key == "flash_hogan":
        from taskrec.models.flash_hogan import evaluate

        kin = evaluate(t, params["t0"], params["duration"], params["start"], params["end"])
        return kin[:, 0, :], kin[:, 3, :]
    onsets = np.atleast_1d(np.asarray(params["t0"], dtype=float))
    stages = fit.extra["stages"]
    if key == "jerk_stages_direction":
        kin = stages[0].kinematics(t - onsets[0])  # along the line, from the start
        u = np.asarray(params["direction"])
        return params["start"] + np.outer(kin[:, 0], u), np.outer(kin[:, 3], u)
    columns = [stage.kinematics(t - t0) for stage, t0 in zip(stages, onsets, strict=True)]
    start = np.asarray(params["start"])
    position = np.column_stack([c[:, 0] for c in columns]) + start
    return position, np.column_stack([c[:, 3] for c in columns])


_STYLES = {
    "jerk_stages": {"color": "tab:red", "linestyle": "-"},
    "jerk_stages_direction": {"color": "tab:green", "linestyle": "--"},
    "flash_hogan": {"color": "tab:blue", "linestyle": ":"},
}


def plot_fig8(analysis: ClipAnalysis, path: Path, index: int | None = None) -> Path:
    """The paper's Fig. 8 on one segment: each model's jerk (top) and trajectory (bottom), per
    coordinate of the hand path in the body frame."""
    index = featured_segment(analysis) if index is None else index
    fig, axes = plt.subplots(2, 3, figsize=(13, 6.5), sharex=True)
    if index is None:
        _no_segment(fig, analysis.clip)
        return _save(fig, path)
    seg, fits = analysis.segments[index], analysis.fits[index]
    t = analysis.paths.t[fits.window]
    y = analysis.paths.hands[seg.hand][fits.window]
    grid = np.linspace(0.0, t[-1] - t[0], 400)
    jerks = {}
    for key in MODEL_KEYS:
        position, jerks[key] = _fine_kinematics(fits.fits[key], key, grid)
        label = f"{MODEL_LABELS[key]} (R² {fits.fits[key].r2:.3f})"
        for d in range(3):
            axes[0, d].plot(t[0] + grid, jerks[key][:, d], label=label, **_STYLES[key])
            axes[1, d].plot(t[0] + grid, position[:, d], label=label, **_STYLES[key])
    for d in range(3):
        _limit_jerk_axis(axes[0, d], [j[:, d] for j in jerks.values()])
        axes[1, d].plot(t, y[:, d], "ko", markersize=3.5, label="mocap wrist")
        axes[0, d].set_title(f"{_AXIS_NAMES[d]} ({analysis.paths.frame} frame)", fontsize=10)
        axes[0, d].axhline(0.0, color="0.7", linewidth=0.8)
        axes[1, d].set_xlabel("time [s]")
    axes[0, 0].set_ylabel("jerk [m/s³]")
    axes[1, 0].set_ylabel("position [m]")
    axes[1, 0].legend(fontsize=7, loc="best")
    fig.suptitle(
        f"{analysis.clip}: minimum-jerk models of the {seg.hand.replace('_', ' ')} "
        f"({analysis.paths.t[seg.start]:.2f}–{analysis.paths.t[seg.stop]:.2f} s)",
        fontsize=11,
    )
    return _save(fig, path)


def _limit_jerk_axis(ax: plt.Axes, jerks: list[np.ndarray]) -> None:
    """Scale a jerk panel to the profiles' bulk (99th percentile of ``|jerk|``) and note a stage
    that collapses into a spike off that scale (an abrupt stop fitted by a very short stage)."""
    values = np.abs(np.concatenate(jerks))
    bulk = float(np.percentile(values, 99.0))
    peak = float(values.max())
    if bulk <= 0 or peak <= 1.5 * bulk:
        return
    ax.set_ylim(-1.4 * bulk, 1.4 * bulk)
    ax.text(
        0.02,
        0.03,
        f"off scale: a stage of {peak:.2g} m/s³ (abrupt stop)",
        transform=ax.transAxes,
        fontsize=7,
        color="0.3",
    )


def plot_fig9(analysis: ClipAnalysis, path: Path) -> Path:
    """The paper's Fig. 9 for every segment: the fits against the real wrist path, one column
    per segment, one row per coordinate; a segment where a model stays below
    :data:`REACH_R2` says why (bounds of :func:`straight_line_bound`, :func:`monotone_bound`)."""
    count = len(analysis.segments)
    fig, axes = plt.subplots(
        3, max(count, 1), figsize=(3.6 * max(count, 1) + 1, 7.5), squeeze=False
    )
    if count == 0:
        _no_segment(fig, analysis.clip)
        return _save(fig, path)
    for k in range(count):
        _fig9_column(analysis, k, axes[:, k])
    axes[0, 0].legend(fontsize=6, loc="best")
    fig.suptitle(
        f"{analysis.clip}: minimum-jerk fits of the wrist paths (pelvis frame)", fontsize=11
    )
    return _save(fig, path)


def _fig9_column(analysis: ClipAnalysis, index: int, column: np.ndarray) -> None:
    seg, fits = analysis.segments[index], analysis.fits[index]
    t = analysis.paths.t[fits.window]
    y = analysis.paths.hands[seg.hand][fits.window]
    grid = np.linspace(0.0, t[-1] - t[0], 300)
    for key in ("jerk_stages", "flash_hogan"):
        position, _ = _fine_kinematics(fits.fits[key], key, grid)
        for d in range(3):
            column[d].plot(t[0] + grid, position[:, d], label=MODEL_LABELS[key], **_STYLES[key])
    for d in range(3):
        column[d].plot(t, y[:, d], "ko", markersize=3, label="mocap wrist")
        column[d].set_ylabel(f"{_AXIS_NAMES[d]} [m]", fontsize=8)
        column[d].tick_params(labelsize=7)
    column[2].set_xlabel("time [s]", fontsize=8)
    role = "task" if analysis.is_reaching(index) else "not the task"
    r2 = {key: fits.fits[key].r2 for key in MODEL_KEYS}
    column[0].set_title(
        f"#{index} {seg.hand.replace('_', ' ')} ({role}){' truncated' if seg.truncated else ''}\n"
        f"R² stages {r2['jerk_stages']:.3f} | line {r2['jerk_stages_direction']:.3f} | "
        f"FH {r2['flash_hogan']:.3f}",
        fontsize=8,
    )
    below = any(_why_below(fits, key) is not None for key in MODEL_KEYS)
    bounds = f"bounds: line {fits.line_bound:.3f}, monotone {fits.monotone_bound:.3f}"
    column[2].set_title(bounds, fontsize=7, color="tab:red" if below else "0.3")


def _no_segment(fig: plt.Figure, clip: str) -> None:
    fig.clf()
    fig.text(0.5, 0.5, f"{clip}: no hand movement above the segmentation thresholds", ha="center")


def _save(fig: plt.Figure, path: Path) -> Path:
    fig.tight_layout()
    return write_file(path, figure_png(fig, DPI))


# --- the command's entry point ------------------------------------------------------------------


def clip_name(clip: str) -> str:
    """A clip's name for file names: the file stem of a path, else the name given."""
    text = str(clip)
    return Path(text).stem if ("/" in text or "\\" in text or Path(text).suffix) else text


def report_files(clip: str, out_dir: Path) -> dict[str, Path]:
    """The files :func:`human_report` writes for a clip."""
    name = clip_name(clip)
    return {
        "fig8": out_dir / f"{name}_fig8_jerk_profile.png",
        "fig9": out_dir / f"{name}_fig9_wrist_fits.png",
        "json": out_dir / f"{name}_report.json",
    }


def _check_new_files(files: dict[str, Path]) -> None:
    for path in files.values():
        if path.exists():
            raise TaskrecError(f"{path} exists; choose another folder or remove it")


def human_report(clip: str, out_dir: Path) -> dict[str, Any]:
    """Analyze a DeepMimic clip (name or path) and write fig. 8, fig. 9 and the JSON report
    into ``out_dir`` (created when missing); return the report. Existing files are never
    overwritten (:class:`TaskrecError`)."""
    from taskrec.mocap.deepmimic import load_clip
    from taskrec.mocap.humanoid import load_humanoid

    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise TaskrecError(f"{out_dir} is not a folder")
    files = report_files(clip, out_dir)
    _check_new_files(files)
    motion = load_clip(clip)
    robot = load_humanoid()
    analysis = analyze_clip(robot, motion, clip_name(clip))
    report = clip_report(analysis)
    out_dir.mkdir(parents=True, exist_ok=True)
    _check_new_files(files)
    plot_fig8(analysis, files["fig8"])
    plot_fig9(analysis, files["fig9"])
    report["files"] = {key: str(path) for key, path in files.items()}
    write_file(files["json"], json.dumps(_jsonable(report), indent=2).encode("utf-8"))
    return report


def _jsonable(value: Any) -> Any:
    """``value`` with numpy scalars and arrays turned into plain numbers and lists."""
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


def format_human_report(report: dict[str, Any]) -> list[str]:
    """The report as lines for the terminal: one per segment and one per episode."""
    lines = [
        f"{report['clip']}: {report['samples']} samples, {report['duration']:.2f} s; "
        f"{len(report['segments'])} hand movement(s), {len(report['episodes'])} episode(s)"
    ]
    lines.append(
        f"{'#':>2} {'hand':<11} {'time [s]':<12} {'peak m/s':>8} {'R² stages':>9} "
        f"{'R² line':>8} {'R² FH':>7}  role"
    )
    for seg in report["segments"]:
        fits = seg["fits"]
        role = "task" if seg["reaching"] else "not the task"
        lines.append(
            f"{seg['index']:>2} {seg['hand']:<11} {seg['t_start']:.2f}-{seg['t_stop']:.2f}"
            f"{'':<3} {seg['peak_speed']:>8.2f} {fits['jerk_stages']['r2']:>9.3f} "
            f"{fits['jerk_stages_direction']['r2']:>8.3f} {fits['flash_hogan']['r2']:>7.3f}  "
            f"{role}{' (truncated)' if seg['truncated'] else ''}"
        )
    for ep in report["episodes"]:
        names = ", ".join(task["name"] for task in ep["recognized"])
        support = ", ".join(ep["support"]) or "none"
        found = f"task {ep['task']}; selected {names}" if ep["error"] is None else ep["error"]
        lines.append(
            f"episode {ep['index']} ({ep['t_start']:.2f}-{ep['t_stop']:.2f} s): {found}; "
            f"support {support}"
        )
    return lines
