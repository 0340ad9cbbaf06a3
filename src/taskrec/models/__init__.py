"""Temporal models of task trajectories (one model per module, all :class:`TemporalModel`)."""

from taskrec.models.base import Fit, TemporalModel
from taskrec.models.exponential import ExponentialModel, first_guess, solve_offset
from taskrec.models.flash_hogan import FlashHoganModel
from taskrec.models.jerk_stages import JerkStages, JerkStagesModel
from taskrec.models.minimum_jerk import ReachEstimate, estimate_reach, minimum_jerk_profile

__all__ = [
    "ExponentialModel",
    "Fit",
    "FlashHoganModel",
    "JerkStages",
    "JerkStagesModel",
    "ReachEstimate",
    "TemporalModel",
    "estimate_reach",
    "first_guess",
    "minimum_jerk_profile",
    "solve_offset",
]
