"""How likely a recognized task is to be one the controller ran: a confidence in [0, 1] from the
task's evidence (:mod:`taskrec.recognition.verdict`).

Three numbers measure the evidence of a moving task; each is a ratio to what noise alone
would give, so none depends on the motion's units or length:

* ``fit``: how far its temporal model's residual is above what noise alone leaves a perfect
  model, ``(1 - R²) / (noise score + SCORE_FLOOR / 2)`` (about 1 for a true task; at most
  ``NOISE_SCORE_MARGIN`` for one the model explains down to the noise, far above for one it
  does not);
* ``signal``: how much the feature moves against its noise, ``1 / noise score`` (a feature that
  barely moves fits "down to its noise" whatever the model: its evidence is weak);
* ``support``: what the task alone explains of the motion, given the rest of the stack,
  against the significance threshold of that share, ``(E_without - E_with) / (κ (N_without -
  N_with) + ε E_0)`` (independent of the order tasks were selected in; below 1, the rest of the
  stack explains the same motion without it).

A hold has ``support`` only (a still feature has no fit). The confidence is a logistic function
of the evidence class and the logarithms of these numbers (:data:`WEIGHTS`), whose weights are
fitted on the dev split of ``benchmarks/recognition.py`` over every generator and noise level
(``--calibrate``, which prints them), and whose calibration the test split measures: of the
tasks reported with confidence at least ``p``, the share that are true.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from taskrec.recognition.evidence import SCORE_FLOOR

#: Logarithms are clipped to this range (decades), so that one extreme number cannot decide.
LOG_RANGE = 6.0

#: Weights of :func:`confidence`: one intercept per evidence class, then per decade of ``fit``,
#: ``signal`` and ``support`` (module doc). Fitted by ``benchmarks/calibration.py --fit`` on the
#: 2198 tasks recognized on the dev split (taskrec, pink, placo and TSID at σ = 0, 1e-4 and
#: 1e-3 rad, and the random joint splines of ``benchmarks/unexplained.py``), then frozen.
WEIGHTS: dict[str, float] = {
    "model": -1.578,
    "law": -0.435,
    "none": -2.417,
    "hold": 0.162,
    "fit": -0.702,
    "signal": 0.185,
    "support": 1.505,
}


#: Evidence classes weighted as another: the tasks of a weighted level
#: (:mod:`taskrec.recognition.weighted_levels`) follow a controller's law, like ``law`` tasks,
#: and too few of them are recognized on the dev split to fit an intercept of their own.
CLASS_OF = {"weighted": "law"}


@dataclass(frozen=True)
class EvidenceNumbers:
    """The evidence of one recognized task (module doc).

    Attributes:
        evidence: ``model``, ``law``, ``none`` or ``hold``.
        fit: Its model's residual over what noise leaves (None for a hold).
        signal: Its feature's variation over its noise (None for a hold).
        support: What it alone explains over that share's significance threshold.
    """

    evidence: str
    fit: float | None
    signal: float | None
    support: float


def numbers(
    evidence: str, score: float | None, noise_score: float, support: float
) -> EvidenceNumbers:
    """The evidence numbers of a task with fit ``score`` (``1 - R²``; None for a hold), the
    score noise alone gives ``noise_score``, and its ``support``."""
    if evidence == "hold" or score is None:
        return EvidenceNumbers(evidence, None, None, support)
    fit = score / (noise_score + 0.5 * SCORE_FLOOR)
    return EvidenceNumbers(evidence, fit, 1.0 / max(noise_score, 1e-300), support)


def decades(value: float | None) -> float:
    """``log10(value)`` clipped to ``±LOG_RANGE`` (0 for None)."""
    if value is None:
        return 0.0
    return max(-LOG_RANGE, min(LOG_RANGE, math.log10(max(value, 1e-300))))


def confidence(evidence: EvidenceNumbers, weights: dict[str, float] | None = None) -> float:
    """The probability that the task is true (module doc), in [0, 1]."""
    weights = WEIGHTS if weights is None else weights
    z = weights[CLASS_OF.get(evidence.evidence, evidence.evidence)]
    z += weights["fit"] * decades(evidence.fit) + weights["signal"] * decades(evidence.signal)
    z += weights["support"] * decades(evidence.support)
    return 1.0 / (1.0 + math.exp(-z))
