"""Step 3 of recognition (:mod:`taskrec.recognition.pipeline`): the fits.

Each candidate's feature trajectory (:mod:`taskrec.recognition.features`) is fitted once by the
temporal model (eq. 5–9, :class:`taskrec.models.ExponentialModel` by default); a gaze
candidate's point is fitted with it (:mod:`taskrec.recognition.gaze_fit`), and a moving frame
candidate's target (:mod:`taskrec.recognition.frame_fit`). A candidate whose
feature varies by less than ``moving_snr`` times its noise σ (plus ``resolution``) does not
move: it can only be a *hold*. A moving candidate is also tested against the controller's law
directly below the prior constraints (:func:`taskrec.recognition.law.consistency`).
"""

from __future__ import annotations

import numpy as np

from taskrec.kinematics import FramePath
from taskrec.models.base import TemporalModel
from taskrec.recognition.candidates import Candidate
from taskrec.recognition.constraints import PriorConstraints
from taskrec.recognition.evidence import CandidateState
from taskrec.recognition.features import FeatureSeries, feature_noise
from taskrec.recognition.frame_fit import fit_frame_target, frame_series
from taskrec.recognition.gaze_fit import (
    default_point,
    depth_variants,
    fit_gaze_point,
    gaze_series,
    refine_depth,
)
from taskrec.recognition.law import consistency
from taskrec.recognition.observation import Observation
from taskrec.recognition.problem import Problem
from taskrec.recognition.settings import RecognitionSettings
from taskrec.recognition.simplify import Variants
from taskrec.robot import Robot
from taskrec.tasks.frame import DEFAULT_ROWS
from taskrec.velocity import JointVelocity


def fit_pool(
    robot: Robot,
    library: list[Candidate],
    prior: PriorConstraints,
    observed: Observation,
    model: TemporalModel,
) -> list[CandidateState]:
    """Every candidate of ``library`` not on the contacts, fitted (module doc), in the
    library's order."""
    problem, velocity, t = prior.problem, observed.velocity, observed.t
    series = prior.kinematics.series(robot, lambda c: not prior.on_contacts(robot, c))
    by_name = {s.name: s for s in series}
    pool: list[CandidateState] = []
    for candidate in library:
        if prior.on_contacts(robot, candidate):
            continue
        if candidate.kind == "gaze":
            path = prior.paths[candidate.frames[0]]
            s = _gaze_candidate(candidate, t, path, problem, velocity)
        elif candidate.kind == "frame":
            path = prior.kinematics.candidate_path(robot, candidate)
            s = _frame_candidate(by_name[candidate.name], t, path, velocity, problem.settings)
        else:
            s = by_name[candidate.name]
        pool.append(fit_series(s, t, velocity, model, problem.settings))
    for cand in pool:
        if cand.moving:  # a hold's place is the top: it needs no test of the law
            cand.top = consistency(problem, cand.series, problem.basis0)
    return pool


def fit_series(
    series: FeatureSeries,
    t: np.ndarray,
    velocity: JointVelocity,
    model: TemporalModel,
    settings: RecognitionSettings,
) -> CandidateState:
    """Fit a candidate's series (times ``t`` [s] from 0), or mark it as not moving; sets the
    series' noise σ from the velocity noise."""
    if not _moves(series, velocity, settings):
        return CandidateState(series, None, False)
    values = series.values
    variation = float(np.sqrt(np.mean((values - values.mean(axis=0)) ** 2)))
    # 1 - R² that noise alone leaves to a perfect model: Σσ² T / Σ‖y - ȳ‖².
    noise_score = float(np.sum(series.sigma**2) / (variation**2 * values.shape[1]))
    fit = model.fit(t, values, period=velocity.period)
    return CandidateState(series, fit, True, noise_score=noise_score)


def _moves(series: FeatureSeries, velocity: JointVelocity, settings: RecognitionSettings) -> bool:
    """True when the feature travels from its initial value by more than ``moving_snr`` times
    its noise σ plus ``resolution`` (RMS over samples and components); sets the series' σ."""
    series.sigma = feature_noise(series.jacobians, velocity.sigma_q)
    travel = float(np.sqrt(np.mean(series.values**2)))  # from the initial value: values[0] = 0
    noise = float(np.sqrt(np.mean(series.sigma**2)))
    return travel > settings.moving_snr * noise + settings.resolution


def _frame_candidate(
    still: FeatureSeries,
    t: np.ndarray,
    path: FramePath,
    velocity: JointVelocity,
    settings: RecognitionSettings,
) -> FeatureSeries:
    """A frame candidate's series: ``still`` (its target at the initial value) when the frame
    does not move, else the series at its fitted target
    (:func:`taskrec.recognition.frame_fit.fit_frame_target`)."""
    if not _moves(still, velocity, settings):
        return still
    dims = still.candidate.dims or DEFAULT_ROWS
    return frame_series(still.candidate, path, fit_frame_target(t, path, dims).target)


def _gaze_candidate(
    candidate: Candidate,
    t: np.ndarray,
    path: FramePath,
    problem: Problem,
    velocity: JointVelocity,
) -> FeatureSeries:
    """The gaze candidate's series, its point fitted when the frame turns (image-plane fit,
    then the depth that best follows the controller's law below the prior constraints,
    :func:`taskrec.recognition.gaze_fit.refine_depth`)."""
    settings = problem.settings
    rotation = feature_noise(path.jacobians[:, 3:], velocity.sigma_q)
    angles = np.array([np.linalg.norm(r[:, 0] - path.rotations[0][:, 0]) for r in path.rotations])
    if float(angles.max()) <= settings.moving_snr * float(np.linalg.norm(rotation)) + (
        settings.resolution
    ):
        return gaze_series(candidate, path, default_point(path))

    def law_residual(series: FeatureSeries) -> tuple[float, float]:
        test = consistency(problem, series, problem.basis0)
        return test.residual, test.noise

    point = refine_depth(candidate, path, fit_gaze_point(t, path).point, law_residual)
    return gaze_series(candidate, path, point)


def gaze_variants(prior: PriorConstraints, observed: Observation, model: TemporalModel) -> Variants:
    """For :func:`taskrec.recognition.simplify.simplify`: a moving gaze candidate with its point
    moved along its line of sight to the depths of
    :data:`taskrec.recognition.gaze_fit.VARIANT_DEPTHS` (the depth is what the fits leave
    loose), each fitted and tested like the candidate; no variants for other candidates.
    Cached per candidate."""
    problem, velocity, t = prior.problem, observed.velocity, observed.t
    cache: dict[str, list[CandidateState]] = {}

    def variants(cand: CandidateState) -> list[CandidateState]:
        point = cand.series.point
        if cand.series.kind != "gaze" or not cand.moving or point is None:
            return []
        if cand.name not in cache:
            candidate = cand.series.candidate
            path = prior.paths[candidate.frames[0]]
            out = []
            for other_point in depth_variants(path, point):
                series = gaze_series(candidate, path, other_point)
                other = fit_series(series, t, velocity, model, problem.settings)
                if other.moving:  # a variant of a moving candidate moves too
                    other.top = consistency(problem, other.series, problem.basis0)
                    out.append(other)
            cache[cand.name] = out
        return cache[cand.name]

    return variants
