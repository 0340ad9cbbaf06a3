"""Temporal models of task trajectories (one model per module, all :class:`TemporalModel`).

The names are imported on first use, so that ``taskrec.models.base`` loads without SciPy.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from taskrec import _lazy

if TYPE_CHECKING:
    from taskrec.models.base import Fit, TemporalModel
    from taskrec.models.evidence import Evidence, compare_evidence, parameter_count
    from taskrec.models.exponential import ExponentialModel, first_guess, solve_offset
    from taskrec.models.flash_hogan import FlashHoganModel
    from taskrec.models.jerk_stages import JerkStages, JerkStagesModel
    from taskrec.models.minimum_jerk import ReachEstimate, estimate_reach, minimum_jerk_profile
    from taskrec.models.pd import PDModel, PDParams, pd_response

#: Public name -> the module that defines it.
_EXPORTS: dict[str, str] = {
    "Fit": "taskrec.models.base",
    "TemporalModel": "taskrec.models.base",
    "Evidence": "taskrec.models.evidence",
    "compare_evidence": "taskrec.models.evidence",
    "parameter_count": "taskrec.models.evidence",
    "ExponentialModel": "taskrec.models.exponential",
    "first_guess": "taskrec.models.exponential",
    "solve_offset": "taskrec.models.exponential",
    "FlashHoganModel": "taskrec.models.flash_hogan",
    "JerkStages": "taskrec.models.jerk_stages",
    "JerkStagesModel": "taskrec.models.jerk_stages",
    "ReachEstimate": "taskrec.models.minimum_jerk",
    "estimate_reach": "taskrec.models.minimum_jerk",
    "minimum_jerk_profile": "taskrec.models.minimum_jerk",
    "PDModel": "taskrec.models.pd",
    "PDParams": "taskrec.models.pd",
    "pd_response": "taskrec.models.pd",
}

__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = _lazy.exports(__name__, _EXPORTS)
