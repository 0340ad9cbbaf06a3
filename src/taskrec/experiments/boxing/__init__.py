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
joint limits with every jitter (see :func:`taskrec.robot.limit_margin`): the torso pitch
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
(:func:`taskrec.sequence.segmentation.segment`), each segment described by where its recognized
stack takes both hands (:func:`taskrec.sequence.descriptors.segment_descriptors`, ``FEATURES``)
and given the state of the true phase it overlaps most; a
:class:`taskrec.sequence.transitions.TransitionModel` trained on some sequences labels the
segments of the others by Viterbi decoding.

Modules: :mod:`~taskrec.experiments.boxing.punches` (the punches, the guard and
:class:`BoxingSettings`), :mod:`~taskrec.experiments.boxing.corpus` (drawing sequences),
:mod:`~taskrec.experiments.boxing.labelling` (segments, descriptors, training) and
:mod:`~taskrec.experiments.boxing.accuracy` (scoring held-out sequences).
"""

from __future__ import annotations

from taskrec.experiments.boxing.accuracy import (
    boxing_accuracy,
)
from taskrec.experiments.boxing.corpus import (
    BoxingSequence,
    Phase,
    boxing_corpus,
    boxing_sequence,
    guard_points,
)
from taskrec.experiments.boxing.labelling import (
    DESCRIBED_FRAMES,
    FEATURES,
    DescribedSequence,
    describe_sequence,
    train_model,
)
from taskrec.experiments.boxing.punches import (
    GAZE_POINT,
    GUARD,
    GUARD_GAIN,
    GUARD_OFFSET,
    LABELS,
    PUNCH_GAIN,
    PUNCH_HAND,
    PUNCH_OFFSET,
    PUNCH_START,
    PUNCH_TRANSITIONS,
    PUNCHES,
    BoxingSettings,
    label_of,
)

__all__ = [
    "DESCRIBED_FRAMES",
    "FEATURES",
    "GAZE_POINT",
    "GUARD",
    "GUARD_GAIN",
    "GUARD_OFFSET",
    "LABELS",
    "PUNCHES",
    "PUNCH_GAIN",
    "PUNCH_HAND",
    "PUNCH_OFFSET",
    "PUNCH_START",
    "PUNCH_TRANSITIONS",
    "BoxingSequence",
    "BoxingSettings",
    "DescribedSequence",
    "Phase",
    "boxing_accuracy",
    "boxing_corpus",
    "boxing_sequence",
    "describe_sequence",
    "guard_points",
    "label_of",
    "train_model",
]
