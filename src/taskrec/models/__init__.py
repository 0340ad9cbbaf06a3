"""Temporal models of task trajectories (one model per module, all :class:`TemporalModel`)."""

from taskrec.models.base import Fit, TemporalModel
from taskrec.models.exponential import ExponentialModel, first_guess, solve_offset

__all__ = ["ExponentialModel", "Fit", "TemporalModel", "first_guess", "solve_offset"]
