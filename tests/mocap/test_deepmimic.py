"""DeepMimic clips as motions of the humanoid; bad clips give one-line errors."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

pybullet = pytest.importorskip("pybullet")
ezc3d = pytest.importorskip("ezc3d")

import taskrec  # noqa: E402
from taskrec.errors import MotionError, TaskrecError  # noqa: E402
from taskrec.mocap import (  # noqa: E402
    available_clips,
    deepmimic,
    load_clip,
    load_humanoid,
)
from taskrec.robot import Robot  # noqa: E402


@pytest.fixture(scope="module")
def humanoid() -> Robot:
    return load_humanoid()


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
        ("json", "invalid JSON"),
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


def test_a_saved_clip_loads_back_by_the_robot_name_it_carries(tmp_path: Path) -> None:
    clip = load_clip("humanoid3d_punch")
    path = tmp_path / "punch.npz"
    taskrec.save_motion(clip, path)
    again = taskrec.load_motion(path)  # finds "deepmimic_humanoid" through load_robot
    assert again.robot == "deepmimic_humanoid"
    np.testing.assert_allclose(again.q, clip.q)
    assert "deepmimic_humanoid" in taskrec.available_robots()
