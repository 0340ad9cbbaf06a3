"""Fitting the unknown point of a gaze task.

A gaze task drives the image-plane position ``s = (y/x, z/x)`` of a world point ``p`` (seen from a
frame, :class:`taskrec.tasks.GazeTask`) to 0 exponentially: ``s_k(p) = a exp(-λ t_k)``. Given the
frame's path, ``p`` and ``λ`` are found by least squares, the amplitude ``a`` being linear
(variable projection), from starting points on the frame's final optical axis (where the point
must be once the task has converged) at several depths.

The depth of ``p`` along that axis is observable only through the frame's translation (parallax);
for a head that mostly turns, points along the final axis explain the motion almost equally well.
The point's direction from the frame is what recognition is sure of, and what replay needs.

The depth matters for recognition all the same: the gaze's Jacobian, and so the joint motion it
explains, depend on it through the frame's translation. Under noise the image-plane fit leaves
it loose (its costs at different depths differ by less than the noise), while the controller's
law ``J q̇ = -λ s + c`` between the joint velocities and the feature pins it down much better.
:func:`refine_depth` therefore moves the point along its line of sight from the frame's final
position to the depth where that law's least-squares residual is smallest.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares, minimize_scalar

from taskrec.kinematics import FramePath
from taskrec.recognition.candidates import Candidate, CandidateLike, as_candidate
from taskrec.recognition.features import FeatureSeries

#: Depths [m] along the final optical axis the fit starts from.
START_DEPTHS = (0.5, 1.0, 2.0, 4.0)
#: Log-rates [log(1/s)] the fit's rate is held within: 1e-6 to 2e4 per second.
LOG_RATE_RANGE = (-14.0, 10.0)
#: A point closer than this [m] in front of the frame is not a gaze point.
MIN_DEPTH = 0.05
#: Depths [m] along the line of sight :func:`refine_depth` searches between.
DEPTH_RANGE = (0.2, 20.0)
#: Depths [m] of the variants of a fitted point (:func:`depth_variants`): an octave apart
#: over room scale, from arm's length to across a room.
VARIANT_DEPTHS = (0.5, 1.0, 2.0, 4.0, 8.0)
#: A variant closer than this share of the fitted depth to it is left out.
VARIANT_SEPARATION = 0.25


@dataclass
class GazePoint:
    """The fitted gazed point and the fit's exponential.

    Attributes:
        point: World point [m], shape ``(3,)``.
        rate: Decay rate [1/s].
        cost: Normalized residual ``Σ‖s - a e^{-λt}‖² / Σ‖s - s̄‖²`` at the optimum.
    """

    point: np.ndarray
    rate: float
    cost: float


def _image_positions(path: FramePath, point: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(s, local)``: image-plane positions ``(T, 2)`` and local coordinates ``(T, 3)`` of a
    world point seen from the frame along ``path``."""
    local = np.einsum("tij,ti->tj", path.rotations, point[None, :] - path.translations)
    depth = np.maximum(local[:, 0], MIN_DEPTH)
    return local[:, 1:] / depth[:, None], local


def _rate(log_rate: float) -> float:
    """The decay rate [1/s] of a log-rate, held within :data:`LOG_RATE_RANGE` (a least-squares
    step may overshoot far enough to overflow the exponential)."""
    return float(np.exp(np.clip(log_rate, *LOG_RATE_RANGE)))


def _residual(t: np.ndarray, path: FramePath, x: np.ndarray) -> np.ndarray:
    s, local = _image_positions(path, x[:3])
    decay = np.exp(-_rate(x[3]) * t)
    amplitude = decay @ s / max(float(decay @ decay), 1e-300)
    residual = s - decay[:, None] * amplitude[None, :]
    spread = np.sqrt(np.sum((s - s.mean(axis=0)) ** 2)) + 1e-12
    behind = np.maximum(MIN_DEPTH - local[:, 0], 0.0)  # keeps the point in front
    return np.concatenate([residual.ravel() / spread, 10.0 * behind])


def _jacobian(t: np.ndarray, path: FramePath, x: np.ndarray) -> np.ndarray:
    """∂ :func:`_residual` / ∂x, shape ``(3T, 4)``, for ``x = (point, log rate)``.

    With ``local = Rᵀ (p - o)``, ``s = (y, z) / x_depth``, ``d = exp(-λ t)`` and the residual
    ``r = M s`` (``M = I - d dᵀ / dᵀd``, the amplitude projected out) divided by the spread
    ``σ = ‖s - s̄‖``: ``∂(r/σ)/∂p = M ∂s/∂p / σ - r (∂σ/∂p) / σ²`` and
    ``∂(r/σ)/∂log λ = -(d' aᵀ + d a'ᵀ) / σ`` with ``d' = -λ t d``."""
    s, local = _image_positions(path, x[:3])
    rotations = path.rotations
    in_front = local[:, 0] > MIN_DEPTH
    depth = np.where(in_front, local[:, 0], MIN_DEPTH)
    d_depth = rotations[:, :, 0] * in_front[:, None]  # (T, 3)
    d_s = rotations[:, :, 1:].transpose(0, 2, 1) / depth[:, None, None]
    d_s -= s[:, :, None] * d_depth[:, None, :] / depth[:, None, None]  # (T, 2, 3)
    rate = _rate(x[3])
    decay = np.exp(-rate * t)
    norm = max(float(decay @ decay), 1e-300)
    amplitude = decay @ s / norm
    residual = s - decay[:, None] * amplitude[None, :]
    centred = s - s.mean(axis=0)
    spread = float(np.sqrt(np.sum(centred**2)))
    scale = spread + 1e-12
    projected = d_s - decay[:, None, None] * np.einsum("t,tai->ai", decay, d_s)[None] / norm
    d_spread = np.einsum("ta,tai->i", centred, d_s) / max(spread, 1e-300)
    jac_point = projected / scale - residual[:, :, None] * d_spread[None, None, :] / scale**2
    d_decay = -rate * t * decay * float(LOG_RATE_RANGE[0] < x[3] < LOG_RATE_RANGE[1])
    d_amplitude = d_decay @ s / norm - (decay @ s) * 2.0 * float(decay @ d_decay) / norm**2
    jac_rate = -(d_decay[:, None] * amplitude[None, :] + decay[:, None] * d_amplitude[None, :])
    top = np.concatenate([jac_point, jac_rate[:, :, None] / scale], axis=2).reshape(-1, 4)
    behind = np.zeros((len(t), 4))
    behind[:, :3] = -10.0 * rotations[:, :, 0] * (MIN_DEPTH - local[:, 0] > 0)[:, None]
    return np.vstack([top, behind])


def fit_gaze_point(t: np.ndarray, path: FramePath) -> GazePoint:
    """Fit the gazed point and rate to the frame's path (times ``t`` [s] from 0)."""
    t = t - t[0]
    axis, origin = path.rotations[-1][:, 0], path.translations[-1]
    rate0 = 3.0 / max(float(t[-1]), 1e-6)
    best: GazePoint | None = None
    for depth in START_DEPTHS:
        x0 = np.concatenate([origin + depth * axis, [np.log(rate0)]])
        result = least_squares(
            lambda x: _residual(t, path, x),
            x0,
            jac=lambda x: _jacobian(t, path, x),
            method="lm",
            max_nfev=400,
        )
        cost = float(np.sum(result.fun**2))
        if best is None or cost < best.cost - 1e-12:
            best = GazePoint(result.x[:3].copy(), _rate(result.x[3]), cost)
    assert best is not None
    return best


def gaze_series(candidate: CandidateLike, path: FramePath, point: np.ndarray) -> FeatureSeries:
    """The gaze candidate's feature series for a known point: ``s_k - s_0`` and its Jacobian
    (see :class:`taskrec.tasks.GazeTask`); ``candidate`` may be given in its mapping form."""
    s, local = _image_positions(path, point)
    x, y, z = local[:, 0], local[:, 1], local[:, 2]
    d_image = np.zeros((len(s), 2, 3))
    d_image[:, 0, 0], d_image[:, 0, 1] = -y / x**2, 1.0 / x
    d_image[:, 1, 0], d_image[:, 1, 2] = -z / x**2, 1.0 / x
    w, p = path.jacobians[:, 3:], local[:, :, None]  # [p]× J_ω: p × each column of J_ω
    d_point = -path.jacobians[:, :3]
    d_point[:, 0] += p[:, 1] * w[:, 2] - p[:, 2] * w[:, 1]
    d_point[:, 1] += p[:, 2] * w[:, 0] - p[:, 0] * w[:, 2]
    d_point[:, 2] += p[:, 0] * w[:, 1] - p[:, 1] * w[:, 0]
    jac = np.einsum("tij,tjv->tiv", d_image, d_point)
    return FeatureSeries(as_candidate(candidate), s - s[0], jac, s[0].copy(), point=point.copy())


def default_point(path: FramePath, depth: float = 1.0) -> np.ndarray:
    """A point on the frame's initial optical axis (for a gaze that does not move)."""
    return path.translations[0] + depth * path.rotations[0][:, 0]


def refine_depth(
    candidate: Candidate,
    path: FramePath,
    point: np.ndarray,
    residual: Callable[[FeatureSeries], tuple[float, float]],
) -> np.ndarray:
    """The point on the line from the frame's final position through ``point`` (shape ``(3,)``,
    world [m]) whose gaze series has the smallest controller-law residual, searched over the
    log-depth in :data:`DEPTH_RANGE`. ``residual(series)`` gives ``(residual, noise)``: the
    law's least-squares residual and what velocity noise alone puts in it. ``point`` is kept
    unless the best depth lowers the residual by more than that noise: otherwise the depth is
    within what noise lets the law tell apart, and the image-plane fit is as good."""
    origin = path.translations[-1]
    offset = np.asarray(point, dtype=float) - origin
    distance = float(np.linalg.norm(offset))
    if distance < MIN_DEPTH:
        return np.asarray(point, dtype=float)
    direction = offset / distance

    def cost(log_depth: float) -> float:
        series = gaze_series(candidate, path, origin + np.exp(log_depth) * direction)
        return residual(series)[0]

    low, high = np.log(DEPTH_RANGE[0]), np.log(DEPTH_RANGE[1])
    found = minimize_scalar(cost, bounds=(low, high), method="bounded", options={"xatol": 0.05})
    fitted, noise = residual(gaze_series(candidate, path, np.asarray(point, dtype=float)))
    if fitted - float(found.fun) <= noise:
        return np.asarray(point, dtype=float)
    return origin + float(np.exp(found.x)) * direction


def depth_variants(path: FramePath, point: np.ndarray) -> list[np.ndarray]:
    """Points [m] on the line from the frame's final position through ``point`` (shape
    ``(3,)``) at the depths of :data:`VARIANT_DEPTHS`, leaving out those within
    :data:`VARIANT_SEPARATION` of the point's own depth: the alternatives that the image-plane
    fit and the law cannot rule out under noise, tried when the whole stack is simplified."""
    origin = path.translations[-1]
    offset = np.asarray(point, dtype=float) - origin
    distance = float(np.linalg.norm(offset))
    if distance < MIN_DEPTH:
        return []
    direction = offset / distance
    return [
        origin + depth * direction
        for depth in VARIANT_DEPTHS
        if abs(depth - distance) > VARIANT_SEPARATION * distance
    ]
