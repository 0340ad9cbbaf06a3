"""What the paper's experiments compute: the simulated experiments, the projected motions, the
hand fits and the whole run that the figures and the summary are drawn from."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from taskrec.control.stackfile import Scenario
from taskrec.models.base import Fit
from taskrec.models.exponential import ExponentialParams
from taskrec.motion import Motion
from taskrec.recognition.result import RecognitionResult
from taskrec.robot import Robot

#: Share of the motion's duration where the fit of a dragged hand is judged ("early on").
EARLY_SHARE = 0.25
#: Names of the world axes, in the order of a position's coordinates.
AXIS_NAMES = "xyz"


@dataclass
class Experiment:
    """One simulated scenario.

    Attributes:
        key: Experiment key (``no_task``, ``task``, ``scale_test``).
        stack_file: Name of the shipped stack file.
        scenario: The loaded stack file.
        clean: The simulated motion, noise-free.
        observed: ``clean`` as the noisy encoders record it.
    """

    key: str
    stack_file: str
    scenario: Scenario
    clean: Motion
    observed: Motion

    @property
    def robot(self) -> Robot:
        """The robot of the experiment's scenario."""
        return self.scenario.robot


@dataclass
class ProjectedMotion:
    """A motion's joint velocity after successive null-space projections.

    Attributes:
        t: Sample times from 0 [s], shape ``(T,)``.
        labels: What has been projected out at each stage, ``k + 1`` entries.
        norms: ``‖P_i q̇(t)‖`` [rad/s], shape ``(k + 1, T)``.
        noise_norms: Expected ``‖P_i n(t)‖`` of the velocity noise ``n`` alone, same shape.
        shares: ``∫‖P_i q̇‖² dt / ∫‖q̇‖² dt`` per stage, shape ``(k + 1,)``.
        noise_shares: The expected share of the velocity noise alone, ``∫‖P_i n‖² dt / ∫‖q̇‖² dt``,
            shape ``(k + 1,)``.
        window: Savitzky–Golay window of the velocity smoothing [samples] (1: none).
    """

    t: np.ndarray
    labels: list[str]
    norms: np.ndarray
    noise_norms: np.ndarray
    shares: np.ndarray
    noise_shares: np.ndarray
    window: int


@dataclass
class TrajectoryFit:
    """The exponential model fitted to a hand's observed trajectory.

    Attributes:
        frame: The hand's frame alias.
        t: Sample times from 0 [s], shape ``(T,)``.
        observed: World position of the hand [m], shape ``(T, 3)``.
        fit: The fit of ``x1 exp(-x2 t) + x3`` (its ``fitted`` in the same frame as ``observed``).
        noise: Predicted σ of each axis of ``observed`` due to the encoder noise [m], ``(3,)``.
    """

    frame: str
    t: np.ndarray
    observed: np.ndarray
    fit: Fit
    noise: np.ndarray

    @property
    def params(self) -> ExponentialParams:
        """The fitted decay's parameters (rate and gain [1/s], amplitude and target [m])."""
        if not isinstance(self.fit.params, ExponentialParams):
            raise TypeError(f"a {self.fit.model} fit is not an exponential decay")
        return self.fit.params

    @property
    def residual(self) -> np.ndarray:
        """``observed - fitted`` [m], shape ``(T, 3)``."""
        return self.observed - self.fit.fitted

    @property
    def r2_per_axis(self) -> np.ndarray:
        """Coefficient of determination of each axis, shape ``(3,)``."""
        spread = np.sum((self.observed - self.observed.mean(axis=0)) ** 2, axis=0)
        return 1.0 - np.sum(self.residual**2, axis=0) / np.maximum(spread, 1e-300)

    def residual_rms(self, early: bool) -> float:
        """RMS of ``‖residual‖`` [m] over the first :data:`EARLY_SHARE` of the motion (``early``)
        or over the rest."""
        cut = self.t <= EARLY_SHARE * self.t[-1]
        part = self.residual[cut if early else ~cut]
        return float(np.sqrt(np.mean(np.sum(part**2, axis=1))))


@dataclass
class PaperRun:
    """Everything the figures and the summary are drawn from.

    Attributes:
        noise: Encoder σ on the actuated joints [rad].
        experiments: The simulated experiments, by key.
        results: Recognition of each experiment's observed motion, by key.
        left_hand_paths: The left hand's noise-free world path in the look-alike pair [m],
            ``(T, 3)`` by key (``no_task``, ``task``).
        after_right_hand: The pair projected into the null space of the contacts and the right
            hand, ``{"noise_free" | "noisy": {key: ProjectedMotion}}``.
        fits: Exponential fits of the hands' observed trajectories, by figure role.
        successive: The scale test projected successively into the recognized tasks' null spaces.
        limit_arrivals: When joints reach a position limit in the pair's noise-free motions,
            ``{key: {joint: t [s]}}``.
    """

    noise: float
    experiments: dict[str, Experiment]
    results: dict[str, RecognitionResult]
    left_hand_paths: dict[str, np.ndarray]
    after_right_hand: dict[str, dict[str, ProjectedMotion]]
    fits: dict[str, TrajectoryFit]
    successive: ProjectedMotion
    limit_arrivals: dict[str, dict[str, float]]
