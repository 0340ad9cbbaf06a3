"""Kinematics along a motion: what every task reads, computed once per sample.

Recognition looks at many candidate tasks on the same few frames (a hand's position,
orientation and pose share its placement and Jacobian). One pass over the samples asks
Pinocchio for the placement and local Jacobian of each frame involved, and for the centre of
mass and its Jacobian when a task needs them; every task then computes its error and Jacobian
from these arrays for all samples at once (:meth:`taskrec.tasks.base.Task.along`).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from taskrec.errors import TaskSpecError
from taskrec.robot import Robot


@dataclass
class FramePath:
    """Placements and local Jacobians of one frame along a motion.

    Attributes:
        rotations: ``R_k`` (world ← frame), shape ``(T, 3, 3)``.
        translations: Origins in the world [m], shape ``(T, 3)``.
        jacobians: ``J_LOCAL`` (linear rows then angular), shape ``(T, 6, nv)``.
    """

    rotations: np.ndarray
    translations: np.ndarray
    jacobians: np.ndarray
    _world_linear: np.ndarray | None = field(default=None, init=False, repr=False)

    def world_linear(self) -> np.ndarray:
        """The linear rows of the local-world-aligned Jacobian, ``R J_LOCAL[:3]``, shape
        ``(T, 3, nv)``: the velocity of the frame's origin in world axes [m/s per unit q̇]
        (computed once)."""
        if self._world_linear is None:
            self._world_linear = self.rotations @ self.jacobians[:, :3]
        return self._world_linear


@dataclass
class MotionKinematics:
    """The kinematics of a motion's samples that tasks read.

    Attributes:
        q: Configurations, shape ``(T, nq)``.
        frames: Path of each computed frame, by frame id.
        com: Centre of mass in the world [m], shape ``(T, 3)``, or None when not computed.
        com_jacobian: Its Jacobian, shape ``(T, 3, nv)``, or None.
    """

    q: np.ndarray
    frames: dict[int, FramePath] = field(default_factory=dict)
    com: np.ndarray | None = None
    com_jacobian: np.ndarray | None = None

    @property
    def samples(self) -> int:
        """Number of samples ``T``."""
        return len(self.q)

    def block(self, samples: slice) -> MotionKinematics:
        """The same kinematics restricted to ``samples`` (views, no copy)."""
        frames = {
            fid: FramePath(p.rotations[samples], p.translations[samples], p.jacobians[samples])
            for fid, p in self.frames.items()
        }
        com = None if self.com is None else self.com[samples]
        jacobian = None if self.com_jacobian is None else self.com_jacobian[samples]
        return MotionKinematics(self.q[samples], frames, com, jacobian)

    def frame(self, frame_id: int) -> FramePath:
        """The path of a frame computed by :func:`along_motion`."""
        try:
            return self.frames[frame_id]
        except KeyError:
            raise TaskSpecError(f"frame {frame_id} was not computed along the motion") from None

    def centre_of_mass(self) -> tuple[np.ndarray, np.ndarray]:
        """``(com (T, 3), J_com (T, 3, nv))``, when computed."""
        if self.com is None or self.com_jacobian is None:
            raise TaskSpecError("the centre of mass was not computed along the motion")
        return self.com, self.com_jacobian


def along_motion(
    robot: Robot, q: np.ndarray, frame_ids: Iterable[int], with_com: bool
) -> MotionKinematics:
    """Placements and local Jacobians of ``frame_ids`` (and the CoM and its Jacobian when
    ``with_com``) at every configuration of ``q`` ``(T, nq)``."""
    model = robot.model
    data = model.createData()
    ids = sorted(set(frame_ids))
    n, nv = len(q), robot.nv
    placements = {fid: np.empty((n, 4, 4)) for fid in ids}
    jacobians = {fid: np.empty((n, 6, nv)) for fid in ids}
    com = np.empty((n, 3)) if with_com else None
    com_jacobian = np.empty((n, 3, nv)) if with_com else None
    # Bound locally: this loop is the per-sample cost of recognition's kinematics.
    joint_jacobians, frame_placements = pin.computeJointJacobians, pin.updateFramePlacements
    frame_jacobian, local, placed = pin.getFrameJacobian, pin.LOCAL, data.oMf
    frames = [(fid, placements[fid], jacobians[fid]) for fid in ids]
    for k in range(n):
        joint_jacobians(model, data, q[k])
        frame_placements(model, data)
        for fid, placement, jacobian in frames:
            placement[k] = placed[fid].homogeneous
            jacobian[k] = frame_jacobian(model, data, fid, local)
        if com is not None and com_jacobian is not None:
            com_jacobian[k] = pin.jacobianCenterOfMass(model, data, q[k], False)
            com[k] = data.com[0]
    paths = {
        fid: FramePath(
            np.ascontiguousarray(placements[fid][:, :3, :3]),
            np.ascontiguousarray(placements[fid][:, :3, 3]),
            jacobians[fid],
        )
        for fid in ids
    }
    return MotionKinematics(np.asarray(q, dtype=float), paths, com, com_jacobian)


def placements_along(
    robot: Robot, q: np.ndarray, frame_ids: Iterable[int], with_com: bool
) -> MotionKinematics:
    """:func:`along_motion` without the Jacobians: the placements of ``frame_ids`` (and the
    CoM when ``with_com``) at every configuration of ``q`` ``(T, nq)``, for the values of
    features. The Jacobians have no columns (shapes ``(T, 6, 0)`` and ``(T, 3, 0)``), so that
    a task's :meth:`~taskrec.tasks.base.Task.along` still runs on them; forward kinematics
    costs a fraction of the joint Jacobians."""
    model = robot.model
    data = model.createData()
    ids = sorted(set(frame_ids))
    n = len(q)
    placements = {fid: np.empty((n, 4, 4)) for fid in ids}
    com = np.empty((n, 3)) if with_com else None
    forward, frame_placement, placed = pin.forwardKinematics, pin.updateFramePlacement, data.oMf
    frames = [(fid, placements[fid]) for fid in ids]
    for k in range(n):
        forward(model, data, q[k])
        for fid, placement in frames:
            frame_placement(model, data, fid)
            placement[k] = placed[fid].homogeneous
        if com is not None:
            com[k] = pin.centerOfMass(model, data, False)
    paths = {
        fid: FramePath(
            np.ascontiguousarray(placements[fid][:, :3, :3]),
            np.ascontiguousarray(placements[fid][:, :3, 3]),
            np.empty((n, 6, 0)),
        )
        for fid in ids
    }
    com_jacobian = None if com is None else np.empty((n, 3, 0))
    return MotionKinematics(np.asarray(q, dtype=float), paths, com, com_jacobian)


def frame_positions(robot: Robot, q: np.ndarray, frame_ids: Sequence[int]) -> np.ndarray:
    """World positions [m] of the frames ``frame_ids`` at every configuration of ``q``
    ``(T, nq)``: shape ``(T, len(frame_ids), 3)`` (placements only, no Jacobians)."""
    model = robot.model
    data = model.createData()
    out = np.empty((len(q), len(frame_ids), 3))
    forward, placed = pin.framesForwardKinematics, data.oMf
    for k in range(len(q)):
        forward(model, data, q[k])
        for i, fid in enumerate(frame_ids):
            out[k, i] = placed[fid].translation
    return out
