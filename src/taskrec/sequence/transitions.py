"""Transitions between stacks: an HMM over the recognized stacks of a segmented motion.

Section V.B of the paper: a long motion is a sequence of stack-of-tasks instances, and which
instance follows which is itself structured (a jab is often followed by a cross). After
:func:`taskrec.segmentation.segment` has cut a motion into segments and recognized each one's
stack, this module labels the segments with stack-instance **states** using

* **emissions**: a descriptor of each segment computed from its recognized stack
  (:func:`segment_descriptors`: where the recognized stack takes each tracked frame over the
  segment, found by re-executing it, :mod:`taskrec.replay`), modelled per state by a Gaussian
  with a diagonal covariance (a variance floor keeps a state seen once or a coordinate that never
  varies from becoming a Dirac) and, with a small weight ``outlier``, a broad Gaussian around the
  same mean (standard deviation ``outlier_std``). Recognition sometimes adds a spurious task
  whose replay throws a hand far off (an elbow target 0.7 m above the elbow, fitted on a short
  segment); the broad component keeps such a segment from going to whichever state is least
  improbable under tight Gaussians, and lets its neighbours, through the transitions, decide;
* **transitions**: start and transition probabilities estimated from the training sequences'
  state sequences (their segments' states, or given chains such as the true phase sequences),
  by counts plus a small Dirichlet prior (:func:`estimate_transitions`);

and Viterbi decoding (:meth:`TransitionModel.decode`: hmmlearn's ``GaussianHMM``, or its
``GMMHMM`` with two components per state when ``outlier > 0``, with these parameters set and
nothing re-estimated). :meth:`TransitionModel.classify` labels each segment
alone (the most probable state given its descriptor and the states' frequencies), the baseline
that shows what the transitions add.

Training segments get their state from the ground truth by time overlap
(:func:`align_states`): a segment takes the state of the true phase it overlaps most. Models are
saved as JSON with plain lists (:func:`save_model`, :func:`load_model`).
"""

from __future__ import annotations

import itertools
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from taskrec.control.simulate import simulate
from taskrec.errors import TaskrecError
from taskrec.motion import Motion
from taskrec.outputs import write_file
from taskrec.recognition.replay import replay_stack
from taskrec.recognition.result import RecognitionResult
from taskrec.robot import Robot, position_limits
from taskrec.sequence.segmentation import Segment

#: Dirichlet pseudo-count added to every start and transition count.
DEFAULT_PRIOR = 0.01
#: Variance floor [descriptor units², m² for hand displacements] of each Gaussian coordinate:
#: a standard deviation of 1 cm.
DEFAULT_MIN_VARIANCE = 1e-4
#: Weight of each state's broad outlier component.
DEFAULT_OUTLIER = 0.01
#: Standard deviation [descriptor units, m for hand displacements] of the outlier component:
#: about the reach of a punch.
DEFAULT_OUTLIER_STD = 0.3
#: Largest ``gain x dt`` a replayed task gets (:func:`segment_descriptors`).
MAX_GAIN_STEP = 0.5
#: Version of the JSON layout written by :meth:`TransitionModel.to_dict`.
MODEL_FORMAT = "taskrec-transitions-1"


def estimate_transitions(
    sequences: Sequence[Sequence[str]],
    states: Sequence[str] | None = None,
    prior: float = DEFAULT_PRIOR,
) -> tuple[list[str], np.ndarray, np.ndarray]:
    """Start and transition probabilities of a Markov chain from state sequences.

    ``start[i] ∝ prior + #(sequences starting in i)`` and
    ``transitions[i, j] ∝ prior + #(i immediately followed by j)``, each row normalized.

    Args:
        sequences: State sequences (each non-empty), e.g. ``[["a", "b"], ["b", "b", "a"]]``.
        states: The states, in the order of the returned arrays; the sorted set of those in
            ``sequences`` when None. A label not among them is refused.
        prior: Pseudo-count (> 0, so that no transition has probability 0).

    Returns:
        ``(states, start, transitions)`` with ``start`` of shape ``(n,)`` and ``transitions`` of
        shape ``(n, n)`` (rows: from, columns: to).
    """
    if not sequences or any(len(s) == 0 for s in sequences):
        raise TaskrecError("no state sequences to estimate transitions from (empty corpus)")
    if not (math.isfinite(prior) and prior > 0):
        raise TaskrecError(f"the transition prior must be a positive count, got {prior!r}")
    names = sorted({s for seq in sequences for s in seq}) if states is None else list(states)
    if len(set(names)) != len(names) or not names:
        raise TaskrecError("states must be distinct and at least one")
    index = {name: i for i, name in enumerate(names)}
    n = len(names)
    start = np.full(n, float(prior))
    counts = np.full((n, n), float(prior))
    for seq in sequences:
        codes = [_code(index, label) for label in seq]
        start[codes[0]] += 1.0
        for a, b in itertools.pairwise(codes):
            counts[a, b] += 1.0
    return names, start / start.sum(), counts / counts.sum(axis=1, keepdims=True)


def _code(index: dict[str, int], label: str) -> int:
    try:
        return index[label]
    except (KeyError, TypeError):
        raise TaskrecError(f"unknown state {label!r} (known: {', '.join(index)})") from None


@dataclass
class TransitionModel:
    """An HMM over stack instances: Gaussian emissions, Markov transitions.

    Attributes:
        states: State names, in the order of every array below.
        start: Probability of each first state, shape ``(n,)``.
        transitions: ``transitions[i, j]`` = P(next is j | current is i), shape ``(n, n)``.
        means: Mean descriptor of each state, shape ``(n, d)``.
        variances: Per-coordinate variance of each state's descriptor, shape ``(n, d)``.
        frequencies: Share of each state among the training segments, shape ``(n,)`` (the prior
            of :meth:`classify`).
        features: Name of each descriptor coordinate, length ``d``.
        outlier: Weight in ``[0, 1)`` of each state's broad component (0: one Gaussian).
        outlier_std: Standard deviation of the broad component, every coordinate (> 0).
    """

    states: list[str]
    start: np.ndarray
    transitions: np.ndarray
    means: np.ndarray
    variances: np.ndarray
    frequencies: np.ndarray
    features: list[str]
    outlier: float = DEFAULT_OUTLIER
    outlier_std: float = DEFAULT_OUTLIER_STD

    def __post_init__(self) -> None:
        n = len(self.states)
        self.start = np.asarray(self.start, float)
        self.transitions = np.asarray(self.transitions, float)
        self.means = np.asarray(self.means, float)
        self.variances = np.asarray(self.variances, float)
        self.frequencies = np.asarray(self.frequencies, float)
        d = self.means.shape[1] if self.means.ndim == 2 else -1
        shapes = {
            "start": (self.start.shape, (n,)),
            "transitions": (self.transitions.shape, (n, n)),
            "means": (self.means.shape, (n, d)),
            "variances": (self.variances.shape, (n, d)),
            "frequencies": (self.frequencies.shape, (n,)),
        }
        for name, (shape, expected) in shapes.items():
            if n == 0 or d < 1 or shape != expected:
                raise TaskrecError(f"transition model: '{name}' has shape {shape}, not {expected}")
        if len(self.features) != d:
            raise TaskrecError(f"transition model: {len(self.features)} feature names for d={d}")
        self.outlier, self.outlier_std = float(self.outlier), float(self.outlier_std)
        if not (0 <= self.outlier < 1 and math.isfinite(self.outlier_std) and self.outlier_std > 0):
            raise TaskrecError(
                f"transition model: outlier weight must be in [0, 1) and its std > 0, got "
                f"{self.outlier!r}, {self.outlier_std!r}"
            )
        if np.any(self.variances <= 0) or not np.all(np.isfinite(self.means)):
            raise TaskrecError("transition model: variances must be > 0 and means finite")
        rows = (
            ("start", self.start[None]),
            ("transitions", self.transitions),
            ("frequencies", self.frequencies[None]),
        )
        for name, probs in rows:
            if np.any(probs < 0) or not np.allclose(probs.sum(axis=1), 1.0):
                raise TaskrecError(f"transition model: '{name}' rows must be probabilities")

    @classmethod
    def fit(
        cls,
        descriptors: Sequence[np.ndarray],
        states: Sequence[Sequence[str]],
        features: Sequence[str] | None = None,
        prior: float = DEFAULT_PRIOR,
        min_variance: float = DEFAULT_MIN_VARIANCE,
        outlier: float = DEFAULT_OUTLIER,
        outlier_std: float = DEFAULT_OUTLIER_STD,
        chains: Sequence[Sequence[str]] | None = None,
    ) -> TransitionModel:
        """Fit the model on training sequences.

        Args:
            descriptors: Per sequence, the descriptors of its segments, shape ``(n_k, d)``.
            states: Per sequence, the state of each segment (length ``n_k``).
            features: Names of the ``d`` descriptor coordinates (``x0, x1, ...`` when None).
            prior: Pseudo-count of :func:`estimate_transitions`.
            min_variance: Floor of every variance [descriptor units²].
            outlier: Weight of each state's broad component (0: a plain Gaussian per state).
            outlier_std: Its standard deviation [descriptor units].
            chains: State sequences the start and transition probabilities are counted on
                (``states`` when None), e.g. the true phases of the training motions rather than
                their segments' aligned states, which repeat or skip a state where the
                segmentation split or missed a switch. Each state in them must be in ``states``.

        Returns:
            The model over the states seen in training (sorted by name).
        """
        if not descriptors or len(descriptors) != len(states):
            raise TaskrecError(
                f"need as many descriptor arrays as state sequences, at least one "
                f"(got {len(descriptors)} and {len(states)})"
            )
        arrays = [np.atleast_2d(np.asarray(x, float)) for x in descriptors]
        dims = {a.shape[1] for a in arrays}
        if len(dims) != 1:
            raise TaskrecError(f"descriptors of different sizes: {sorted(dims)}")
        for a, s in zip(arrays, states, strict=True):
            if a.shape[0] != len(s):
                raise TaskrecError(f"{a.shape[0]} descriptors for {len(s)} states in a sequence")
        if not (math.isfinite(min_variance) and min_variance > 0):
            raise TaskrecError(f"min_variance must be > 0, got {min_variance!r}")
        names = sorted({label for seq in states for label in seq})
        names, start, transitions = estimate_transitions(
            states if chains is None else chains, names, prior
        )
        x = np.concatenate(arrays)
        labels = np.array([label for seq in states for label in seq])
        d = x.shape[1]
        means = np.empty((len(names), d))
        variances = np.empty((len(names), d))
        counts = np.empty(len(names))
        for i, name in enumerate(names):
            rows = x[labels == name]
            counts[i] = len(rows)
            means[i] = rows.mean(axis=0)
            variances[i] = np.maximum(rows.var(axis=0), min_variance)
        feature_names = list(features) if features is not None else [f"x{i}" for i in range(d)]
        frequencies = counts / counts.sum()
        return cls(
            names,
            start,
            transitions,
            means,
            variances,
            frequencies,
            feature_names,
            outlier,
            outlier_std,
        )

    def _check(self, descriptors: np.ndarray) -> np.ndarray:
        x = np.atleast_2d(np.asarray(descriptors, float))
        if x.shape[0] == 0:
            raise TaskrecError("no segments to label")
        if x.shape[1] != self.means.shape[1] or not np.all(np.isfinite(x)):
            raise TaskrecError(
                f"descriptors must be finite, shape (n, {self.means.shape[1]}); got {x.shape}"
            )
        return x

    def log_likelihood(self, descriptors: np.ndarray) -> np.ndarray:
        """Log density of each descriptor under each state's emission (its Gaussian, mixed with
        the broad component when ``outlier > 0``), shape ``(n, n_states)`` (``descriptors``:
        shape ``(n, d)``)."""
        x = self._check(descriptors)
        tight = _log_gaussian(x, self.means, self.variances)
        if self.outlier == 0:
            return tight
        broad = _log_gaussian(x, self.means, np.full_like(self.variances, self.outlier_std**2))
        return np.logaddexp(np.log1p(-self.outlier) + tight, np.log(self.outlier) + broad)

    def hmm(self) -> Any:
        """The hmmlearn model with these parameters (nothing left to initialize or re-estimate):
        a ``GaussianHMM`` (diagonal covariances), or with ``outlier > 0`` a ``GMMHMM`` whose
        two components per state are the Gaussian and the broad one."""
        from hmmlearn.hmm import GMMHMM, GaussianHMM

        n, d = self.means.shape
        model: Any
        if self.outlier == 0:
            model = GaussianHMM(n_components=n, covariance_type="diag", init_params="", params="")
            model.means_ = self.means.copy()
            model.covars_ = self.variances.copy()
        else:
            model = GMMHMM(
                n_components=n, n_mix=2, covariance_type="diag", init_params="", params=""
            )
            model.weights_ = np.tile([1.0 - self.outlier, self.outlier], (n, 1))
            model.means_ = np.stack([self.means, self.means], axis=1)
            model.covars_ = np.stack(
                [self.variances, np.full_like(self.variances, self.outlier_std**2)], axis=1
            )
        model.n_features = d
        model.startprob_ = self.start.copy()
        model.transmat_ = self.transitions.copy()
        return model

    def decode(self, descriptors: np.ndarray) -> tuple[list[str], float]:
        """The most probable state sequence (Viterbi) and its log probability.

        Args:
            descriptors: One motion's segment descriptors in time order, shape ``(n, d)``.
        """
        x = self._check(descriptors)
        log_prob, codes = self.hmm().decode(x, algorithm="viterbi")
        return [self.states[int(c)] for c in codes], float(log_prob)

    def predict(self, descriptors: np.ndarray) -> list[str]:
        """The Viterbi state of each segment (:meth:`decode` without the probability)."""
        return self.decode(descriptors)[0]

    def classify(self, descriptors: np.ndarray) -> list[str]:
        """Each segment's most probable state on its own, ignoring transitions:
        ``argmax_i log p_i(x) + log frequency_i`` (``p_i``: :meth:`log_likelihood`)."""
        scores = self.log_likelihood(descriptors) + np.log(self.frequencies)[None]
        return [self.states[int(i)] for i in np.argmax(scores, axis=1)]

    def to_dict(self) -> dict[str, Any]:
        """The model as JSON-ready plain lists."""
        return {
            "format": MODEL_FORMAT,
            "states": list(self.states),
            "features": list(self.features),
            "start": self.start.tolist(),
            "transitions": self.transitions.tolist(),
            "means": self.means.tolist(),
            "variances": self.variances.tolist(),
            "frequencies": self.frequencies.tolist(),
            "outlier": self.outlier,
            "outlier_std": self.outlier_std,
        }

    @classmethod
    def from_dict(cls, content: Any) -> TransitionModel:
        """Rebuild a model from :meth:`to_dict` output, or raise a one-line error."""
        keys = {
            "states",
            "features",
            "start",
            "transitions",
            "means",
            "variances",
            "frequencies",
            "outlier",
            "outlier_std",
        }
        if not isinstance(content, dict) or content.get("format") != MODEL_FORMAT:
            raise TaskrecError(f"not a transition model (needs 'format': '{MODEL_FORMAT}')")
        missing = keys - set(content)
        if missing:
            raise TaskrecError(f"transition model: missing {', '.join(sorted(missing))}")
        try:
            return cls(
                [str(s) for s in content["states"]],
                np.asarray(content["start"], float),
                np.asarray(content["transitions"], float),
                np.asarray(content["means"], float),
                np.asarray(content["variances"], float),
                np.asarray(content["frequencies"], float),
                [str(f) for f in content["features"]],
                float(content["outlier"]),
                float(content["outlier_std"]),
            )
        except TaskrecError:
            raise
        except (TypeError, ValueError) as exc:
            raise TaskrecError(f"transition model: bad values ({exc})") from None


def _log_gaussian(x: np.ndarray, means: np.ndarray, variances: np.ndarray) -> np.ndarray:
    """``log N(x_k; μ_i, diag σ²_i)`` for every row ``k`` of ``x`` (shape ``(n, d)``) and
    state ``i`` (``means``, ``variances``: shape ``(m, d)``); shape ``(n, m)``."""
    diff = x[:, None, :] - means[None, :, :]
    return -0.5 * np.sum(diff**2 / variances[None] + np.log(2 * np.pi * variances[None]), axis=2)


def save_model(model: TransitionModel, path: str | Path, overwrite: bool = False) -> Path:
    """Write ``model`` as JSON (plain lists), atomically; refuses to replace a file unless
    ``overwrite``."""
    text = json.dumps(model.to_dict(), indent=2)
    return write_file(Path(path), text.encode("utf-8"), overwrite)


def load_model(path: str | Path) -> TransitionModel:
    """Read a model written by :func:`save_model`."""
    path = Path(path)
    try:
        content = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise TaskrecError(f"{path}: not a readable transition model ({exc})") from None
    try:
        return TransitionModel.from_dict(content)
    except TaskrecError as exc:
        raise TaskrecError(f"{path}: {exc}") from None


def segment_descriptors(
    robot: Robot, motion: Motion, segments: Sequence[Segment], frames: Sequence[str]
) -> np.ndarray:
    """Where each segment's recognized stack takes each frame, from the segment's start.

    The segment's recognized stack (contacts, then its tasks in priority order, holds included)
    is re-executed from the segment's first configuration for the segment's duration
    (:func:`taskrec.replay.replay_stack`, gains capped at ``MAX_GAIN_STEP / dt``); a frame's
    descriptor is its position at the end of
    that replay minus its position at the start [m], world frame. A frame that no recognized
    task moves stays (almost) still, giving ~0. Working from the executed stack rather than from
    one task's target makes the descriptor independent of how the stack expresses a hand's
    motion (its position or pose, or its position relative to the other hand).

    Args:
        robot: The robot.
        motion: The segmented motion.
        segments: Its segments (:attr:`taskrec.segmentation.SegmentationResult.segments`).
        frames: Frames to follow, e.g. ``["left_hand", "right_hand"]``.

    Returns:
        Shape ``(len(segments), 3 * len(frames))``: per segment, each frame's (x, y, z)
        displacement in turn.
    """
    if not segments:
        raise TaskrecError("no segments to describe")
    ids = [robot.frame_id(f) for f in frames]
    lower, upper = position_limits(robot.model)
    data = robot.model.createData()
    out = np.zeros((len(segments), 3 * len(ids)))
    for k, seg in enumerate(segments):
        q0 = np.clip(motion.q[seg.first], lower, upper)
        duration = float(motion.t[seg.last] - motion.t[seg.first])
        if not seg.result.tasks or duration <= 0:
            continue
        stack = replay_stack(robot, _replayable(seg.result, motion.dt), q0, motion.dt)
        replayed = simulate(robot, q0, stack, motion.dt, duration)
        robot.compute_kinematics(replayed.q[0], data)
        before = [data.oMf[i].translation.copy() for i in ids]
        robot.compute_kinematics(replayed.q[-1], data)
        out[k] = np.concatenate(
            [data.oMf[i].translation - b for i, b in zip(ids, before, strict=True)]
        )
    return out


def _replayable(result: RecognitionResult, dt: float) -> RecognitionResult:
    """``result`` with every gain at most ``MAX_GAIN_STEP / dt``: a fit on a few noisy samples
    can give a gain the discrete loop cannot run (``gain x dt >= 1``); such a task reaches its
    target within a few steps, as it does at the largest runnable gain."""
    limit = MAX_GAIN_STEP / dt
    if all(t.gain is None or t.gain <= limit for t in result.tasks):
        return result
    tasks = [
        t if t.gain is None or t.gain <= limit else replace(t, gain=limit) for t in result.tasks
    ]
    return replace(result, tasks=tasks)


def align_states(
    segments: Sequence[Segment], phases: Sequence[tuple[float, float, str]]
) -> list[str]:
    """The ground-truth state of each segment: that of the phase it overlaps most in time.

    Args:
        segments: Recognized segments (``start``, ``end`` [s]).
        phases: True phases as ``(start, end, state)`` [s], contiguous, in time order.
    """
    if not phases:
        raise TaskrecError("no ground-truth phases to align segments with")
    out = []
    for seg in segments:
        overlaps = [max(0.0, min(seg.end, b) - max(seg.start, a)) for a, b, _ in phases]
        out.append(phases[int(np.argmax(overlaps))][2])
    return out


def time_accuracy(
    segments: Sequence[Segment],
    labels: Sequence[str],
    phases: Sequence[tuple[float, float, str]],
) -> tuple[float, float]:
    """Time [s] during which a segment's label equals the true phase's, and the total time
    the segments cover [s] (their ratio is the time-weighted accuracy)."""
    if len(labels) != len(segments):
        raise TaskrecError(f"{len(labels)} labels for {len(segments)} segments")
    right = 0.0
    for seg, label in zip(segments, labels, strict=True):
        for a, b, truth in phases:
            if truth == label:
                right += max(0.0, min(seg.end, b) - max(seg.start, a))
    total = sum(seg.end - seg.start for seg in segments)
    return right, total
