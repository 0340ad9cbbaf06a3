"""The true foot contacts of a DeepMimic clip, from pybullet: the benchmark's reference for
:func:`taskrec.sequence.contact_phases.detect_contacts`.

The clip is replayed kinematically in pybullet (``DIRECT`` mode, no simulation step): its
humanoid URDF is loaded at DeepMimic's scale on a z-up ground plane, each sample's root
placement and joint values are set (the same numbers as the taskrec motion's: the model of
:mod:`taskrec.mocap.humanoid` is built from that URDF), and pybullet's collision detection gives
each foot link's closest points to the plane. A foot is in contact when they are within
:data:`CONTACT_DISTANCE`, Bullet's default contact-breaking threshold (the distance within
which Bullet keeps a contact point). pybullet itself reports contact points only where the bodies
interpenetrate, and a kinematic replay does not press the stance foot onto the ground: it floats
by 0–1.6 cm while the foot rolls, so penetration alone finds two frames per stance. The
threshold has its own cost, left as it is: a swing foot that skims the ground within 2 cm (the
walk's passes 1.7–1.9 cm above it, at 0.5–2.6 m/s, for five frames before it lands) counts as
touching.

Clips of the benchmark: :data:`DEV_CLIPS`, looked at while the thresholds of contact detection
were chosen, and :data:`TEST_CLIPS`, only reported.
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator

import numpy as np
import pinocchio as pin

from taskrec.errors import TaskrecError
from taskrec.mocap.humanoid import URDF_SCALE, humanoid_urdf_path, load_humanoid
from taskrec.motion import Motion

#: Distance [m] between a foot and the ground below which pybullet keeps a contact point.
CONTACT_DISTANCE = 0.02
#: pybullet's links of the humanoid's feet, by taskrec frame alias.
FOOT_LINKS = {"left_foot": "left_ankle", "right_foot": "right_ankle"}

#: Clips with steps whose events tuned the contact thresholds.
DEV_CLIPS = ("humanoid3d_walk", "humanoid3d_dance_a", "humanoid3d_jump", "humanoid3d_kick")
#: Clips with steps kept out of tuning, only reported.
TEST_CLIPS = ("humanoid3d_run", "humanoid3d_dance_b", "humanoid3d_spinkick", "humanoid3d_spin")


def pybullet_foot_contacts(motion: Motion, distance: float = CONTACT_DISTANCE) -> np.ndarray:
    """Per sample of a DeepMimic-humanoid ``motion``: True where each foot of
    :data:`FOOT_LINKS` (in that order) is within ``distance`` [m] of the ground, shape
    ``(T, 2)``."""
    try:
        import pybullet as p
        import pybullet_data
    except ImportError:
        raise TaskrecError("the foot contacts come from pybullet, which is not installed") from None
    robot = load_humanoid()
    motion = motion.check_robot(robot)
    client = p.connect(p.DIRECT)
    try:
        p.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=client)
        plane = p.loadURDF("plane.urdf", physicsClientId=client)
        with _quiet_native_output():  # the URDF parser prints warnings on the C streams
            body = p.loadURDF(
                str(humanoid_urdf_path()), globalScaling=URDF_SCALE, physicsClientId=client
            )
        links = {
            p.getJointInfo(body, j, physicsClientId=client)[1].decode(): j
            for j in range(p.getNumJoints(body, physicsClientId=client))
        }
        feet = [links[FOOT_LINKS[name]] for name in FOOT_LINKS]
        out = np.zeros((len(motion), len(feet)), dtype=bool)
        for k, q in enumerate(motion.q):
            _place(client, body, links, robot.model, q)
            p.performCollisionDetection(physicsClientId=client)
            for i, link in enumerate(feet):
                points = p.getClosestPoints(
                    body, plane, distance, linkIndexA=link, physicsClientId=client
                )
                out[k, i] = len(points) > 0
        return out
    finally:
        p.disconnect(physicsClientId=client)


def _place(client: int, body: int, links: dict[str, int], model: pin.Model, q: np.ndarray) -> None:
    """Set pybullet's humanoid to the taskrec configuration ``q`` (root ``x y z qx qy qz qw``,
    spherical joints as quaternions ``x y z w``, revolute joints in rad)."""
    import pybullet as p

    p.resetBasePositionAndOrientation(body, q[:3].tolist(), q[3:7].tolist(), physicsClientId=client)
    for jid in range(2, model.njoints):
        name = model.names[jid]
        if name not in links:
            continue
        joint = model.joints[jid]
        values = q[joint.idx_q : joint.idx_q + joint.nq]
        if joint.nq == 4:
            p.resetJointStateMultiDof(body, links[name], values.tolist(), physicsClientId=client)
        else:
            p.resetJointState(body, links[name], float(values[0]), physicsClientId=client)


@contextlib.contextmanager
def _quiet_native_output() -> Iterator[None]:
    """Send the process's stdout and stderr file descriptors to ``os.devnull`` meanwhile."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        yield
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)
