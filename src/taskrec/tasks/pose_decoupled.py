"""Decoupled pose task: a frame's translation and rotation errors taken apart (TSID's
``TaskSE3Equality``), instead of coupled by the SE(3) log."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from taskrec.kinematics import MotionKinematics
from taskrec.robot import Robot
from taskrec.tasks.pose import PoseTask


def decoupled_log(
    rotations: np.ndarray, translations: np.ndarray, target: pin.SE3
) -> tuple[np.ndarray, np.ndarray]:
    """The decoupled error and its rate factor at every placement of a path.

    ``e = [p - p*, log3(R*ᵀ R)]``, shape ``(T, 6)``: the translation [m] in world axes, the
    rotation [rad] in the frame's local axes. ``ė = [[R, 0], [0, Jlog3(R*ᵀ R)]] ν`` with
    ``ν = J_LOCAL q̇``: the factor, shape ``(T, 6, 6)``, to multiply by ``J_LOCAL``
    ``(T, 6, nv)`` for the task's Jacobian.

    Args:
        rotations: ``R_k`` (world ← frame), ``(T, 3, 3)``.
        translations: ``p_k`` [m], ``(T, 3)``.
        target: ``M* = (R*, p*)`` (world ← target).
    """
    errors, relative = decoupled_errors(rotations, translations, target)
    factor = np.zeros((len(relative), 6, 6))
    factor[:, :3, :3] = rotations
    factor[:, 3:, 3:] = np.array([pin.Jlog3(r) for r in relative]).reshape(len(relative), 3, 3)
    return errors, factor


def decoupled_errors(
    rotations: np.ndarray, translations: np.ndarray, target: pin.SE3
) -> tuple[np.ndarray, np.ndarray]:
    """The decoupled error ``e`` of :func:`decoupled_log`, shape ``(T, 6)``, and the relative
    rotations ``R*ᵀ R_k``, shape ``(T, 3, 3)``."""
    relative = target.rotation.T @ rotations
    angular = np.array([pin.log3(r) for r in relative]).reshape(len(relative), 3)
    return np.hstack([translations - target.translation, angular]), relative


class DecoupledPoseTask(PoseTask):
    """Drive a frame's placement to a target, translation and rotation taken apart.

    ``e = [p - p*, log3(R*ᵀ R)]``: the origin's offset [m] in world axes, then the rotation
    [rad] in the frame's local axes; ``J = [[R, 0], [0, Jlog3]] · J_LOCAL``
    (:func:`decoupled_log`). It is a :class:`~taskrec.tasks.PoseTask` (the same rows, target and
    stack entry) with another error: the pose's ``log6(M*⁻¹ M)`` couples the translation with
    the rotation (``V⁻¹(θ) R*ᵀ (p - p*)``); the two agree to first order, and differ by terms of
    order ``|θ| |p - p*|``.

    This is the task TSID's ``TaskSE3Equality`` runs in local axes. It writes the translation
    error ``Rᵀ (p* - p)`` and the velocity ``Rᵀ ṗ`` in the frame's axes and asks their
    classical acceleration ``Rᵀ p̈`` for ``-Kp`` and ``-Kd`` times them; multiplied by ``R``,
    that law is ``p̈ = -Kp (p - p*) - Kd ṗ``, the world one. (On a TSID motion of the
    benchmark's dev split with the true target, the PD model leaves ``1 - R²`` 1.6e-5 on this
    error, 9.3e-5 with the translation in local axes, and 3.4e-5 on ``log6``.)
    """

    kind = "pose_decoupled"

    def _at(self, data: pin.Data) -> tuple[np.ndarray, np.ndarray]:
        placement = data.oMf[self.frame_id]
        rotation, translation = placement.rotation[None], placement.translation[None]
        errors, factor = decoupled_log(rotation, translation, self.target)
        return errors[0], factor[0]

    def error(self, robot: Robot, data: pin.Data) -> np.ndarray:
        return self._at(data)[0]

    def jacobian(self, robot: Robot, data: pin.Data) -> np.ndarray:
        jac = pin.getFrameJacobian(robot.model, data, self.frame_id, pin.LOCAL)
        return self._at(data)[1] @ jac

    def along(self, robot: Robot, kinematics: MotionKinematics) -> tuple[np.ndarray, np.ndarray]:
        path = kinematics.frame(self.frame_id)
        errors, factor = decoupled_log(path.rotations, path.translations, self.target)
        return errors, factor @ path.jacobians

    def values_along(self, robot: Robot, kinematics: MotionKinematics) -> np.ndarray:
        path = kinematics.frame(self.frame_id)
        return decoupled_errors(path.rotations, path.translations, self.target)[0]
