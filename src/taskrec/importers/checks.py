"""What can be checked of an imported motion: an upright base with its feet on the ground, and
joint values within their limits.

A file that stores its root quaternion in another order than the one it is read with turns the
robot by a large rotation: the robot lies on its side or stands on its head, and its feet float
far from the ground (a wrong order on a standing humanoid puts them about a metre up).
:func:`posture_check` measures both on the motion:

- **upright**: the feet are below the root by at least :data:`UPRIGHT_SHARE` of the depth they
  have in the robot's reference posture, in the median sample (a squat halves that depth, a
  wrong order makes it about zero or negative);
- **on the ground**: the lower foot's height, in the median sample, is within
  :data:`GROUND_TOLERANCE` of its height in the reference posture (the datasets' ground is
  ``z = 0``, where taskrec's reference postures put the lower sole).

A wrong order is not always visible: read in the other order, a root turned by ``ψ`` about the
vertical becomes a half turn about an axis ``ψ`` away from the vertical, so the robot faces the
other way and leans by ``ψ`` (read as ``x, y, z, w``, a ``w, x, y, z`` quaternion leans by ``π -
ψ`` instead). Below about 40° of lean both orders give an upright robot on the ground, and the
stated order is kept: a root within about 0.7 rad of facing along +x (the identity among them)
in a file written ``x, y, z, w``, or of facing along -x in a file written ``w, x, y, z``. A
motion that stands in neither order (crawling, lying, getting up) cannot tell the order: the
stated one is kept, with a note (a crawling clip read in the other order has its feet on the
ground as often as not); the file is refused only when both orders leave the feet more than
:data:`FLOATING` off the ground (no motion of a body does, in the median sample: the file is in
another frame or unit). A robot without feet aliases is checked for being upright only, by its
root's up axis. Joint values beyond their limits by more than :data:`LIMIT_TOLERANCE` are
reported; beyond :data:`~taskrec.motion.GROSS_EXCESS` they are an error (degrees read as
radians, or another joint order).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from taskrec.robot import Robot, position_limits

#: Share of the reference foot depth below the root that an upright robot keeps (median sample).
UPRIGHT_SHARE = 0.5
#: Largest distance [m] of the median lower-foot height from the reference posture's.
GROUND_TOLERANCE = 0.1
#: Median height [m] of the lower foot above the ground that no motion of a body has.
FLOATING = 0.5
#: Samples the posture check looks at (evenly spread), which bounds its cost on long files.
CHECKED_SAMPLES = 60
#: Excess [rad or m] over a joint limit that is reported (retargeting tools overshoot a little).
LIMIT_TOLERANCE = 0.05

_FEET = ("left_foot", "right_foot")


@dataclass(frozen=True)
class PostureCheck:
    """How a reading of a motion's root quaternion looks (module doc).

    Attributes:
        grounded: The lower foot is on the ground (median sample), or the robot has no feet.
        upright: The feet are below the root (median sample), or the root's up axis points up.
        problem: What is wrong, in a few words ('' when nothing is).
        height: Median height of the lower foot above its height in the reference posture [m]
            (0 for a robot without feet).
    """

    grounded: bool
    upright: bool
    problem: str
    height: float = 0.0

    @property
    def plausible(self) -> bool:
        """Standing: upright with the feet on the ground."""
        return self.grounded and self.upright


def posture_check(robot: Robot, q: np.ndarray) -> PostureCheck:
    """How the configurations ``q`` ``(T, nq)`` of a free-flyer robot look (module doc)."""
    if not robot.has_free_flyer:
        return PostureCheck(True, True, "")
    picked = q[np.unique(np.linspace(0, len(q) - 1, CHECKED_SAMPLES).astype(int))]
    feet = [robot.frame_id(f) for f in _FEET if f in robot.aliases]
    if not feet:
        problem = _root_up_problem(robot, picked)
        return PostureCheck(True, problem is None, problem or "")
    root = 1  # the free flyer's joint
    ref_depth, ref_height = _feet_below_root(robot, robot.posture()[None], feet, root)
    depth, height = _feet_below_root(robot, picked, feet, root)
    d, h = float(np.median(depth)), float(np.median(height)) - float(ref_height[0])
    upright = d >= UPRIGHT_SHARE * float(ref_depth[0])
    grounded = abs(h) <= GROUND_TOLERANCE
    problems = []
    if not upright:
        problems.append(f"the feet are not below the base (median {d:+.2f} m under it)")
    if not grounded:
        problems.append(f"the feet are {h:+.2f} m off the ground (median)")
    return PostureCheck(grounded, upright, " and ".join(problems), h)


def _feet_below_root(
    robot: Robot, q: np.ndarray, feet: list[int], root: int
) -> tuple[np.ndarray, np.ndarray]:
    """Per configuration: how far the lower foot is below the root joint [m], and its height."""
    model, data = robot.model, robot.model.createData()
    depth, height = np.empty(len(q)), np.empty(len(q))
    for k, row in enumerate(q):
        pin.framesForwardKinematics(model, data, row)
        lowest = min(float(data.oMf[f].translation[2]) for f in feet)
        depth[k] = float(data.oMi[root].translation[2]) - lowest
        height[k] = lowest
    return depth, height


def _root_up_problem(robot: Robot, q: np.ndarray) -> str | None:
    """For a robot without feet: None when its root's up axis (that of the reference posture)
    points up in the median sample."""
    q0 = robot.posture()
    up = _rotation(q0).T @ np.array([0.0, 0.0, 1.0])
    heights = [float((_rotation(row) @ up)[2]) for row in q]
    if float(np.median(heights)) < 0.5:
        return "the base is not upright"
    return None


def _rotation(row: np.ndarray) -> np.ndarray:
    """The root rotation of a free-flyer configuration (quaternion ``x, y, z, w``)."""
    return pin.Quaternion(row[6], row[3], row[4], row[5]).normalized().matrix()


def limit_excess(robot: Robot, q: np.ndarray) -> list[tuple[str, float, int]]:
    """``(joint, excess, sample)`` for each joint of ``q`` ``(T, nq)`` that goes beyond a
    position limit by more than :data:`LIMIT_TOLERANCE`, largest excess first."""
    lo, hi = position_limits(robot.model)
    bounded = np.isfinite(lo)
    excess = np.maximum(lo - q, q - hi)
    excess[:, ~bounded] = 0.0
    found = []
    for jid in range(1, robot.model.njoints):
        joint = robot.model.joints[jid]
        if joint.nq != 1 or not bounded[joint.idx_q]:
            continue
        column = excess[:, joint.idx_q]
        k = int(np.argmax(column))
        if column[k] > LIMIT_TOLERANCE:
            found.append((robot.model.names[jid], float(column[k]), k))
    return sorted(found, key=lambda item: -item[1])
