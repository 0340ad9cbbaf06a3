"""Hand paths relative to the body, foot paths in the world, and their speeds.

A hand's path is its frame origin in the pelvis frame,
``p(t) = R_pelvis(t)ᵀ (p_hand(t) - p_pelvis(t))`` [m], shape ``(T, 3)``: what the arm does,
without the stepping and turning of the body. (The torso frame is the other natural choice; on
the punch clip the chest's own rotation bends the punching hand's path in the torso frame, where
the paper's model fits the strike to R² 0.968 against 0.994 in the pelvis frame.)
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from taskrec.motion import Motion
from taskrec.robot import Robot
from taskrec.velocity import estimate_noise

#: Frame the hand paths are expressed in.
REFERENCE_FRAME = "pelvis"
#: The hands whose movements are segmented (frame aliases of the human model).
HANDS = ("right_hand", "left_hand")
#: The feet whose support is reported.
FEET = ("right_foot", "left_foot")


@dataclass
class BodyPaths:
    """A clip's hand paths in the body's frame and foot paths in the world.

    Attributes:
        t: Sample times [s] from 0, shape ``(T,)``.
        frame: The frame the hands are expressed in: an alias of the human model (``pelvis``),
            or for a point capture ``pelvis_heading`` (the pelvis's position and yaw removed),
            ``pelvis_position`` (its position only) or ``world`` (see
            :mod:`taskrec.human.capture`).
        hands: Hand alias -> origin in ``frame``, shape ``(T, 3)`` [m].
        feet: Foot alias -> origin in the world, shape ``(T, 3)`` [m].
        points: A point capture's other parts (head, feet, shoulders) in ``frame``, role ->
            ``(T, 3)`` [m]; empty for a motion of the human model.
        mapping: A point capture's roles -> the capture points averaged into each.
        filled: Capture point -> number of its samples filled by interpolation.
    """

    t: np.ndarray
    frame: str
    hands: dict[str, np.ndarray]
    feet: dict[str, np.ndarray]
    points: dict[str, np.ndarray] = field(default_factory=dict)
    mapping: dict[str, tuple[str, ...]] = field(default_factory=dict)
    filled: dict[str, int] = field(default_factory=dict)


def frame_paths(
    robot: Robot, motion: Motion, frames: tuple[str, ...], reference: str | None
) -> dict[str, np.ndarray]:
    """Origins of ``frames`` along ``motion`` in the frame ``reference`` (the world when None),
    each of shape ``(T, 3)`` [m]."""
    data = robot.model.createData()
    ids = {name: robot.frame_id(name) for name in frames}
    ref_id = None if reference is None else robot.frame_id(reference)
    out = {name: np.empty((len(motion), 3)) for name in frames}
    for k, q in enumerate(motion.q):
        robot.compute_kinematics(q, data)
        base = data.oMf[ref_id] if ref_id is not None else None
        for name, fid in ids.items():
            p = data.oMf[fid].translation
            out[name][k] = p if base is None else base.rotation.T @ (p - base.translation)
    return out


def body_paths(robot: Robot, motion: Motion, frame: str = REFERENCE_FRAME) -> BodyPaths:
    """The hand paths of ``motion`` in ``frame`` and its foot paths in the world."""
    motion = motion.check_robot(robot)
    hands = frame_paths(robot, motion, HANDS, frame)
    feet = frame_paths(robot, motion, FEET, None)
    return BodyPaths(motion.t - motion.t[0], frame, hands, feet)


def path_speed(t: np.ndarray, path: np.ndarray) -> np.ndarray:
    """Speed [m/s] of a path ``(T, 3)`` sampled at ``t``, by central differences, ``(T,)``."""
    return np.asarray(np.linalg.norm(np.gradient(path, t, axis=0), axis=1))


def speed_noise(t: np.ndarray, path: np.ndarray) -> float:
    """Standard deviation [m/s] that the path's position noise gives to its central-difference
    speed: ``√(Σ σ_d²) / (√2 Δt)``, with ``σ_d`` the noise of each coordinate estimated from its
    fourth differences (:func:`taskrec.velocity.estimate_noise`)."""
    sigma = estimate_noise(path)
    dt = float(np.median(np.diff(t)))
    return float(np.sqrt(np.sum(sigma**2)) / (np.sqrt(2.0) * dt))
