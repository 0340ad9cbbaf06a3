"""Second-order tasks: a candidate whose feature follows ``ë = -Kp e - Kd ė`` (the task of an
inverse-dynamics controller such as TSID) rather than ``ė = -λ e``.

When the first-order stack does not hold (below), each moving candidate that its exponential
(step 2 of :mod:`taskrec.recognition.pipeline`) does not explain down to the noise is fitted
by the PD model (:class:`taskrec.models.pd.PDModel`) twice, with ``Kp`` and ``Kd`` free and
critically damped (``ζ = 1`` imposed, ``Kd = 2√Kp``: one gain, the usual tuning of a task that
should not overshoot), and the fit of the three with the smallest BIC
(:func:`taskrec.models.evidence.compare_evidence`, which charges each parameter) is kept aside
when it is a PD one. Under noise a free ``Kd`` is fitted to the noise as much as to the law
(σ = 1e-3 rad left the TSID dev draws' gains 3 % off at the median, the worse of ``Kp`` and
``Kd``): where imposing ``ζ = 1`` costs less than the parameter it saves, the data give no
evidence of another damping, and ``Kd`` follows ``Kp``; a task that overshoots or creeps keeps
its own. A candidate the exponential explains down to the noise shows no sign of a second
order, so it is not fitted again.

Which order the motion has is decided for the whole stack, not per candidate: a lower task of a
first-order stack is no exponential either (the tasks above block it), and a PD response, two
poles with a free initial velocity per component, fits such a feature better by its
flexibility alone. So the motion is recognized first order first, the simpler hypothesis; only
when that stack does not hold (motion left unexplained, or a task that follows neither its
model nor the controller's law) is it recognized again with the PD fits in place
(:func:`use_second_order`), and that stack is kept when it holds.

That second selection pushes only candidates with evidence (``Problem.evidence_only``): a hold,
a task its model explains down to the noise, or a first-order task that follows the law; it
never falls back on the paper's last resort, the best-fitted candidate, and stops instead,
leaving the rest unexplained (``complete`` False). The reason is what a second-order motion
leaves below its tasks: an inverse-dynamics controller's posture regularizer is a slow PD
(TSID's), which keeps no invariant (:mod:`taskrec.recognition.regularizer`), and the paper's
rule would invent tasks for its motion (an elbow, the torso, a pose of the other hand, fitted to
1e-3 at best). Its PD law does hold where the tasks leave the joints free
(:mod:`taskrec.recognition.pd_regularizer`), and it decides the verdict and gives a PD task
without evidence by its fit the controller's law as its evidence
(:mod:`taskrec.recognition.regularizer_evidence`: the second-order selection pushes such a task
when, with it and the holds its motion makes eligible, the motion left follows the law with a
damping it needs, and without it does not; the simplification lets such a fit merge two tasks or
stand for a look-alike while the law holds), but not the stop or the simplification's drop test:
its weak-form test has little power against a slow task left out (on ten dev draws, as the stop
it took recall at σ = 1e-3 from 0.84 to 0.60, and in the simplification it dropped a slow CoM at
σ = 0). Without the damping required, the law's evidence took an undamped drift (one joint's
slow sine, ``Kd`` ≈ 0) for the regularizer's pull. When neither stack holds, the two are
compared as the result would report them (:func:`taskrec.recognition.pipeline._with_evidence`):
the tasks without evidence or support left out, each stack ordered again without them, since a
task's evidence is tested below the tasks before it. The second-order stack is kept if it is a
second-order hypothesis and leaves less of the motion's energy below its tasks than the
first-order one. It is one when it reports a PD task and either each of its tasks had evidence
as selected, or each moving task it reports is a PD one: one controller runs one order, and a
reading that mixes exponentials and PD fits once a task without evidence is left out is the
first-order hypothesis with a PD fit's flexibility (two poles, a free initial velocity) standing
in for the damping it does not model (our own SoT's damped tasks at σ = 1e-3 read so gave a head
orientation, the CoM and a hands' relative position that no controller ran). Compared before the
leave-out, a TSID motion's second-order reading with one task without evidence (a hand's pose, 1
- R² = 9e-4 under its PD fit) was refused though its other PD tasks explain four fifths of the
motion and the first-order reading one twentieth. A partial stack of supported tasks then says
more than a complete one of invented tasks. (Without a second-order task left it is the
first-order hypothesis with tasks left out, and the first-order stack stands.)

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
    """Fit the PD model, free and critically damped, to every moving candidate of ``pool`` its
    exponential does not explain down to the noise, and keep the PD fit of smaller BIC aside
    (``second_order``) where BIC prefers it to the exponential (module doc; in place). ``t``
    are the decision times [s] from 0 and ``period`` the sampling period [s]."""
    models = (PDModel(), PDModel(critically_damped=True))
    for cand in pool:
        if not cand.moving or cand.fit is None or fit_full(cand):
            continue
        try:
            fits = [model.fit(t, cand.series.values, period=period) for model in models]
        except TaskrecError:
            continue
        best = compare_evidence([cand.fit, *fits]).best
        if best > 0:
            cand.second_order = fits[best - 1]


def has_second_order(pool: list[CandidateState]) -> bool:
    """True when some candidate of ``pool`` has a PD fit its evidence prefers."""
    return any(cand.second_order is not None for cand in pool)


def use_second_order(pool: list[CandidateState], second: bool) -> None:
    """Put the PD fits kept aside in place of the exponential ones (``second``), or back
    (in place)."""
    for cand in pool:
        if cand.second_order is None:
            continue
        if second and cand.first_order is None:
            cand.first_order, cand.fit = cand.fit, cand.second_order
        elif not second and cand.first_order is not None:
            cand.fit, cand.first_order = cand.first_order, None
