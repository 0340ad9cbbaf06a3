"""Transitions between stacks: an HMM over the recognized stacks of a segmented motion.

Section V.B of the paper: a long motion is a sequence of stack-of-tasks instances, and which
instance follows which is itself structured (a jab is often followed by a cross). After
:func:`taskrec.sequence.segmentation.segment` has cut a motion into segments and recognized each
one's stack, this module labels the segments with stack-instance **states** using

* **emissions**: a descriptor of each segment computed from its recognized stack
  (:func:`segment_descriptors`: where the recognized stack takes each tracked frame over the
  segment, found by re-executing it, :mod:`taskrec.recognition.replay`), modelled per state by a
  Gaussian with a diagonal covariance (a variance floor keeps a state seen once or a coordinate
  that never varies from becoming a Dirac) and, with a small weight ``outlier``, a broad
  Gaussian around the same mean (standard deviation ``outlier_std``). Recognition sometimes adds
  a spurious task whose replay throws a hand far off (an elbow target 0.7 m above the elbow,
  fitted on a short segment); the broad component keeps such a segment from going to whichever
  state is least improbable under tight Gaussians, and lets its neighbours, through the
  transitions, decide;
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

Decoding needs hmmlearn, an optional dependency (``pip install 'taskrec[sequence]'``). The
estimates are in :mod:`taskrec.sequence.training`, the descriptors in
:mod:`taskrec.sequence.descriptors` and the ground-truth alignment in
:mod:`taskrec.sequence.alignment`.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from taskrec.errors import TaskrecError
from taskrec.outputs import write_file
from taskrec.sequence.hmm import hmmlearn_model, log_gaussian
from taskrec.sequence.training import (
    DEFAULT_MIN_VARIANCE,
    DEFAULT_PRIOR,
    estimate_transitions,
    state_moments,
    training_descriptors,
)
from taskrec.text_files import load_json

__all__ = [
    "DEFAULT_OUTLIER",
    "DEFAULT_OUTLIER_STD",
    "MODEL_FORMAT",
    "TransitionModel",
    "load_model",
    "save_model",
]

#: Weight of each state's broad outlier component.
DEFAULT_OUTLIER = 0.01
#: Standard deviation [descriptor units, m for hand displacements] of the outlier component:
#: about the reach of a punch.
DEFAULT_OUTLIER_STD = 0.3
#: Version of the JSON layout written by :meth:`TransitionModel.to_dict`.
MODEL_FORMAT = "taskrec-transitions-1"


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
        x = training_descriptors(descriptors, states, min_variance)
        names = sorted({label for seq in states for label in seq})
        names, start, transitions = estimate_transitions(
            states if chains is None else chains, names, prior
        )
        labels = np.array([label for seq in states for label in seq])
        means, variances, frequencies = state_moments(x, labels, names, min_variance)
        d = x.shape[1]
        feature_names = list(features) if features is not None else [f"x{i}" for i in range(d)]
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
        tight = log_gaussian(x, self.means, self.variances)
        if self.outlier == 0:
            return tight
        broad = log_gaussian(x, self.means, np.full_like(self.variances, self.outlier_std**2))
        return np.logaddexp(np.log1p(-self.outlier) + tight, np.log(self.outlier) + broad)

    def hmm(self) -> Any:
        """The hmmlearn model with these parameters (nothing left to initialize or re-estimate):
        a ``GaussianHMM`` (diagonal covariances), or with ``outlier > 0`` a ``GMMHMM`` whose
        two components per state are the Gaussian and the broad one."""
        return hmmlearn_model(
            self.start, self.transitions, self.means, self.variances, self.outlier, self.outlier_std
        )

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


def save_model(model: TransitionModel, path: str | Path, overwrite: bool = False) -> Path:
    """Write ``model`` as JSON (plain lists), atomically; refuses to replace a file unless
    ``overwrite``."""
    text = json.dumps(model.to_dict(), indent=2)
    return write_file(Path(path), text.encode("utf-8"), overwrite)


def load_model(path: str | Path) -> TransitionModel:
    """Read a model written by :func:`save_model`."""
    path = Path(path)
    content = load_json(path, TaskrecError)  # a regular, bounded UTF-8 file of plain JSON
    try:
        return TransitionModel.from_dict(content)
    except TaskrecError as exc:
        raise TaskrecError(f"{path}: {exc}") from None
