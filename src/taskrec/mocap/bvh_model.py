"""A BVH skeleton as a taskrec robot, and its clip as a motion of it.

A BVH file (:func:`taskrec.mocap.markers.read_bvh`) is a tree of joints, each at an offset from
its parent, with rotation channels (and position channels at the root). As the DeepMimic
humanoid is (:mod:`taskrec.mocap.humanoid`), it becomes a Pinocchio model:

- the root is a free flyer, turned z-up by :data:`~taskrec.mocap.markers.Y_UP_TO_Z_UP` (BVH
  files are y-up); every other joint with rotation channels is a ``JointModelSpherical`` placed
  at its offset; a joint without channels (an ``End Site``) is a frame on its parent;
- each joint also gets a frame of its name, and the aliases taskrec's candidates use
  (``left_hand``, ``head``, ``pelvis``, ...) are found among the common names
  (:data:`ALIAS_NAMES`: CMU, LAFAN, Mixamo's ``mixamorig:`` prefix and the case ignored);
- BVH has no masses: each body gets a mass proportional to the length of its bone (to its
  children), at the bone's middle, 70 kg in all, so that a CoM candidate exists; its
  trajectory is a stand-in, not the subject's.

The configuration of a frame is the root's position and rotation and each joint's rotation (the
product of its channels' elementary rotations in file order) as a quaternion. Forward kinematics
of the model reproduces :meth:`~taskrec.mocap.markers.BvhClip.joint_positions`, turned z-up
(tested). Joints with position channels other than the root's are refused.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin

from taskrec.errors import MotionError
from taskrec.mocap.markers import Y_UP_TO_Z_UP, BvhClip, read_bvh
from taskrec.motion import Motion
from taskrec.robot import Robot

#: Total mass [kg] spread over the bones.
TOTAL_MASS = 70.0
#: Alias -> the BVH joint names it may be (compared without a ``prefix:`` and the case).
ALIAS_NAMES: dict[str, tuple[str, ...]] = {
    "pelvis": ("hips", "hip", "pelvis", "root"),
    "torso": ("spine2", "spine1", "chest", "upperchest", "spine", "thorax", "upperback"),
    "head": ("head",),
    "left_hand": ("lefthand", "lhand", "leftwrist", "lwrist", "left_wrist"),
    "right_hand": ("righthand", "rhand", "rightwrist", "rwrist", "right_wrist"),
    "left_elbow": ("leftforearm", "lforearm", "leftelbow", "lelbow", "lradius"),
    "right_elbow": ("rightforearm", "rforearm", "rightelbow", "relbow", "rradius"),
    "left_foot": ("leftfoot", "lfoot", "leftankle", "lankle"),
    "right_foot": ("rightfoot", "rfoot", "rightankle", "rankle"),
    "left_toe": ("lefttoebase", "lefttoe", "ltoes", "ltoe"),
    "right_toe": ("righttoebase", "righttoe", "rtoes", "rtoe"),
}
ROOT_JOINT = "root_joint"


def _plain(name: str) -> str:
    """A joint name without a ``namespace:`` prefix, lower case."""
    return name.rsplit(":", 1)[-1].lower()


def bvh_robot(clip: BvhClip, name: str) -> Robot:
    """The taskrec robot of ``clip``'s skeleton (module doc), named ``name``."""
    model = pin.Model()
    model.name = name
    joint_of: dict[int, int] = {}
    bones = _bone_vectors(clip)
    for j, joint_name in enumerate(clip.joint_names):
        parent = clip.parents[j]
        if parent >= 0 and any(c.endswith("position") for c in clip.channels[j]):
            raise MotionError(f"BVH joint '{joint_name}' has position channels (only the root may)")
        if parent >= 0 and not clip.channels[j]:
            _add_end_site(model, joint_name, joint_of[parent], clip.offsets[j])
            continue
        if parent < 0:
            jid = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), ROOT_JOINT)
        else:
            placement = pin.SE3(np.eye(3), clip.offsets[j])
            jid = model.addJoint(joint_of[parent], pin.JointModelSpherical(), placement, joint_name)
        joint_of[j] = jid
        model.appendBodyToJoint(jid, _bone_inertia(bones[j], bones), pin.SE3.Identity())
        model.addFrame(pin.Frame(joint_name, jid, 0, pin.SE3.Identity(), pin.OP_FRAME), False)
    aliases = _aliases(clip.joint_names)
    neutral = pin.neutral(model)
    neutral[3:7] = pin.Quaternion(Y_UP_TO_Z_UP).coeffs()
    return Robot(name, model, {"neutral": neutral}, aliases, "neutral", None)


def _add_end_site(model: pin.Model, name: str, joint: int, offset: np.ndarray) -> None:
    model.addFrame(pin.Frame(name, joint, 0, pin.SE3(np.eye(3), offset), pin.OP_FRAME), False)


def _bone_vectors(clip: BvhClip) -> dict[int, np.ndarray]:
    """Per joint with channels, the mean of its children's offsets (its bone, parent's axes),
    or a zero vector for a joint without children."""
    children: dict[int, list[np.ndarray]] = {j: [] for j in range(len(clip.joint_names))}
    for j, parent in enumerate(clip.parents):
        if parent >= 0:
            children[parent].append(clip.offsets[j])
    return {j: np.mean(c, axis=0) if c else np.zeros(3) for j, c in children.items()}


def _bone_inertia(bone: np.ndarray, bones: dict[int, np.ndarray]) -> pin.Inertia:
    """A point mass proportional to the bone's length, at its middle (module doc)."""
    total = sum(float(np.linalg.norm(b)) for b in bones.values()) or 1.0
    mass = max(TOTAL_MASS * float(np.linalg.norm(bone)) / total, 1e-6)
    return pin.Inertia(mass, bone / 2.0, 1e-6 * np.eye(3))


def _aliases(names: list[str]) -> dict[str, str]:
    """Alias -> joint name, for the aliases whose common names the skeleton has."""
    plain = {_plain(n): n for n in names}
    found = {}
    for alias, options in ALIAS_NAMES.items():
        match = next((plain[o] for o in options if o in plain), None)
        if match is not None:
            found[alias] = match
    return found


def bvh_configurations(clip: BvhClip, robot: Robot) -> np.ndarray:
    """The configurations ``(T, nq)`` of ``robot`` (built from ``clip``) at the clip's frames."""
    rotations, translations = clip.local_transforms()
    model = robot.model
    q = np.zeros((len(clip), model.nq))
    turn = Y_UP_TO_Z_UP
    for j, name in enumerate(clip.joint_names):
        if clip.parents[j] < 0:
            q[:, :3] = translations[:, j] @ turn.T
            q[:, 3:7] = _quaternions(turn @ rotations[:, j])
        elif clip.channels[j]:
            start = model.joints[model.getJointId(name)].idx_q
            q[:, start : start + 4] = _quaternions(rotations[:, j])
    return q


def _quaternions(rotations: np.ndarray) -> np.ndarray:
    """Unit quaternions ``x, y, z, w`` of rotations ``(T, 3, 3)``, signs continuous in time."""
    out = np.array([pin.Quaternion(r).normalized().coeffs() for r in rotations])
    for k in range(1, len(out)):
        if np.dot(out[k], out[k - 1]) < 0:
            out[k] = -out[k]
    return out


def skeleton_name(path: str | Path) -> str:
    """The name of the robot of the BVH file ``path``'s skeleton: ``bvh:<the file's stem>``,
    which motions and results of it carry."""
    return f"bvh:{Path(path).stem}"


def skeleton_robot(path: str | Path, units: str = "cm") -> Robot:
    """The robot of the BVH file ``path``'s skeleton (``units`` those of its offsets), named
    :func:`skeleton_name`."""
    return bvh_robot(read_bvh(path, units), skeleton_name(path))


def load_bvh_motion(path: str | Path, units: str = "cm") -> tuple[Robot, Motion]:
    """The robot of a BVH file's skeleton (named after the file) and its clip as a motion."""
    path = Path(path)
    clip = read_bvh(path, units)
    robot = bvh_robot(clip, skeleton_name(path))
    q = bvh_configurations(clip, robot)
    try:
        motion = Motion(clip.times, q, robot.name, robot.joint_names)
    except MotionError as exc:
        raise MotionError(f"{path}: {exc}") from None
    return robot, motion
