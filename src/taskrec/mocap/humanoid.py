"""The DeepMimic humanoid (shipped with pybullet) as a Pinocchio model of a taskrec robot.

pybullet's ``pybullet_data`` holds the DeepMimic humanoid's URDF (``humanoid/humanoid.urdf``),
read where pybullet installed it, never copied. Its clips are :mod:`taskrec.mocap.deepmimic`.

**The model.** Pinocchio's URDF parser rejects the URDF's spherical joints, so the model is built
here from the URDF's kinematic tree: a free-flyer root (``root_joint``), one
``JointModelSpherical`` per spherical joint, one revolute joint per knee and elbow. Pinocchio orders
the joints depth-first (chest, neck, shoulders and elbows, then the legs), not in the clips' order.
Scale, as pybullet's ``loadURDF(..., globalScaling=0.25)`` that DeepMimic uses: every length of the
URDF (joint and inertial origins, collision shapes) is multiplied by :data:`URDF_SCALE`; masses are
kept (45 kg in all, as pybullet keeps them). The URDF's rotational inertias are placeholders
(0.1 kg m² for every link), so each link's rotational inertia is that of its collision shape (solid
sphere, box or capsule of the link's mass, at the scaled size), which is what pybullet does too by
default (it approximates a capsule by its bounding box, so its capsule inertias differ a little).
The centre of mass is exact either way.

**Axes.** The URDF is y-up: x forward, y up, z to the character's right. taskrec's world is z-up,
so the model's root is turned by :data:`~taskrec.mocap.markers.Y_UP_TO_Z_UP` (+90° about x): world
x forward, y to the left, z up. Only the world turns: the links keep the URDF's frames (y along the
limbs). The added operational frames (:data:`ALIASES`) are aligned with the world's axes in the
neutral posture.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np
import pinocchio as pin

from taskrec.errors import RobotError, TaskrecError
from taskrec.mocap.markers import Y_UP_TO_Z_UP
from taskrec.robot import Robot

#: Name of the robot the clips' motions are for.
ROBOT_NAME = "deepmimic_humanoid"

#: Length scale applied to the URDF (pybullet's ``globalScaling`` in DeepMimic): metres per unit.
URDF_SCALE = 0.25

#: Name of the free-flyer joint (the URDF's ``base`` and ``root`` links move with it).
ROOT_JOINT = "root_joint"

#: Alias -> frame name of the humanoid (the elbows are the forearm links' frames, at the joint).
ALIASES: dict[str, str] = {
    "left_hand": "left_hand",
    "right_hand": "right_hand",
    "head": "head",
    "left_foot": "left_foot",
    "right_foot": "right_foot",
    "left_toe": "left_toe",
    "left_heel": "left_heel",
    "right_toe": "right_toe",
    "right_heel": "right_heel",
    "left_elbow": "left_elbow",
    "right_elbow": "right_elbow",
    "torso": "torso",
    "pelvis": "pelvis",
}

_INSTALL_HINT = "pip install 'taskrec[mocap]'"


# --- where pybullet keeps the files -------------------------------------------------------------


def pybullet_data_directory() -> Path:
    """The installed ``pybullet_data`` folder; :class:`TaskrecError` when pybullet is missing."""
    try:
        import pybullet_data
    except ImportError:
        raise TaskrecError(
            f"the DeepMimic clips and humanoid come with pybullet, which is not installed "
            f"({_INSTALL_HINT})"
        ) from None
    return Path(pybullet_data.getDataPath())


def humanoid_urdf_path() -> Path:
    """The DeepMimic humanoid's URDF inside ``pybullet_data`` (y-up, lengths 4x the clips')."""
    return pybullet_data_directory() / "humanoid" / "humanoid.urdf"


# --- the URDF's kinematic tree ------------------------------------------------------------------


@dataclass(frozen=True)
class _Shape:
    """A collision shape of a link: ``kind`` is sphere, box or capsule; ``size`` (m) is
    ``(radius,)``, ``(x, y, z)`` or ``(radius, length)`` (a capsule's axis is its frame's z)."""

    kind: str
    size: tuple[float, ...]
    placement: pin.SE3  # in the link frame


@dataclass(frozen=True)
class _Link:
    name: str
    mass: float  # kg
    com: np.ndarray  # (3,) m, in the link frame
    file_inertia: np.ndarray  # (3, 3) kg m², about the CoM, link axes, scaled
    shapes: tuple[_Shape, ...]


@dataclass(frozen=True)
class _Joint:
    name: str
    kind: str  # spherical, revolute, continuous or fixed
    parent: str
    child: str
    placement: pin.SE3  # child link frame in the parent link frame, at zero joint value
    axis: np.ndarray  # (3,) unit vector, in the child link frame
    limits: tuple[float, float] | None  # rad


def _floats(text: str | None, count: int, default: float, what: str) -> np.ndarray:
    if text is None:
        return np.full(count, default)
    try:
        values = np.array([float(v) for v in text.split()])
    except ValueError:
        raise RobotError(f"bad numbers {text!r} for {what} in the humanoid URDF") from None
    if values.shape != (count,):
        raise RobotError(f"{what} needs {count} numbers in the humanoid URDF, got {text!r}")
    return values


def _origin(element: ET.Element | None, scale: float, what: str) -> pin.SE3:
    """The ``<origin xyz rpy>`` child of ``element`` as a placement, ``xyz`` scaled to metres."""
    origin = None if element is None else element.find("origin")
    if origin is None:
        return pin.SE3.Identity()
    xyz = _floats(origin.get("xyz"), 3, 0.0, f"{what} origin xyz")
    rpy = _floats(origin.get("rpy"), 3, 0.0, f"{what} origin rpy")
    return pin.SE3(pin.rpy.rpyToMatrix(*rpy), scale * xyz)


def _read_shape(collision: ET.Element, scale: float, link: str) -> _Shape | None:
    geometry = collision.find("geometry")
    if geometry is None or len(geometry) == 0:
        return None
    shape = geometry[0]
    placement = _origin(collision, scale, f"link {link} collision")
    size: tuple[float, ...]
    if shape.tag == "sphere":
        size = (float(shape.get("radius", "0")),)
    elif shape.tag == "capsule":
        size = (float(shape.get("radius", "0")), float(shape.get("length", "0")))
    elif shape.tag == "box":
        size = tuple(_floats(shape.get("size"), 3, 0.0, f"link {link} box size"))
    else:
        return None
    return _Shape(shape.tag, tuple(scale * s for s in size), placement)


def _read_link(element: ET.Element, scale: float) -> _Link:
    name = element.get("name", "")
    inertial = element.find("inertial")
    mass, com, inertia = 0.0, np.zeros(3), np.zeros((3, 3))
    if inertial is not None:
        mass_element = inertial.find("mass")
        mass = float(mass_element.get("value", "0")) if mass_element is not None else 0.0
        frame = _origin(inertial, scale, f"link {name} inertial")
        com = frame.translation.copy()
        tensor = inertial.find("inertia")
        if tensor is not None:
            i = {k: float(tensor.get(k, "0")) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
            local = np.array(
                [
                    [i["ixx"], i["ixy"], i["ixz"]],
                    [i["ixy"], i["iyy"], i["iyz"]],
                    [i["ixz"], i["iyz"], i["izz"]],
                ]
            )
            # mass x length²: the tensor scales with the square of the lengths.
            inertia = scale**2 * frame.rotation @ local @ frame.rotation.T
    shapes = tuple(
        s for c in element.findall("collision") if (s := _read_shape(c, scale, name)) is not None
    )
    return _Link(name, mass, com, inertia, shapes)


def _read_joint(element: ET.Element, scale: float) -> _Joint:
    name = element.get("name", "")
    parent, child = element.find("parent"), element.find("child")
    if parent is None or child is None:
        raise RobotError(f"joint '{name}' of the humanoid URDF lacks a parent or child link")
    axis_element = element.find("axis")
    axis = _floats(
        None if axis_element is None else axis_element.get("xyz"), 3, 0.0, f"joint {name} axis"
    )
    if not axis.any():
        axis = np.array([1.0, 0.0, 0.0])  # the URDF default
    limit = element.find("limit")
    limits = None
    if limit is not None and element.get("type") == "revolute":
        limits = (float(limit.get("lower", "0")), float(limit.get("upper", "0")))
    return _Joint(
        name=name,
        kind=element.get("type", ""),
        parent=parent.get("link", ""),
        child=child.get("link", ""),
        placement=_origin(element, scale, f"joint {name}"),
        axis=axis / np.linalg.norm(axis),
        limits=limits,
    )


def _read_urdf(path: Path, scale: float) -> tuple[dict[str, _Link], list[_Joint]]:
    """Links by name and joints in file order, lengths scaled by ``scale``."""
    try:
        # The file shipped with pybullet ends with a NUL byte, which XML does not allow.
        text = path.read_bytes().replace(b"\0", b"")
        root = ET.fromstring(text)
    except OSError as exc:
        raise RobotError(f"cannot read the humanoid URDF {path}: {exc.strerror or exc}") from None
    except ET.ParseError as exc:
        raise RobotError(f"cannot parse the humanoid URDF {path}: {exc}") from None
    links = {link.name: link for link in (_read_link(e, scale) for e in root.findall("link"))}
    joints = [_read_joint(e, scale) for e in root.findall("joint")]
    for joint in joints:
        for end in (joint.parent, joint.child):
            if end not in links:
                raise RobotError(f"joint '{joint.name}' of {path} names an unknown link '{end}'")
    return links, joints


# --- inertias -----------------------------------------------------------------------------------


def _solid_inertia(shape: _Shape, mass: float) -> np.ndarray:
    """Rotational inertia (kg m², about the shape's centre, shape axes) of a uniform solid."""
    if shape.kind == "sphere":
        (r,) = shape.size
        return np.eye(3) * 0.4 * mass * r**2
    if shape.kind == "box":
        x, y, z = shape.size
        return np.diag([y**2 + z**2, x**2 + z**2, x**2 + y**2]) * mass / 12.0
    r, length = shape.size  # capsule along z: a cylinder and two half balls
    cylinder = np.pi * r**2 * length
    ball = 4.0 / 3.0 * np.pi * r**3
    m_cyl = mass * cylinder / (cylinder + ball)
    m_ball = mass - m_cyl
    axial = m_cyl * r**2 / 2 + m_ball * 0.4 * r**2
    side = m_cyl * (length**2 / 12 + r**2 / 4) + m_ball * (
        0.4 * r**2 + length**2 / 4 + 3 * length * r / 8
    )
    return np.diag([side, side, axial])


def _link_inertia(link: _Link) -> pin.Inertia:
    """Spatial inertia in the link frame: the URDF's mass and CoM, the rotational inertia of the
    link's only collision shape (the file's placeholder when it has none or several)."""
    rotational = link.file_inertia
    if len(link.shapes) == 1 and link.mass > 0:
        shape = link.shapes[0]
        rot = shape.placement.rotation
        rotational = rot @ _solid_inertia(shape, link.mass) @ rot.T
    return pin.Inertia(link.mass, link.com, rotational)


# --- the Pinocchio model ------------------------------------------------------------------------


def _joint_model(joint: _Joint) -> pin.JointModel:
    if joint.kind == "spherical":
        return pin.JointModelSpherical()
    if joint.kind in ("revolute", "continuous"):
        aligned = (pin.JointModelRX, pin.JointModelRY, pin.JointModelRZ)
        for k in range(3):
            if np.allclose(joint.axis, np.eye(3)[k]):
                return aligned[k]()
        return pin.JointModelRevoluteUnaligned(joint.axis)
    raise RobotError(f"joint '{joint.name}' of the humanoid URDF has unsupported type {joint.kind}")


class _TreeBuilder:
    """Adds a URDF tree to a Pinocchio model depth-first, children in file order."""

    def __init__(self, model: pin.Model, links: dict[str, _Link], joints: list[_Joint]) -> None:
        self.model = model
        self.links = links
        self.children: dict[str, list[_Joint]] = {}
        for joint in joints:
            self.children.setdefault(joint.parent, []).append(joint)

    def attach_link(self, name: str, joint_id: int, placement: pin.SE3, previous: int) -> int:
        """Put link ``name`` at ``placement`` in joint ``joint_id``'s frame; its frame id."""
        self.model.appendBodyToJoint(joint_id, _link_inertia(self.links[name]), placement)
        return self.model.addBodyFrame(name, joint_id, placement, previous)

    def add_subtree(self, link: str, joint_id: int, link_in_joint: pin.SE3, frame: int) -> None:
        """Add everything below ``link`` (already attached to ``joint_id``, as frame ``frame``)."""
        for joint in self.children.get(link, []):
            placement = link_in_joint * joint.placement
            if joint.kind == "fixed":
                child_frame = self.attach_link(joint.child, joint_id, placement, frame)
                self.add_subtree(joint.child, joint_id, placement, child_frame)
                continue
            child_id = self.model.addJoint(joint_id, _joint_model(joint), placement, joint.name)
            if joint.limits is not None:
                i = self.model.joints[child_id].idx_q
                self.model.lowerPositionLimit[i], self.model.upperPositionLimit[i] = joint.limits
            child_frame = self.attach_link(joint.child, child_id, pin.SE3.Identity(), frame)
            self.add_subtree(joint.child, child_id, pin.SE3.Identity(), child_frame)


def _model_from_tree(links: dict[str, _Link], joints: list[_Joint], urdf: Path) -> pin.Model:
    """The model of a parsed URDF: a free flyer at its root link, then the tree below it."""
    roots = sorted(set(links) - {j.child for j in joints})
    if len(roots) != 1:
        raise RobotError(f"the URDF {urdf} needs one root link, has {len(roots)}: {roots}")
    model = pin.Model()
    model.name = ROBOT_NAME
    root_id = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), ROOT_JOINT)
    root_frame = model.addJointFrame(root_id, 0)
    builder = _TreeBuilder(model, links, joints)
    frame = builder.attach_link(roots[0], root_id, pin.SE3.Identity(), root_frame)
    builder.add_subtree(roots[0], root_id, pin.SE3.Identity(), frame)
    return model


def _shape_centre(link: _Link) -> np.ndarray:
    """Centre (m, link frame) of the link's first collision shape (its origin when it has none)."""
    return link.shapes[0].placement.translation.copy() if link.shapes else np.zeros(3)


def _sole_point(link: _Link, where: str) -> np.ndarray:
    """A point (m, link frame) of the bottom face (lowest along the link's y, the URDF's up) of
    the foot's box: its middle (``sole``), or the middle of its front (``toe``, largest x, the
    URDF's forward) or back (``heel``) edge."""
    box = next((s for s in link.shapes if s.kind == "box"), None)
    if box is None:
        raise RobotError(f"foot link '{link.name}' has no box collision shape to find its sole")
    corners = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1).T * box.size / 2
    turned = corners @ box.placement.rotation.T
    lowest = turned[:, 1].min()
    bottom = turned[np.isclose(turned[:, 1], lowest)]
    if where == "toe":
        bottom = bottom[np.isclose(bottom[:, 0], bottom[:, 0].max())]
    elif where == "heel":
        bottom = bottom[np.isclose(bottom[:, 0], bottom[:, 0].min())]
    return box.placement.translation + bottom.mean(axis=0)


#: Operational frames added to the model: name -> (link, where on the link).
_OPERATIONAL_FRAMES: dict[str, tuple[str, str]] = {
    "pelvis": ("root", "origin"),  # between the hip joints
    "torso": ("chest", "shape"),  # middle of the chest ball
    "head": ("neck", "shape"),  # middle of the head ball
    "left_hand": ("left_wrist", "shape"),  # the hand ball, at the end of the forearm
    "right_hand": ("right_wrist", "shape"),
    "left_foot": ("left_ankle", "sole"),
    "right_foot": ("right_ankle", "sole"),
    "left_toe": ("left_ankle", "toe"),  # the front and back edges of the sole, where a rolling
    "left_heel": ("left_ankle", "heel"),  # foot touches the ground
    "right_toe": ("right_ankle", "toe"),
    "right_heel": ("right_ankle", "heel"),
}


def _frame_point(link: _Link, where: str) -> np.ndarray:
    """A point (m, link frame) of :data:`_OPERATIONAL_FRAMES`: origin, shape, or of the sole."""
    if where == "shape":
        return _shape_centre(link)
    if where in ("sole", "toe", "heel"):
        return _sole_point(link, where)
    return np.zeros(3)


def _add_operational_frames(model: pin.Model, links: dict[str, _Link], q: np.ndarray) -> None:
    """Add :data:`_OPERATIONAL_FRAMES`, axes aligned with the world's at configuration ``q``."""
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    for name, (link_name, where) in _OPERATIONAL_FRAMES.items():
        link_frame = model.getFrameId(link_name, pin.BODY)
        parent = model.frames[link_frame]
        world_aligned = pin.SE3(
            data.oMf[link_frame].rotation.T, _frame_point(links[link_name], where)
        )
        frame = pin.Frame(
            name, parent.parentJoint, link_frame, parent.placement * world_aligned, pin.OP_FRAME
        )
        model.addFrame(frame, False)


def _neutral_posture(model: pin.Model) -> np.ndarray:
    """All joints at zero, the body turned z-up, the lower sole at z = 0."""
    q = pin.neutral(model)
    q[3:7] = pin.Quaternion(Y_UP_TO_Z_UP).coeffs()
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    soles = [data.oMf[model.getFrameId(f)].translation[2] for f in ("left_foot", "right_foot")]
    q[2] -= min(soles)
    return q


@cache
def _cached_humanoid(urdf: Path) -> Robot:
    links, joints = _read_urdf(urdf, URDF_SCALE)
    model = _model_from_tree(links, joints, urdf)
    turned = pin.neutral(model)
    turned[3:7] = pin.Quaternion(Y_UP_TO_Z_UP).coeffs()
    _add_operational_frames(model, links, turned)
    neutral = _neutral_posture(model)
    return Robot(ROBOT_NAME, model, {"neutral": neutral}, dict(ALIASES), "neutral", urdf)


def load_humanoid() -> Robot:
    """The DeepMimic humanoid as a taskrec :class:`~taskrec.robots.Robot` named
    ``deepmimic_humanoid`` (z-up, 1.6 m tall, 45 kg), with the frame aliases of :data:`ALIASES`
    and a ``neutral`` posture (standing straight, arms down, soles at z = 0)."""
    return _cached_humanoid(humanoid_urdf_path()).copy()
