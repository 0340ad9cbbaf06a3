"""Second-order tasks: a candidate whose feature follows ``ë = -Kp e - Kd ė`` (the task of an
inverse-dynamics controller such as TSID) rather than ``ė = -λ e``.

After the exponential fits (step 2 of :mod:`taskrec.recognition.pipeline`), each moving
candidate that its exponential does not explain down to the noise is also fitted by the PD
model (:class:`taskrec.models.pd.PDModel`), and keeps whichever of the two its evidence
prefers: the smaller BIC (:func:`taskrec.models.evidence.compare_evidence`), which charges the
PD model for its extra parameters. A candidate the exponential explains down to the noise
shows no sign of a second order, so it is not fitted again (nothing could be gained, and the
residuals of two exact fits only differ by rounding).

A second-order task does not follow the first-order controller law that
:mod:`taskrec.recognition.law` tests, so it is placed by its own fit: when its PD fit explains
it down to the noise it is realized exactly, as the tasks of one weighted level are.
"""

from __future__ import annotations

import numpy as np

from taskrec.errors import TaskrecError
from taskrec.models.evidence import compare_evidence
from taskrec.models.pd import PDModel
from taskrec.recognition.evidence import CandidateState, fit_full

#: The model name of a PD fit.
PD = "pd"


def is_second_order(cand: CandidateState) -> bool:
    """True for a moving candidate whose kept fit is the PD model's."""
    return cand.moving and cand.fit is not None and cand.fit.model == PD


def refit_second_order(pool: list[CandidateState], t: np.ndarray, period: float) -> None:
    """Fit the PD model to every moving candidate of ``pool`` its exponential does not explain
    down to the noise, and keep the PD fit where BIC prefers it (module doc; in place).
    ``t`` are the decision times [s] from 0 and ``period`` the sampling period [s]."""
    model = PDModel()
    for cand in pool:
        if not cand.moving or cand.fit is None or fit_full(cand):
            continue
        try:
            second = model.fit(t, cand.series.values, period=period)
        except TaskrecError:
            continue
        if compare_evidence([cand.fit, second]).best == 1:
            cand.fit = second
