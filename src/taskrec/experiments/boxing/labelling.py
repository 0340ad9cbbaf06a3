"""Boxing sequences as labelled segments: simulated, segmented, each segment described by where
its recognized stack takes both hands and given its true state; the transition model trained on
them."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from taskrec.errors import TaskrecError
from taskrec.experiments.boxing.corpus import BoxingSequence
from taskrec.sequence.alignment import align_states
from taskrec.sequence.descriptors import segment_descriptors
from taskrec.sequence.segmentation import segment
from taskrec.sequence.segments import Segment
from taskrec.sequence.training import DEFAULT_PRIOR
from taskrec.sequence.transitions import DEFAULT_OUTLIER, TransitionModel

#: Frames whose displacement describes a segment
#: (:func:`taskrec.sequence.descriptors.segment_descriptors`).
DESCRIBED_FRAMES: tuple[str, ...] = ("left_hand", "right_hand")
#: Names of the descriptor's coordinates.
FEATURES: tuple[str, ...] = tuple(f"{f}.{a}" for f in DESCRIBED_FRAMES for a in "xyz")


@dataclass
class DescribedSequence:
    """A simulated, segmented and described boxing sequence.

    Attributes:
        sequence: The generated sequence.
        segments: Segments found by :func:`taskrec.sequence.segmentation.segment`.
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
    """Simulate ``sequence``, segment its motion (:func:`taskrec.sequence.segmentation.segment`,
    with the feet as contacts), describe each segment from its recognized stack and align the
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
    """A :class:`taskrec.sequence.transitions.TransitionModel` over the states of ``described``.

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
