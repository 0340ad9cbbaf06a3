"""The DeepMimic humanoid model against pybullet's own kinematics and masses."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pinocchio as pin
import pytest

pybullet = pytest.importorskip("pybullet")
ezc3d = pytest.importorskip("ezc3d")

from taskrec.mocap import (  # noqa: E402
    Y_UP_TO_Z_UP,
    deepmimic,
    load_clip,
    load_humanoid,
)
from taskrec.mocap import humanoid as humanoid_model  # noqa: E402
from taskrec.robot import Robot  # noqa: E402


@pytest.fixture(scope="module")
def humanoid() -> Robot:
    return load_humanoid()


@pytest.fixture(scope="module")
def bullet() -> Iterator[tuple[int, int]]:
    """A pybullet client (no GUI) with the humanoid loaded as DeepMimic loads it."""
    client = pybullet.connect(pybullet.DIRECT)
    body = pybullet.loadURDF(
        str(humanoid_model.humanoid_urdf_path()),
        globalScaling=humanoid_model.URDF_SCALE,
        flags=pybullet.URDF_MAINTAIN_LINK_ORDER,
        physicsClientId=client,
    )
    yield client, body
    pybullet.disconnect(client)


def set_bullet_pose(client: int, body: int, frame: np.ndarray) -> None:
    """Put pybullet's humanoid in a clip frame (44 values), as pybullet's DeepMimic code does."""
    joints = {
        pybullet.getJointInfo(body, j, physicsClientId=client)[1].decode(): j
        for j in range(pybullet.getNumJoints(body, physicsClientId=client))
    }
    # pybullet applies a base quaternion as given, and some clips' are not of unit norm.
    root = frame[[5, 6, 7, 4]] / np.linalg.norm(frame[4:8])
    pybullet.resetBasePositionAndOrientation(body, frame[1:4], root, physicsClientId=client)
    offset = 8
    for name, size in deepmimic.CLIP_JOINTS:
        v = frame[offset : offset + size]
        value = [v[1], v[2], v[3], v[0]] if size == 4 else [v[0]]
        pybullet.resetJointStateMultiDof(body, joints[name], value, physicsClientId=client)
        offset += size


# --- the humanoid model against pybullet --------------------------------------------------------


def bullet_links(client: int, body: int) -> list[tuple[int, str]]:
    """pybullet's link indices and URDF link names (the base is -1)."""
    links = []
    for j in range(pybullet.getNumJoints(body, physicsClientId=client)):
        links.append((j, pybullet.getJointInfo(body, j, physicsClientId=client)[12].decode()))
    return links


def bullet_com(client: int, body: int) -> np.ndarray:
    """pybullet's whole-body centre of mass (its world, y-up), from the links' masses and CoMs."""
    base = pybullet.getBasePositionAndOrientation(body, physicsClientId=client)[0]
    total = pybullet.getDynamicsInfo(body, -1, physicsClientId=client)[0]
    weighted = total * np.array(base)
    for j, _ in bullet_links(client, body):
        mass = pybullet.getDynamicsInfo(body, j, physicsClientId=client)[0]
        state = pybullet.getLinkState(body, j, physicsClientId=client)
        weighted += mass * np.array(state[0])
        total += mass
    return weighted / total


@pytest.mark.parametrize("clip", ["humanoid3d_punch", "humanoid3d_backflip", "humanoid3d_kick"])
def test_link_placements_and_com_match_pybullet(humanoid: Robot, bullet, clip: str) -> None:
    """Every link's world position and orientation, and the centre of mass, agree with pybullet's
    (its y-up world turned z-up) on frames spread over the clip."""
    client, body = bullet
    frames = deepmimic.read_clip_frames(deepmimic.clips_directory() / f"{clip}.txt")
    motion = load_clip(clip)
    model, data = humanoid.model, humanoid.data
    worst_position = worst_rotation = worst_com = 0.0
    for k in np.linspace(0, len(frames) - 1, 8).astype(int):
        set_bullet_pose(client, body, frames[k])
        humanoid.compute_kinematics(motion.q[k])
        for j, link in bullet_links(client, body):
            state = pybullet.getLinkState(
                body, j, computeForwardKinematics=True, physicsClientId=client
            )
            placement = data.oMf[model.getFrameId(link, pin.BODY)]
            position = Y_UP_TO_Z_UP @ np.array(state[4])
            rotation = Y_UP_TO_Z_UP @ np.reshape(pybullet.getMatrixFromQuaternion(state[5]), (3, 3))
            worst_position = max(worst_position, np.linalg.norm(position - placement.translation))
            worst_rotation = max(
                worst_rotation, np.linalg.norm(pin.log3(rotation.T @ placement.rotation))
            )
        com = Y_UP_TO_Z_UP @ bullet_com(client, body)
        worst_com = max(worst_com, np.linalg.norm(com - data.com[0]))
    # Measured over every frame of every clip: 2.5e-7 m, 6e-7 rad, 1e-15 m.
    assert worst_position < 1e-5
    assert worst_rotation < 1e-5
    assert worst_com < 1e-5


def test_ball_and_box_links_have_pybullets_masses_and_inertias(humanoid: Robot, bullet) -> None:
    """Like pybullet, the rotational inertias come from the collision shapes (pybullet turns a
    capsule into its bounding box, so only the chest and head balls and the feet are compared)."""
    client, body = bullet
    model = humanoid.model
    for j, link in bullet_links(client, body):
        if link not in ("chest", "neck", "left_ankle", "right_ankle"):  # one link on a joint
            continue
        mass, _, diagonal = pybullet.getDynamicsInfo(body, j, physicsClientId=client)[:3]
        inertia = model.inertias[model.getJointId(link)]
        assert inertia.mass == pytest.approx(mass)
        np.testing.assert_allclose(np.diag(inertia.inertia), diagonal, rtol=1e-6)


def test_the_humanoid_is_z_up_with_aliases_and_a_neutral_posture(humanoid: Robot) -> None:
    assert humanoid.name == "deepmimic_humanoid"
    assert humanoid.has_free_flyer
    assert (humanoid.nq, humanoid.nv) == (43, 34)  # free flyer, 9 spherical joints, 4 revolute
    assert pin.computeTotalMass(humanoid.model) == pytest.approx(45.0, abs=1e-3)
    q = humanoid.check_configuration(humanoid.posture())
    data = humanoid.compute_kinematics(q)
    at = {a: data.oMf[humanoid.frame_id(a)].translation.copy() for a in humanoid.aliases}
    assert set(at) == {
        *("left_hand", "right_hand", "head", "left_foot", "right_foot"),
        *("left_elbow", "right_elbow", "torso", "pelvis"),
        *("left_toe", "left_heel", "right_toe", "right_heel"),
    }
    assert min(at["left_foot"][2], at["right_foot"][2]) == pytest.approx(0.0, abs=1e-12)
    assert at["left_foot"][1] > 0 > at["right_foot"][1]  # x forward, y left, z up
    for side in ("left", "right"):  # the sole's back and front edges, on the ground
        heel, middle, toe = (at[f"{side}_{p}"] for p in ("heel", "foot", "toe"))
        assert heel[0] + 0.05 < middle[0] < toe[0] - 0.05
        assert heel[2] == pytest.approx(middle[2], abs=1e-9) == toe[2]
    assert at["left_hand"][1] > 0 > at["right_hand"][1]
    assert 1.4 < at["head"][2] < 1.7
    assert at["head"][2] > at["torso"][2] > at["pelvis"][2] > at["left_hand"][2] > 0.5
    assert np.allclose(data.oMf[humanoid.frame_id("head")].rotation, np.eye(3))
    assert 0.8 < data.com[0][2] < 1.0


def test_load_humanoid_hands_out_independent_copies() -> None:
    a, b = load_humanoid(), load_humanoid()
    a.model.lowerPositionLimit[7] = -5.0
    a.postures["neutral"][2] = 9.0
    assert b.model.lowerPositionLimit[7] != -5.0
    assert b.postures["neutral"][2] != 9.0


# --- clips --------------------------------------------------------------------------------------
