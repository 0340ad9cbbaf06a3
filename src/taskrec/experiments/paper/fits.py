"""The exponential model (eq. 6) fitted to the hands' observed trajectories (fig. 4-6)."""

from __future__ import annotations

import numpy as np

from taskrec.experiments.paper.data import Experiment, TrajectoryFit
from taskrec.experiments.paper.projections import position_series
from taskrec.models.exponential import ExponentialModel
from taskrec.recognition.features import feature_noise
from taskrec.robot import Robot


def fit_hand(experiment: Experiment, frame: str, noise: float) -> TrajectoryFit:
    """Fit the exponential model (eq. 6) to the observed world position of ``frame``; ``noise``
    is the encoder σ on the actuated joints [rad]."""
    robot, motion = experiment.robot, experiment.observed
    series = position_series(robot, motion, frame)
    observed = series.values + np.asarray(series.initial)
    t = motion.t - motion.t[0]
    return TrajectoryFit(
        frame=frame,
        t=t,
        observed=observed,
        fit=ExponentialModel().fit(t, observed),
        noise=feature_noise(series.jacobians, _encoder_sigma(robot, noise)),
    )


def _encoder_sigma(robot: Robot, noise: float) -> np.ndarray:
    """Encoder σ per velocity coordinate, shape ``(nv,)``: ``noise`` [rad] on the actuated joints,
    0 on the floating base (which :class:`taskrec.control.simulate.EncoderNoise` leaves
    noise-free here)."""
    sigma = np.full(robot.nv, float(noise))
    if robot.has_free_flyer:
        sigma[:6] = 0.0
    return sigma
