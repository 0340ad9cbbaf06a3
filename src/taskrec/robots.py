"""Robot models: Pinocchio models of the humanoids shipped by ``example-robot-data``, or any URDF.

A :class:`Robot` bundles a :class:`pinocchio.Model` with what taskrec needs around it: named
reference postures (from the robot's SRDF when it has one), and a table of *frame aliases* naming
the frames a researcher usually means (``left_hand``, ``head``, ``right_foot``, ...), so that stack
files and candidate libraries can be written once for several robots.

Conventions (Pinocchio's): configurations ``q`` have ``nq`` entries, with the free-flyer root first
as ``x, y, z, qx, qy, qz, qw`` (metres, unit quaternion); velocities and Jacobian columns live in
the model's tangent space (``nv`` entries, the free-flyer twist in the root's local frame).
The world frame is z-up; for the named humanoids the reference postures put the lower sole at z = 0.
"""

from __future__ import annotations

import importlib.metadata
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

import numpy as np
import pinocchio as pin

from taskrec.errors import RobotError

#: The frame aliases every named humanoid defines.
STANDARD_ALIASES = ("left_hand", "right_hand", "head", "left_foot", "right_foot")


@dataclass(frozen=True)
class _AddedFrame:
    """An operational frame taskrec adds to a model: at the origin of ``like`` (an existing frame),
    with its axes aligned with the world's (x forward, z up) in the default posture."""

    name: str
    like: str


@dataclass(frozen=True)
class _RobotSpec:
    """Where a named robot's files are inside example-robot-data and how to read them."""

    urdf: str
    srdf: str | None
    aliases: dict[str, str]
    default_posture: str
    added_frames: tuple[_AddedFrame, ...] = ()
    #: Rotation vector (rad) of the root in the neutral posture, for models that are not z-up.
    base_rotation: tuple[float, float, float] = (0.0, 0.0, 0.0)
    #: Extra named postures: joint name -> value (rad), on top of the neutral posture.
    postures: dict[str, dict[str, float]] = field(default_factory=dict)


_ROBOTS: dict[str, _RobotSpec] = {
    "talos": _RobotSpec(
        urdf="talos_data/robots/talos_reduced.urdf",
        srdf="talos_data/srdf/talos.srdf",
        aliases={
            "left_hand": "gripper_left_base_link",
            "right_hand": "gripper_right_base_link",
            "head": "rgbd_link",
            "left_foot": "left_sole_link",
            "right_foot": "right_sole_link",
            "left_elbow": "arm_left_4_link",
            "right_elbow": "arm_right_4_link",
            "torso": "torso_2_link",
            "pelvis": "base_link",
        },
        default_posture="half_sitting",
    ),
    "romeo": _RobotSpec(
        urdf="romeo_description/urdf/romeo_small.urdf",
        srdf="romeo_description/srdf/romeo_small.srdf",
        aliases={
            "left_hand": "l_gripper",
            "right_hand": "r_gripper",
            "head": "gaze",
            "left_foot": "l_sole",
            "right_foot": "r_sole",
            "left_elbow": "LElbowRollLink",
            "right_elbow": "RElbowRollLink",
            "torso": "torso",
            "pelvis": "body",
        },
        default_posture="half_sitting",
    ),
    "g1": _RobotSpec(
        urdf="g1_description/urdf/g1_29dof_rev_1_0.urdf",
        srdf=None,
        aliases={
            "left_hand": "left_rubber_hand",
            "right_hand": "right_rubber_hand",
            "head": "gaze",
            "left_foot": "left_ankle_roll_link",
            "right_foot": "right_ankle_roll_link",
            "left_elbow": "left_elbow_link",
            "right_elbow": "right_elbow_link",
            "torso": "torso_link",
            "pelvis": "pelvis",
        },
        default_posture="standing",
        added_frames=(_AddedFrame("gaze", like="d435_link"),),
        postures={
            # Knees slightly bent, elbows bent: away from the straight-leg singularity.
            "standing": {
                "left_hip_pitch_joint": -0.3,
                "left_knee_joint": 0.6,
                "left_ankle_pitch_joint": -0.3,
                "right_hip_pitch_joint": -0.3,
                "right_knee_joint": 0.6,
                "right_ankle_pitch_joint": -0.3,
                "left_shoulder_roll_joint": 0.2,
                "right_shoulder_roll_joint": -0.2,
                "left_elbow_joint": 0.9,
                "right_elbow_joint": 0.9,
            }
        },
    ),
    "icub": _RobotSpec(
        urdf="icub_description/robots/icub_reduced.urdf",
        srdf="icub_description/srdf/icub.srdf",
        aliases={
            "left_hand": "l_gripper",
            "right_hand": "r_gripper",
            "head": "gaze",
            "left_foot": "l_sole",
            "right_foot": "r_sole",
            "left_elbow": "l_elbow_1",
            "right_elbow": "r_elbow_1",
            "torso": "chest",
            "pelvis": "root_link",
        },
        default_posture="half_sitting",
        added_frames=(_AddedFrame("gaze", like="head"),),
    ),
    "human": _RobotSpec(
        urdf="human_description/robots/human.urdf",
        srdf=None,
        aliases={
            "left_hand": "left_hand",
            "right_hand": "right_hand",
            "head": "middle_head",
            "left_foot": "left_foot",
            "right_foot": "right_foot",
            "left_elbow": "left_lowerarm",
            "right_elbow": "right_lowerarm",
            "torso": "middle_thorax",
            "pelvis": "middle_pelvis",
        },
        default_posture="neutral",
        # The model is y-up: turn it z-up (+90 deg about x), which puts its left side on +y.
        base_rotation=(np.pi / 2, 0.0, 0.0),
    ),
}


#: The motion-capture humanoid of the DeepMimic clips (:mod:`taskrec.mocap`, extra ``mocap``).
MOCAP_HUMANOID = "deepmimic_humanoid"


def available_robots() -> list[str]:
    """Names accepted by :func:`load_robot` besides a URDF path."""
    return sorted([*_ROBOTS, MOCAP_HUMANOID])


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
                f"unknown frame '{name}' on robot '{self.name}' (aliases: {known}; "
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
            raise RobotError(f"unknown joint '{name}' on robot '{self.name}'")
        return self.model.getJointId(name)

    def posture(self, name: str | None = None) -> np.ndarray:
        """A copy of the named posture (the default one when ``name`` is None), shape ``(nq,)``."""
        key = self.default_posture if name is None else name
        if not isinstance(key, str):
            raise RobotError(f"a posture must be given by name, got {key!r}")
        if key not in self.postures:
            known = ", ".join(sorted(self.postures))
            raise RobotError(f"unknown posture '{key}' for robot '{self.name}' (known: {known})")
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


@cache
def robots_directory() -> Path:
    """The ``robots`` folder of the installed example-robot-data distribution."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        raise RobotError(
            "example-robot-data is not installed (pip install example-robot-data)"
        ) from None
    for f in dist.files or ():
        parts = Path(str(f)).parts
        if "example-robot-data" in parts and "robots" in parts:
            k = parts.index("robots")
            if k > 0 and parts[k - 1] == "example-robot-data":
                return Path(str(dist.locate_file(Path(*parts[: k + 1]))))
    raise RobotError("cannot find the robots folder of the installed example-robot-data")


def load_robot(
    name_or_path: str | Path,
    *,
    free_flyer: bool | None = None,
    srdf: str | Path | None = None,
) -> Robot:
    """Load a robot by registry name (see :func:`available_robots`) or from a URDF file.

    Args:
        name_or_path: ``"talos"``, ``"romeo"``, ``"g1"``, ``"icub"``, ``"human"``,
            ``"deepmimic_humanoid"`` (with the ``mocap`` extra), or a URDF path.
        free_flyer: Give the model a free-flyer root. Named robots always get one; for a URDF path
            the default is True (humanoids float), pass False for a fixed-base arm.
        srdf: For a URDF path, an SRDF whose ``group_state`` entries become named postures.
    """
    key = str(name_or_path)
    if key.lower() in _ROBOTS:
        return _load_named(key.lower())
    if key.lower() == MOCAP_HUMANOID:
        from taskrec.mocap.deepmimic import load_humanoid  # needs the optional pybullet

        return load_humanoid()
    path = Path(key)
    if path.suffix.lower() != ".urdf":
        raise RobotError(
            f"unknown robot '{key}' (known: {', '.join(available_robots())}, or a .urdf path)"
        )
    if not path.is_file():
        raise RobotError(f"URDF file not found: {path}")
    model = _build_model(path, free_flyer if free_flyer is not None else True)
    postures = {"neutral": pin.neutral(model)}
    if srdf is not None:
        postures.update(_srdf_postures(model, Path(srdf)))
    return Robot(model.name, model, postures, {}, "neutral", urdf_path=path)


@cache
def _cached_named(name: str) -> Robot:
    spec = _ROBOTS[name]
    root = robots_directory()
    urdf = root / spec.urdf
    model = _build_model(urdf, True)
    neutral = pin.neutral(model)
    neutral[3:7] = pin.Quaternion(pin.exp3(np.array(spec.base_rotation))).coeffs()
    postures = {"neutral": neutral}
    for pname, values in spec.postures.items():
        q = neutral.copy()
        for jname, value in values.items():
            q[model.joints[model.getJointId(jname)].idx_q] = value
        postures[pname] = q
    if spec.srdf is not None:
        postures.update(_srdf_postures(model, root / spec.srdf))
    for added in spec.added_frames:
        _add_world_aligned_frame(model, added, postures[spec.default_posture])
    robot = Robot(name, model, postures, dict(spec.aliases), spec.default_posture, urdf_path=urdf)
    for q in robot.postures.values():
        _put_feet_on_ground(robot, q)
    return robot


def _load_named(name: str) -> Robot:
    # Hand out a copy so that a caller editing the model cannot affect the next load.
    return _cached_named(name).copy()


def _build_model(urdf: Path, free_flyer: bool) -> pin.Model:
    try:
        if free_flyer:
            return pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
        return pin.buildModelFromUrdf(str(urdf))
    except (RuntimeError, ValueError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise RobotError(f"cannot build a model from {urdf}: {first}") from None


def _srdf_postures(model: pin.Model, srdf: Path) -> dict[str, np.ndarray]:
    if not srdf.is_file():
        raise RobotError(f"SRDF file not found: {srdf}")
    try:
        pin.loadReferenceConfigurations(model, str(srdf), False)
    except (RuntimeError, ValueError) as exc:
        raise RobotError(f"cannot read postures from {srdf}: {exc}") from None
    return {entry.key(): np.array(entry.data()) for entry in model.referenceConfigurations}


def _add_world_aligned_frame(model: pin.Model, added: _AddedFrame, q: np.ndarray) -> None:
    like_id = model.getFrameId(added.like)
    like = model.frames[like_id]
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    o_m_frame = pin.SE3(np.eye(3), data.oMf[like_id].translation.copy())
    j_m_frame = data.oMi[like.parentJoint].actInv(o_m_frame)
    model.addFrame(pin.Frame(added.name, like.parentJoint, like_id, j_m_frame, pin.OP_FRAME))


def _put_feet_on_ground(robot: Robot, q: np.ndarray) -> None:
    """Shift the root vertically (in place) so that the lower sole is at z = 0."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    feet = [robot.frame_id(a) for a in ("left_foot", "right_foot")]
    q[2] -= min(data.oMf[f].translation[2] for f in feet)
