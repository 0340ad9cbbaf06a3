"""A robot: a Pinocchio model with named postures and frame aliases.

A :class:`Robot` bundles a :class:`pinocchio.Model` with what taskrec needs around it: named
reference postures, and a table of *frame aliases* naming the frames a researcher usually means
(``left_hand``, ``head``, ``right_foot``, ...), so that stack files and candidate libraries can be
written once for several robots. :mod:`taskrec.robots` loads the named ones.

Conventions (Pinocchio's): configurations ``q`` have ``nq`` entries, with the free-flyer root first
as ``x, y, z, qx, qy, qz, qw`` (metres, unit quaternion); velocities and Jacobian columns live in
the model's tangent space (``nv`` entries, the free-flyer twist in the root's local frame).
The world frame is z-up.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin

from taskrec.errors import RobotError
from taskrec.text_files import quoted

#: The frame aliases every named humanoid defines.
STANDARD_ALIASES = ("left_hand", "right_hand", "head", "left_foot", "right_foot")


@dataclass
class Robot:
    """A kinematic model with named postures and frame aliases.

    Attributes:
        name: Robot name (the registry name, or the URDF's robot name).
        model: The Pinocchio model (free-flyer root first for humanoids).
        postures: Named configurations, each of shape ``(nq,)``.
        aliases: Alias -> frame name, e.g. ``{"left_hand": "gripper_left_base_link"}``.
        default_posture: Name of the posture used when none is given.
        urdf_path: The URDF the model was built from.
    """

    name: str
    model: pin.Model
    postures: dict[str, np.ndarray]
    aliases: dict[str, str]
    default_posture: str
    urdf_path: Path | None = None
    data: pin.Data = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self.data = self.model.createData()

    @property
    def nq(self) -> int:
        """Size of a configuration vector."""
        return self.model.nq

    @property
    def nv(self) -> int:
        """Size of a velocity vector (columns of every Jacobian)."""
        return self.model.nv

    @property
    def has_free_flyer(self) -> bool:
        """True when the first joint is a free flyer (floating base)."""
        return self.model.njoints > 1 and self.model.joints[1].shortname() == "JointModelFreeFlyer"

    @property
    def joint_names(self) -> list[str]:
        """Names of the model's joints in Pinocchio order (without ``universe``)."""
        return list(self.model.names)[1:]

    def configuration_names(self) -> list[str]:
        """One name per configuration entry, e.g. ``root_joint_qx`` or ``arm_left_1_joint``.

        A one-dof joint's entry is named after the joint; a free flyer's entries get the suffixes
        ``_x _y _z _qx _qy _qz _qw``; other multi-entry joints get ``_0, _1, ...``.
        """
        names: list[str] = []
        for jid in range(1, self.model.njoints):
            joint = self.model.joints[jid]
            jname = self.model.names[jid]
            if joint.nq == 1:
                names.append(jname)
            elif joint.shortname() == "JointModelFreeFlyer":
                names += [f"{jname}_{s}" for s in ("x", "y", "z", "qx", "qy", "qz", "qw")]
            elif joint.shortname() == "JointModelSpherical":
                names += [f"{jname}_{s}" for s in ("qx", "qy", "qz", "qw")]
            else:
                names += [f"{jname}_{k}" for k in range(joint.nq)]
        return names

    def frame_name(self, name: str) -> str:
        """Resolve an alias (``left_hand``) or a frame name to the model's frame name."""
        if not isinstance(name, str):
            raise RobotError(f"a frame name must be a string, got {name!r}")
        frame = self.aliases.get(name, name)
        if not self.model.existFrame(frame):
            known = ", ".join(sorted(self.aliases)) or "none"
            raise RobotError(
                f"unknown frame {quoted(name)} on robot '{self.name}' (aliases: {known}; "
                f"or any of the model's {len(self.model.frames)} frame names)"
            )
        return frame

    def frame_id(self, name: str) -> int:
        """Index of a frame given by alias or name."""
        return self.model.getFrameId(self.frame_name(name))

    def joint_id(self, name: str) -> int:
        """Index of a joint given by name (``universe`` is not a joint one can move)."""
        if not isinstance(name, str):
            raise RobotError(f"a joint name must be a string, got {name!r}")
        if name == self.model.names[0] or not self.model.existJointName(name):
            raise RobotError(f"unknown joint {quoted(name)} on robot '{self.name}'")
        return self.model.getJointId(name)

    def posture(self, name: str | None = None) -> np.ndarray:
        """A copy of the named posture (the default one when ``name`` is None), shape ``(nq,)``."""
        key = self.default_posture if name is None else name
        if not isinstance(key, str):
            raise RobotError(f"a posture must be given by name, got {key!r}")
        if key not in self.postures:
            known = ", ".join(sorted(self.postures))
            raise RobotError(
                f"unknown posture {quoted(key)} for robot '{self.name}' (known: {known})"
            )
        return self.postures[key].copy()

    def check_configuration(self, q: np.ndarray, what: str = "configuration") -> np.ndarray:
        """Return ``q`` as a float array of shape ``(nq,)`` or raise a clear error."""
        q = np.asarray(q, dtype=float)
        if q.shape != (self.nq,):
            raise RobotError(f"{what} has shape {q.shape}, robot '{self.name}' needs ({self.nq},)")
        if not np.all(np.isfinite(q)):
            raise RobotError(f"{what} contains NaN or infinite values")
        if not pin.isNormalized(self.model, q, 1e-6):
            raise RobotError(f"{what} has a quaternion that is not of unit norm")
        return q

    def compute_kinematics(self, q: np.ndarray, data: pin.Data | None = None) -> pin.Data:
        """Compute, at ``q``, everything the tasks read: joint and frame placements, joint
        Jacobians, centre of mass and its Jacobian. Returns the filled ``data``, which also keeps a
        copy of ``q`` as ``data.taskrec_q`` (for tasks on joint values)."""
        data = self.data if data is None else data
        data.taskrec_q = np.array(q, dtype=float)
        pin.computeJointJacobians(self.model, data, q)
        pin.updateFramePlacements(self.model, data)
        pin.centerOfMass(self.model, data, q, False)
        pin.jacobianCenterOfMass(self.model, data, False)
        return data

    def copy(self) -> Robot:
        """An independent copy (model, postures and aliases copied; fresh data)."""
        return Robot(
            self.name,
            self.model.copy(),
            {k: v.copy() for k, v in self.postures.items()},
            dict(self.aliases),
            self.default_posture,
            urdf_path=self.urdf_path,
        )

    def within_limits(self, q: np.ndarray, tol: float = 0.0) -> bool:
        """True when every bounded joint of ``q`` is inside its position limits (± ``tol``)."""
        lo, hi = position_limits(self.model)
        return bool(np.all(q >= lo - tol) and np.all(q <= hi + tol))


def position_limits(model: pin.Model) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper configuration bounds, shape ``(nq,)``; ``±inf`` where a joint is unbounded
    (free flyer, quaternions, continuous joints, or a URDF that gives no limit)."""
    lo = np.full(model.nq, -np.inf)
    hi = np.full(model.nq, np.inf)
    for jid in range(1, model.njoints):
        joint = model.joints[jid]
        if joint.nq != 1 or joint.nv != 1:
            continue
        i = joint.idx_q
        a, b = model.lowerPositionLimit[i], model.upperPositionLimit[i]
        if np.isfinite(a) and np.isfinite(b) and a < b and abs(a) < 1e10 and abs(b) < 1e10:
            lo[i], hi[i] = a, b
    return lo, hi


def limit_margin(model: pin.Model, q: np.ndarray, tol: float = 1e-9) -> float:
    """Smallest distance [rad or m] of a joint to its position limit over configurations ``q``
    (shape ``(T, nq)``). Joints that start on a limit (Talos's grippers, closed in the
    half-sitting posture, which no task moves on purpose) are left out; ``inf`` when no other
    joint is bounded."""
    lo, hi = position_limits(model)
    q0 = q[0]
    kept = np.isfinite(lo) & (q0 - lo > tol) & (hi - q0 > tol)
    if not np.any(kept):
        return float("inf")
    return float(np.minimum(q[:, kept] - lo[kept], hi[kept] - q[:, kept]).min())
