r"""Which temporal model explains a movement, charged for its parameters (BIC, not R²).

A movement's path is fitted by the exponential decay, the PD (second-order) response, the
Flash–Hogan reach and the four-stage jerk model, along its line and per axis
(:data:`CONTEST_KEYS`). By R² alone the model with the most parameters wins: the per-axis four-stage
model has 18 (six per coordinate), and fits the noise of any path a little better than an
8-parameter Flash–Hogan reach fits it. The choice is made by the Bayesian information criterion
instead (:func:`taskrec.models.evidence.compare_evidence`, with :func:`~taskrec.models.evidence.
parameter_count`'s ``k`` per model).

**Derivation.** Take the ``n = 3T`` coordinates of the path as the model's trajectory plus
independent Gaussian noise of one unknown variance ``σ²`` on every coordinate and sample. The
likelihood, maximized over ``σ²`` (at ``RSS / n``), is
``ln L̂ = -n/2 (ln(2π RSS/n) + 1)``; Schwarz's approximation of the evidence (the likelihood
integrated over the ``k`` parameters, Laplace's method with a unit-information prior) is
``-2 ln p(y) ≈ -2 ln L̂ + k ln n``, hence, dropping what is the same for every model,

.. math:: \mathrm{BIC} = n \ln(\mathrm{RSS}/n) + k \ln n .

The lowest BIC wins, and ``exp(-ΔBIC/2)`` normalized approximates each model's posterior
probability under equal priors. **The noise assumption** is the criterion's limit: a model's misfit
on a real path is correlated from sample to sample, so the residuals are less independent than
``n`` says, and a model that fits systematically better still wins; what BIC removes is a larger
model winning by fitting the noise. A model whose fit fails on a movement is left out of its
contest.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from taskrec.models.base import Fit
from taskrec.models.evidence import compare_evidence

#: Models of the contest, fewest parameters first, and their labels.
CONTEST_KEYS = ("exponential", "pd", "flash_hogan", "jerk_stages_direction", "jerk_stages")
CONTEST_LABELS = {
    "exponential": "exponential decay",
    "pd": "PD response",
    "flash_hogan": "Flash–Hogan",
    "jerk_stages_direction": "four-stage jerk, along the line",
    "jerk_stages": "four-stage jerk, per axis (paper)",
}
#: The criterion, for reports.
CRITERION = "BIC = n ln(RSS/n) + k ln n (lowest wins)"


@dataclass(frozen=True)
class ModelChoice:
    """The contest of the models fitted to one movement.

    Attributes:
        chosen: Key of the model of lowest BIC.
        by_r2: Key of the model of highest R² (what R² alone would choose).
        bic: Key -> BIC (dimensionless; only differences matter).
        weights: Key -> ``exp(-ΔBIC/2)`` normalized (approximate posterior probability).
        parameters: Key -> number of fitted parameters ``k``.
        r2: Key -> R² of the fit.
        samples: ``n``, the number of scalar observations (samples × 3).
    """

    chosen: str
    by_r2: str
    bic: dict[str, float]
    weights: dict[str, float]
    parameters: dict[str, int]
    r2: dict[str, float]
    samples: int

    def to_dict(self) -> dict[str, Any]:
        """The contest as the report's JSON-ready ``model_choice`` entry."""
        return {
            "criterion": CRITERION,
            "chosen": self.chosen,
            "chosen_by_r2": self.by_r2,
            "samples": self.samples,
            "models": {
                key: {
                    "bic": self.bic[key],
                    "weight": self.weights[key],
                    "parameters": self.parameters[key],
                    "r2": self.r2[key],
                }
                for key in self.bic
            },
        }


def choose_model(fits: dict[str, Fit]) -> ModelChoice:
    """The BIC contest of a movement's fits (model key -> fit, all of the same path ``(T, 3)``;
    the fits of :data:`CONTEST_KEYS` present take part)."""
    keys = [key for key in CONTEST_KEYS if key in fits]
    evidence = compare_evidence([fits[key] for key in keys])
    r2 = {key: float(fits[key].r2) for key in keys}
    return ModelChoice(
        chosen=keys[evidence.best],
        by_r2=max(keys, key=lambda key: r2[key]),
        bic={key: float(b) for key, b in zip(keys, evidence.bic, strict=True)},
        weights={key: float(w) for key, w in zip(keys, evidence.weights, strict=True)},
        parameters=dict(zip(keys, evidence.parameter_counts, strict=True)),
        r2=r2,
        samples=evidence.samples,
    )
