"""Human motion capture: DeepMimic clips on the humanoid model, C3D markers and BVH skeletons."""

from __future__ import annotations

import json
import sys
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

pybullet = pytest.importorskip("pybullet")
ezc3d = pytest.importorskip("ezc3d")

import taskrec  # noqa: E402
from taskrec.errors import MotionError, TaskrecError  # noqa: E402
from taskrec.mocap import (  # noqa: E402
    Y_UP_TO_Z_UP,
    MarkerTrajectories,
    available_clips,
    deepmimic,
    load_clip,
    load_humanoid,
    read_bvh,
    read_c3d,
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
    }
    assert min(at["left_foot"][2], at["right_foot"][2]) == pytest.approx(0.0, abs=1e-12)
    assert at["left_foot"][1] > 0 > at["right_foot"][1]  # x forward, y left, z up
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


def test_available_clips_are_the_humanoid_ones() -> None:
    clips = available_clips()
    assert len(clips) == 15
    assert "humanoid3d_punch" in clips and "humanoid3d_walk" in clips
    assert all(c.startswith("humanoid3d_") for c in clips)  # not laikago_walk


def test_punch_clip_is_a_motion_of_unit_quaternions(humanoid: Robot) -> None:
    motion = load_clip("humanoid3d_punch")
    assert motion.robot == "deepmimic_humanoid"
    assert motion.joint_names == humanoid.joint_names
    assert motion.q.shape == (65, humanoid.nq)
    assert motion.t[0] == 0.0
    assert motion.duration == pytest.approx(64 * 0.0333333015)
    assert motion.dt == pytest.approx(1 / 30, rel=1e-5)
    assert np.isfinite(motion.q).all()
    assert motion.check_robot(humanoid) is motion  # also checks every quaternion's norm
    for jid in range(1, humanoid.model.njoints):
        joint = humanoid.model.joints[jid]
        if joint.nq == 4 or joint.nq == 7:
            quats = motion.q[:, joint.idx_q + joint.nq - 4 : joint.idx_q + joint.nq]
            assert np.allclose(np.linalg.norm(quats, axis=1), 1.0)
            assert (np.sum(quats[1:] * quats[:-1], axis=1) >= 0).all()  # no sign flips
    feet = [
        humanoid.compute_kinematics(q).oMf[humanoid.frame_id("left_foot")].translation[2]
        for q in motion.q[:5]
    ]
    assert min(feet) == pytest.approx(0.0, abs=0.06)  # standing on the z = 0 floor


def test_the_punching_wrist_moves_tens_of_centimetres(humanoid: Robot) -> None:
    motion = load_clip("punch")  # the short name works too
    hand, torso = humanoid.frame_id("right_hand"), humanoid.frame_id("torso")
    relative = []
    for q in motion.q:
        data = humanoid.compute_kinematics(q)
        relative.append(data.oMf[torso].actInv(data.oMf[hand].translation).copy())
    relative = np.array(relative)
    reach = np.linalg.norm(relative - relative[0], axis=1).max()
    assert 0.3 < reach < 1.2  # measured 0.75 m, in the torso's frame


def test_a_clip_by_path_is_the_same_as_by_name() -> None:
    by_name = load_clip("humanoid3d_walk")
    by_path = load_clip(deepmimic.clips_directory() / "humanoid3d_walk.txt")
    assert np.array_equal(by_name.q, by_path.q) and np.array_equal(by_name.t, by_path.t)
    assert by_name.q[-1, 0] - by_name.q[0, 0] > 1.0  # walks forward, along +x


def write_clip(path: Path, frames: list, loop: str = "none") -> Path:
    path.write_text(json.dumps({"Loop": loop, "Frames": frames}))
    return path


def punch_frames(n: int = 3) -> list[list[float]]:
    content = json.loads((deepmimic.clips_directory() / "humanoid3d_punch.txt").read_text())
    return [list(f) for f in content["Frames"][:n]]


def bad_clip(tmp_path: Path, case: str) -> Path:
    """A clip file with one defect."""
    frames = punch_frames()
    path = tmp_path / f"{case}.txt"
    if case == "json":
        path.write_text('{"Frames": [[0.03, 1, 2,]')
    elif case == "no_frames":
        path.write_text('{"Loop": "none"}')
    elif case == "short_frame":
        frames[2] = frames[2][:-1]
        write_clip(path, frames)
    elif case == "not_numbers":
        frames[1][5] = "x"
        write_clip(path, frames)
    elif case == "nan":
        frames[1][20] = float("nan")
        write_clip(path, frames)  # json writes NaN, which Python's json reads back
    elif case == "zero_duration":
        frames[1][0] = 0.0
        write_clip(path, frames)
    elif case == "other_skeleton":
        return deepmimic.clips_directory() / "laikago_walk.txt"
    return path


@pytest.mark.parametrize(
    ("case", "fragment"),
    [
        ("json", "is not valid JSON"),
        ("no_frames", "has no 'Frames' list"),
        ("short_frame", "frame 2 has 43 values, expected 44"),
        ("not_numbers", "frame 1 is not a list of numbers"),
        ("nan", "frame 1 has a non-finite value nan (right_knee)"),
        ("zero_duration", "frame 1 has duration 0 s"),
        ("other_skeleton", "frames of 20 values, which matches no known skeleton"),
    ],
)
def test_bad_clips_raise_one_line_errors(tmp_path: Path, case: str, fragment: str) -> None:
    with pytest.raises(MotionError) as info:
        load_clip(bad_clip(tmp_path, case))
    assert fragment in str(info.value)
    assert "\n" not in str(info.value)


def test_unknown_clip_names_the_known_ones() -> None:
    with pytest.raises(
        MotionError, match=r"unknown DeepMimic clip 'humanoid3d_box' \(known: .*punch"
    ):
        load_clip("humanoid3d_box")
    with pytest.raises(MotionError, match="clip file not found"):
        load_clip("/no/such/clip.txt")


def test_a_missing_pybullet_says_how_to_install_it(monkeypatch) -> None:
    monkeypatch.setitem(sys.modules, "pybullet_data", None)  # makes the import fail
    for call in (available_clips, lambda: load_clip("punch"), load_humanoid):
        with pytest.raises(TaskrecError) as info:
            call()
        assert "pybullet, which is not installed (pip install 'taskrec[mocap]')" in str(info.value)


# --- C3D ----------------------------------------------------------------------------------------


def write_c3d(
    path: Path, labels: list[str], points_mm: np.ndarray, rate: float, units: str
) -> Path:
    """A C3D file written with ezc3d; ``points_mm`` is ``(T, M, 3)`` in the file's unit."""
    c3d = ezc3d.c3d()
    c3d["parameters"]["POINT"]["RATE"]["value"] = [rate]
    c3d["parameters"]["POINT"]["LABELS"]["value"] = tuple(labels)
    c3d.add_parameter("POINT", "UNITS", [units])
    homogeneous = np.ones((4, len(labels), len(points_mm)))
    homogeneous[:3] = np.transpose(points_mm, (2, 1, 0))
    c3d["data"]["points"] = homogeneous
    c3d.write(str(path))
    return path


def test_c3d_markers_in_metres_with_gaps(tmp_path: Path) -> None:
    rng = np.random.default_rng(0)
    points = rng.uniform(-1000, 1000, size=(6, 3, 3))
    points[2, 1] = np.nan  # RWRA not seen at frame 2
    path = write_c3d(tmp_path / "trial.c3d", ["LWRA", "RWRA", "HEAD"], points, 100.0, "mm")
    markers = read_c3d(path)
    assert markers.names == ["LWRA", "RWRA", "HEAD"]
    assert markers.positions.shape == (6, 3, 3)
    np.testing.assert_allclose(markers.times, np.arange(6) / 100.0)
    assert markers.rate == pytest.approx(100.0)
    seen = ~np.isnan(points)
    np.testing.assert_allclose(markers.positions[seen], points[seen] / 1000.0, atol=1e-6)
    assert np.isnan(markers.marker("RWRA")[2]).all()
    picked = read_c3d(path, markers=["HEAD", "LWRA"])
    assert picked.names == ["HEAD", "LWRA"]
    np.testing.assert_array_equal(picked.marker("HEAD"), markers.marker("HEAD"))


def test_c3d_units_are_converted(tmp_path: Path) -> None:
    points = np.full((2, 1, 3), 150.0)
    path = write_c3d(tmp_path / "cm.c3d", ["M"], points, 50.0, "cm")
    np.testing.assert_allclose(read_c3d(path).marker("M"), 1.5, atol=1e-6)
    path = write_c3d(tmp_path / "furlong.c3d", ["M"], points, 50.0, "furlong")
    with pytest.raises(MotionError, match="unknown length unit 'furlong'"):
        read_c3d(path)


def test_c3d_errors(tmp_path: Path, monkeypatch) -> None:
    path = write_c3d(tmp_path / "t.c3d", ["LWRA", "RWRA"], np.zeros((3, 2, 3)), 100.0, "mm")
    with pytest.raises(
        MotionError, match=r"missing marker\(s\) 'LHEE', 'RHEE' \(have: LWRA, RWRA\)"
    ):
        read_c3d(path, markers=["LWRA", "LHEE", "RHEE"])
    junk = tmp_path / "junk.c3d"
    junk.write_bytes(b"not a c3d file" * 20)
    with pytest.raises(MotionError, match="cannot read C3D file"):
        read_c3d(junk)
    with pytest.raises(MotionError, match="C3D file not found"):
        read_c3d(tmp_path / "none.c3d")
    monkeypatch.setitem(sys.modules, "ezc3d", None)
    with pytest.raises(TaskrecError, match=r"needs ezc3d.*pip install 'taskrec\[mocap\]'"):
        read_c3d(path)


# --- BVH ----------------------------------------------------------------------------------------

BVH = """HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine
  {
    OFFSET 0 10 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 20 0
    }
  }
  JOINT LeftLeg
  {
    OFFSET 8 -2 0
    CHANNELS 3 Yrotation Zrotation Xrotation
    End Site
    {
      OFFSET 0 -40 3
    }
  }
}
MOTION
Frames: 3
Frame Time: 0.04
0 90 0 0 0 0 0 0 0 0 0 0
100 90 0 90 0 0 0 0 0 0 0 0
0 90 0 0 0 0 30 -20 45 10 20 -70
"""


def write_bvh(path: Path, text: str = BVH) -> Path:
    path.write_text(text)
    return path


def test_bvh_forward_kinematics(tmp_path: Path) -> None:
    from scipy.spatial.transform import Rotation

    clip = read_bvh(write_bvh(tmp_path / "t.bvh"), units="cm")
    assert clip.joint_names == ["Hips", "Spine", "Spine_end", "LeftLeg", "LeftLeg_end"]
    assert clip.parents == [-1, 0, 1, 0, 3]
    points = clip.joint_positions()
    np.testing.assert_allclose(points.times, [0.0, 0.04, 0.08])
    # Frame 0: offsets only, in metres.
    np.testing.assert_allclose(points.marker("Spine_end")[0], [0.0, 1.2, 0.0])
    np.testing.assert_allclose(points.marker("LeftLeg_end")[0], [0.08, 0.48, 0.03])
    # Frame 1: root moved 1 m along x and turned 90 degrees about z: up becomes -x.
    np.testing.assert_allclose(points.marker("Spine_end")[1], [0.7, 0.9, 0.0], atol=1e-12)
    # Frame 2: rotations compose in the channels' order (intrinsic, as scipy's upper case).
    spine = Rotation.from_euler("ZXY", [30, -20, 45], degrees=True).as_matrix()
    leg = Rotation.from_euler("YZX", [10, 20, -70], degrees=True).as_matrix()
    np.testing.assert_allclose(points.marker("Spine_end")[2], [0, 1.0, 0] + spine @ [0, 0.2, 0])
    np.testing.assert_allclose(
        points.marker("LeftLeg_end")[2], [0.08, 0.88, 0] + leg @ [0, -0.4, 0.03]
    )


def test_bvh_units_and_axes(tmp_path: Path) -> None:
    clip = read_bvh(write_bvh(tmp_path / "t.bvh"), units="m")
    z_up = clip.joint_positions().transformed(Y_UP_TO_Z_UP)
    assert isinstance(z_up, MarkerTrajectories)
    np.testing.assert_allclose(z_up.marker("Spine_end")[0], [0.0, 0.0, 120.0])
    with pytest.raises(MotionError, match="unknown length unit 'parsec'"):
        read_bvh(tmp_path / "t.bvh", units="parsec")


@pytest.mark.parametrize(
    ("change", "fragment"),
    [
        (lambda s: s.replace("0 90 0 0 0 0 30", "0 90 0 0 0 30"), "frame 2 has 11 values"),
        (lambda s: s.replace("Frames: 3", "Frames: 4"), "'Frames: 4' but 3 frame lines"),
        (lambda s: s.replace("Yrotation Zrotation X", "Wrotation Zrotation X"), "unknown channel"),
        (
            lambda s: s.replace("OFFSET 8 -2 0", "OFFSET 8 -2"),
            "line 18: expected a number for the OFFSET of LeftLeg, found 'CHANNELS'",
        ),
        (lambda s: s.replace("MOTION", "MOTON"), "has no MOTION section"),
        (lambda s: s.replace("100 90", "nan 90"), "frame 1 has a non-finite value"),
        (lambda s: s.replace("LeftLeg", "Spine"), "names several joints Spine, Spine_end"),
    ],
)
def test_bad_bvh_files(tmp_path: Path, change, fragment: str) -> None:
    path = write_bvh(tmp_path / "bad.bvh", change(BVH))
    with pytest.raises(MotionError) as info:
        read_bvh(path)
    assert fragment in str(info.value)
    assert "\n" not in str(info.value)


def test_marker_trajectories_check_their_arrays() -> None:
    with pytest.raises(MotionError, match=r"positions must have shape \(2, 1, 3\)"):
        MarkerTrajectories(np.array([0.0, 1.0]), ["a"], np.zeros((2, 2, 3)))
    with pytest.raises(MotionError, match="strictly increasing"):
        MarkerTrajectories(np.array([0.0, 0.0]), ["a"], np.zeros((2, 1, 3)))
    with pytest.raises(MotionError, match="distinct"):
        MarkerTrajectories(np.array([0.0]), ["a", "a"], np.zeros((1, 2, 3)))


def test_a_saved_clip_loads_back_by_the_robot_name_it_carries(tmp_path: Path) -> None:
    clip = load_clip("humanoid3d_punch")
    path = tmp_path / "punch.npz"
    taskrec.save_motion(clip, path)
    again = taskrec.load_motion(path)  # finds "deepmimic_humanoid" through load_robot
    assert again.robot == "deepmimic_humanoid"
    np.testing.assert_allclose(again.q, clip.q)
    assert "deepmimic_humanoid" in taskrec.available_robots()
