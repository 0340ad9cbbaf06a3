"""Hand-built recognition problems for unit tests of the selection's later steps: a few joints,
constant Jacobian rows, a velocity chosen per test, and almost no noise."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from taskrec.models.base import Fit
from taskrec.models.exponential import ExponentialParams
from taskrec.recognition import projection as proj
from taskrec.recognition.candidates import Candidate
from taskrec.recognition.evidence import CandidateState
from taskrec.recognition.features import FeatureSeries
from taskrec.recognition.law import Consistency
from taskrec.recognition.problem import Problem
from taskrec.recognition.settings import RecognitionSettings

#: Samples, sampling period [s] and velocity noise σ [rad/s] of every synthetic problem.
SAMPLES = 50
DT = 0.01
SIGMA = 1e-6


def problem(v: np.ndarray) -> Problem:
    """The problem of the joint velocity ``v`` ``(T, nv)`` with no prior constraint."""
    samples, nv = v.shape
    weights = np.full(samples, DT)
    sigma_v = np.full((samples, nv), SIGMA)
    basis0 = proj.initial_basis(None, nv, samples)
    total = proj.energy(weights, v)
    noise = float(np.sum(weights * np.sum(sigma_v**2, axis=1)))
    return Problem(v, weights, sigma_v, basis0, total, RecognitionSettings(), noise)


def constant(velocity: Sequence[float]) -> np.ndarray:
    """A constant joint velocity, shape ``(SAMPLES, nv)``."""
    return np.tile(np.asarray(velocity, dtype=float), (SAMPLES, 1))


def state(
    candidate: Candidate,
    rows: Sequence[Sequence[float]],
    moving: bool = True,
    score: float | None = None,
    explained: float = 0.0,
    selected: int = 0,
    values: np.ndarray | None = None,
    law: bool = True,
) -> CandidateState:
    """A candidate with constant (normalized) Jacobian ``rows`` ``(m, nv)``: a hold when not
    ``moving``; otherwise fitted with ``score`` (1 - R²; None: no fit) and, when ``law``, known
    to follow the controller's law at the top (so explained down to the noise)."""
    jac = np.asarray(rows, dtype=float)
    jac = jac / np.linalg.norm(jac, axis=1, keepdims=True)
    m = jac.shape[0]
    series_values = np.zeros((SAMPLES, m)) if values is None else values
    jacobians = np.broadcast_to(jac, (SAMPLES, *jac.shape)).copy()
    series = FeatureSeries(candidate, series_values, jacobians, np.zeros(m))
    series.sigma = np.full(m, SIGMA)
    fit = None
    if moving and score is not None:
        params = ExponentialParams(2.0, np.zeros(m), np.full(m, 0.3), 2.0, 0.005, 2.0)
        fit = Fit("exponential", params, series_values, 0.0, score)
    top = Consistency(0.0, 1.0, 2.0, np.zeros(m)) if moving and law else None
    return CandidateState(series, fit, moving, explained, selected=selected, top=top)
