"""Gains and targets of the recognized tasks from every sample (the end of
:mod:`taskrec.recognition.pipeline`).

Recognition looks for tasks on the decision grid (one sample every
``RecognitionSettings.decision_step``: one in ten at 200 Hz), where each candidate's feature,
its Jacobian and the projections of the selection are computed. A task's gain and target,
though, are estimates, and under encoder noise their error falls as ``1/√n`` with the number of
samples fitted: on the grid they use a tenth of what the motion has. Once the stack is known,
each task whose gain and target come from its temporal model (estimate ``fit``, or ``pd`` for a
second-order task) is fitted again to its feature at every sample, by the same model (for a PD
task, the variant its evidence chose: free or critically damped), and the result reports that
fit's gain, target and law. Its score (``1 - R²``) stays the grid's: that is the evidence the
task was selected, rated and left in the stack on. Features that depend on a fitted point or
target (a gaze, a frame task in its local axes) keep the grid's fit, as do the gains the
controller's law gives (``hierarchy``) and holds.
"""

from __future__ import annotations

from taskrec.errors import TaskrecError
from taskrec.models.base import Fit, TemporalModel
from taskrec.models.pd import PDModel, PDParams
from taskrec.motion import Motion
from taskrec.recognition.evidence import CandidateState
from taskrec.recognition.features import feature_values
from taskrec.recognition.priority import Estimate, estimate_from_fit
from taskrec.robot import Robot

#: Estimates that come from the task's temporal model.
MODEL_SOURCES = ("fit", "pd")
#: Kinds whose feature is fitted around a point or target of its own (kept on the grid).
FITTED_FEATURES = ("gaze", "frame")


def at_full_rate(
    robot: Robot,
    motion: Motion,
    ordered: list[CandidateState],
    estimates: dict[str, Estimate],
    model: TemporalModel,
    period: float,
) -> tuple[dict[str, Estimate], dict[str, Fit]]:
    """``estimates`` with the gain and final value (same priority) of each task of ``ordered``
    whose estimate comes from its temporal model, from its fit at every sample of ``motion``
    (module doc), and those fits by task name: by ``model``, the recognition's, or by the PD
    model as the task's grid fit was; ``period`` is the sampling period [s]."""
    refit = [
        cand
        for cand in ordered
        if cand.moving
        and cand.fit is not None
        and estimates[cand.name].source in MODEL_SOURCES
        and cand.series.kind not in FITTED_FEATURES
    ]
    if not refit or len(motion) <= len(ordered[0].series.values):
        return estimates, {}
    values = feature_values(robot, motion, [cand.series.candidate for cand in refit])
    t = motion.t - motion.t[0]
    fits: dict[str, Fit] = {}
    for cand, series in zip(refit, values, strict=True):
        try:
            fits[cand.name] = _same_model(cand, model).fit(t, series, period=period)
        except TaskrecError:
            continue  # the grid's fit stands
    refined = {name: estimate_from_fit(fit, estimates[name].priority) for name, fit in fits.items()}
    return estimates | refined, fits


def _same_model(cand: CandidateState, model: TemporalModel) -> TemporalModel:
    """The model the task's grid fit was made with: the PD model (its variant) for a PD fit,
    else ``model``."""
    assert cand.fit is not None
    params = cand.fit.params
    if isinstance(params, PDParams):
        return PDModel(critically_damped=params.critically_damped, scheme=params.scheme)
    return model
