"""Moving tasks that are holds (the end of step 5 of :mod:`taskrec.recognition.pipeline`).

A moving task whose estimated target is its initial value (offset within ``moving_snr`` noise σ
plus ``resolution``, the test of a moving feature, :func:`taskrec.recognition.fits.fit_series`)
is a hold that higher tasks or the controller's damping keep from holding exactly, and is
reported as one.
"""

from __future__ import annotations

import numpy as np

from taskrec.recognition.evidence import CandidateState
from taskrec.recognition.priority import HOLD, Estimate
from taskrec.recognition.settings import RecognitionSettings


def _holds_its_value(
    cand: CandidateState, estimate: Estimate, settings: RecognitionSettings
) -> bool:
    """True for a task whose estimated target is its initial value: it moves a little only
    because the tasks above it (or the controller's damping) keep it from holding exactly, so it
    is a hold. The test is the one for a feature that moves, applied to the target's offset from
    the initial value instead of the travel: RMS over components within ``moving_snr`` noise σ
    plus ``resolution``."""
    if estimate.final is None or cand.series.sigma.size == 0:
        return False
    offset = float(np.sqrt(np.mean(np.asarray(estimate.final, dtype=float) ** 2)))
    noise = float(np.sqrt(np.mean(cand.series.sigma**2)))
    return offset <= settings.moving_snr * noise + settings.resolution


def with_holds(
    ordered: list[CandidateState], estimates: dict[str, Estimate], settings: RecognitionSettings
) -> dict[str, Estimate]:
    """``estimates`` (by name) with every moving task of ``ordered`` that holds its value
    (:func:`_holds_its_value`) turned into a hold at the same priority (source :data:`HOLD`, no
    gain or target)."""
    out = dict(estimates)
    for cand in ordered:
        estimate = estimates[cand.name]
        if cand.moving and _holds_its_value(cand, estimate, settings):
            out[cand.name] = Estimate(estimate.priority, None, None, HOLD)
    return out
