"""What recognition knows of each candidate while it recognizes (steps 2 to 5 of
:mod:`taskrec.recognition.pipeline`): its feature series, its fit, whether it moves, whether it
follows the controller's law directly below the prior constraints, and the selection's
bookkeeping; with the thresholds that decide when a candidate is explained down to the noise.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from taskrec.models.base import Fit
from taskrec.recognition.features import FeatureSeries
from taskrec.recognition.law import Consistency

#: A fit within this multiple of its noise-only score (plus ``SCORE_FLOOR``) explains its
#: trajectory fully: a perfect model leaves the noise's share ``Σσ²T / Σ‖y - ȳ‖²`` give or take
#: a few percent over hundreds of samples; the margin covers the σ estimate's error.
NOISE_SCORE_MARGIN = 2.0
SCORE_FLOOR = 1e-5


@dataclass
class CandidateState:
    """A candidate during recognition: its series, fit and selection bookkeeping.

    Attributes:
        series: The candidate's feature along the motion (:mod:`taskrec.recognition.features`).
        fit: Its temporal model's fit; None when it does not move.
        moving: False for a candidate whose feature stays within its noise (a hold).
        explained: Share of the motion's energy it removed when it was selected.
        noise_score: ``1 - R²`` that noise alone leaves to a perfect model.
        selected: 1 for the first task the selection pushed, 2 for the next... (0: not).
        top: Its controller-law test directly below the prior constraints (moving ones).
        first_order: Its exponential fit while a second-order fit replaces it
            (:mod:`taskrec.recognition.second_order`); None otherwise.
        second_order: Its PD fit when evidence prefers it to the exponential, kept aside
            until the motion is recognized as second order; None otherwise.
        alternatives: Candidates that explain the same motion as well when it was selected
            (:func:`taskrec.recognition.selection.alternatives`).
        law_at_selection: The selection pushed it because it follows the controller's law
            below some of the tasks selected before it (:func:`~taskrec.recognition.selection.
            best_candidate`).
    """

    series: FeatureSeries
    fit: Fit | None
    moving: bool
    explained: float = 0.0
    noise_score: float = 0.0
    selected: int = 0
    top: Consistency | None = None
    first_order: Fit | None = None
    second_order: Fit | None = None
    alternatives: list[CandidateState] = field(default_factory=list)
    law_at_selection: bool = False

    @property
    def name(self) -> str:
        """The candidate's name (``kind:frames``, as in the candidate library)."""
        return self.series.name

    @property
    def score(self) -> float:
        """Its fit's normalized residual ``1 - R²`` (dimensionless; infinite when not fitted)."""
        return self.fit.score if self.fit is not None else np.inf


def fit_full(cand: CandidateState) -> bool:
    """A moving candidate whose model leaves no more than the noise does (module constants)."""
    return cand.moving and cand.score <= NOISE_SCORE_MARGIN * cand.noise_score + SCORE_FLOOR


def fully_explained(cand: CandidateState) -> bool:
    """A moving candidate explained down to the noise by its temporal model, or by the
    controller's law directly below the contacts (a task the controller damps is not a pure
    exponential, but follows that law)."""
    return fit_full(cand) or (cand.moving and cand.top is not None and cand.top.consistent)


def evidence_rank(cand: CandidateState) -> int:
    """0 for a hold or a candidate its temporal model explains down to the noise (the paper's
    evidence), 1 for one accepted only because it follows the controller's law."""
    return 0 if not cand.moving or fit_full(cand) else 1
