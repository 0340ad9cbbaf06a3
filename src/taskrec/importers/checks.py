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
ψ`` instead). Below about 40° of lean both orders give an upright robot on the ground. Then the
two readings are compared (:func:`better_standing`) by what is left to tell them apart:

- **lean**: the median angle [rad] between the root's up axis (that of the reference posture)
  and the vertical. The joints are the same in both readings, only the root turns, so the
  reading whose root is more upright is the one a standing body has;
- **skate**: the median speed [m/s] of the stiller foot, from consecutive samples. A foot that
  bears the weight does not slide: in the right reading the root's turns are what the legs
  make them, and the stance foot stays put up to the data's skating; in the wrong one the root
  turns about other axes, and the feet sweep by the root's rate times the legs' length.

The other order is taken when it is at least as good on both and better on one by more than
its tie margin (:data:`LEAN_TIE`, :data:`SKATE_TIE`); otherwise the stated order is kept. That
leaves a root within about :data:`LEAN_TIE` of facing along +x (the identity among them) in a
file written ``x, y, z, w``, or of facing along -x in a file written ``w, x, y, z``, when the
root does not turn: the two readings are then the same standing robot facing opposite ways. A
motion that stands in neither order (crawling, lying, getting up) is compared in the same way,
the feet on the ground as often as not in either: the other order is taken when it is better
(more upright, stiller feet) and its feet are within :data:`FLOATING` of the ground, and
otherwise the stated one is kept, with a note; the file is refused only when both orders leave
the feet more than :data:`FLOATING` off the ground (no motion of a body does, in the median
sample: the file is in another frame or unit). A robot without feet aliases is checked for
being upright only, by its root's up axis. Joint values beyond their limits by more than
:data:`LIMIT_TOLERANCE` are reported; beyond :data:`~taskrec.motion.GROSS_EXCESS` they are an
error (degrees read as radians, or another joint order).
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
#: Lean difference [rad] of two readings below which neither is more upright: about a degree,
#: what a root orientation estimated by motion capture or an IMU is accurate to.
LEAN_TIE = np.radians(1.0)
#: Skate difference [m/s] of two readings below which neither has stiller feet: a tenth of the
#: 3–6 cm/s a retargeted or estimated stance foot skates by.
SKATE_TIE = 0.005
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
        lean: Median angle [rad] between the root's up axis and the vertical.
        skate: Median speed [m/s] of the stiller foot (0 for a robot without feet).
    """

    grounded: bool
    upright: bool
    problem: str
    height: float = 0.0
    lean: float = 0.0
    skate: float = 0.0

    @property
    def plausible(self) -> bool:
        """Standing: upright with the feet on the ground."""
        return self.grounded and self.upright


def posture_check(robot: Robot, q: np.ndarray, period: float = 1.0) -> PostureCheck:
    """How the configurations ``q`` ``(T, nq)`` of a free-flyer robot, sampled every ``period``
    seconds, look (module doc)."""
    if not robot.has_free_flyer:
        return PostureCheck(True, True, "")
    first = np.unique(np.linspace(0, len(q) - 1, CHECKED_SAMPLES).astype(int))
    picked = q[first]
    lean = float(np.median(_leans(robot, picked)))
    feet = [robot.frame_id(f) for f in _FEET if f in robot.aliases]
    if not feet:
        upright = lean <= np.pi / 3  # the root's up axis more than halfway up
        return PostureCheck(True, upright, "" if upright else "the base is not upright", 0.0, lean)
    root = 1  # the free flyer's joint
    ref_depth, ref_height, _ = _feet_below_root(robot, robot.posture()[None], feet, root)
    depth, height, where = _feet_below_root(robot, picked, feet, root)
    d, h = float(np.median(depth)), float(np.median(height)) - float(ref_height[0])
    upright = d >= UPRIGHT_SHARE * float(ref_depth[0])
    grounded = abs(h) <= GROUND_TOLERANCE
    problems = []
    if not upright:
        problems.append(f"the feet are not below the base (median {d:+.2f} m under it)")
    if not grounded:
        problems.append(f"the feet are {h:+.2f} m off the ground (median)")
    skate = _skate(robot, q, first, where, feet, root, period)
    return PostureCheck(grounded, upright, " and ".join(problems), h, lean, skate)


def better_standing(stated: PostureCheck, other: PostureCheck) -> bool:
    """True when the reading ``other`` stands better than ``stated`` (module doc): at least as
    upright and as still-footed, within the tie margins, and better on one beyond its margin."""
    lean_gain, skate_gain = stated.lean - other.lean, stated.skate - other.skate
    if lean_gain < -LEAN_TIE or skate_gain < -SKATE_TIE:
        return False
    return lean_gain > LEAN_TIE or skate_gain > SKATE_TIE


def _feet_below_root(
    robot: Robot, q: np.ndarray, feet: list[int], root: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per configuration: how far the lower foot is below the root joint [m], its height, and
    every foot's position ``(T, feet, 3)``."""
    model, data = robot.model, robot.model.createData()
    depth, height = np.empty(len(q)), np.empty(len(q))
    where = np.empty((len(q), len(feet), 3))
    for k, row in enumerate(q):
        pin.framesForwardKinematics(model, data, row)
        where[k] = [data.oMf[f].translation for f in feet]
        lowest = float(where[k, :, 2].min())
        depth[k] = float(data.oMi[root].translation[2]) - lowest
        height[k] = lowest
    return depth, height, where


def _skate(
    robot: Robot,
    q: np.ndarray,
    first: np.ndarray,
    where: np.ndarray,
    feet: list[int],
    root: int,
    period: float,
) -> float:
    """Median speed [m/s] of the stiller foot between the samples ``first`` (the feet there:
    ``where``) and the ones after them; 0 for a single sample."""
    keep = first < len(q) - 1
    if not np.any(keep):
        return 0.0
    _, _, after = _feet_below_root(robot, q[first[keep] + 1], feet, root)
    speeds = np.linalg.norm(after - where[keep], axis=2).min(axis=1) / period
    return float(np.median(speeds))


def _leans(robot: Robot, q: np.ndarray) -> np.ndarray:
    """Per configuration: the angle [rad] between the root's up axis (that of the reference
    posture) and the vertical."""
    up = _rotation(robot.posture()).T @ np.array([0.0, 0.0, 1.0])
    heights = np.array([(_rotation(row) @ up)[2] for row in q])
    return np.arccos(np.clip(heights, -1.0, 1.0))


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
