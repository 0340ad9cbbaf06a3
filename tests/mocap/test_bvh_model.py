"""A BVH skeleton as a robot: its forward kinematics is the clip's, its aliases the usual."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from taskrec.errors import MotionError
from taskrec.mocap.bvh_model import load_bvh_motion
from taskrec.mocap.markers import Y_UP_TO_Z_UP, read_bvh

BVH = """HIERARCHY
ROOT mixamorig:Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT mixamorig:Spine
  {
    OFFSET 0 10 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT mixamorig:LeftHand
    {
      OFFSET 30 20 0
      CHANNELS 3 Xrotation Yrotation Zrotation
      End Site
      {
        OFFSET 8 0 0
      }
    }
    JOINT mixamorig:Head
    {
      OFFSET 0 25 0
      CHANNELS 3 Zrotation Xrotation Yrotation
    }
  }
  JOINT mixamorig:LeftFoot
  {
    OFFSET 8 -80 3
    CHANNELS 3 Yrotation Zrotation Xrotation
  }
}
MOTION
Frames: 4
Frame Time: 0.04
0 90 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0
100 90 5 90 10 0 10 20 30 -40 0 60 0 5 0 10 0 0
3 91 0 -30 20 45 0 -10 0 90 45 -90 15 0 -15 0 0 20
6 92 -4 179 -80 20 5 5 5 -5 -5 -5 0 0 0 -30 60 -90
"""


@pytest.fixture
def bvh(tmp_path: Path) -> Path:
    path = tmp_path / "clip.bvh"
    path.write_text(BVH)
    return path


def test_the_model_reproduces_the_clips_joint_positions_turned_z_up(bvh: Path) -> None:
    robot, motion = load_bvh_motion(bvh)
    expected = read_bvh(bvh).joint_positions()  # y-up, metres
    data = robot.model.createData()
    for k, q in enumerate(motion.q):
        pin.framesForwardKinematics(robot.model, data, q)
        for i, name in enumerate(expected.names):
            world = data.oMf[robot.model.getFrameId(name)].translation
            np.testing.assert_allclose(world, Y_UP_TO_Z_UP @ expected.positions[k, i], atol=1e-12)
    assert robot.name == "bvh:clip" and motion.robot == robot.name
    np.testing.assert_allclose(np.diff(motion.t), 0.04)


def test_the_usual_aliases_are_found_and_the_bones_carry_the_mass(bvh: Path) -> None:
    robot, _ = load_bvh_motion(bvh)
    assert robot.aliases == {
        "pelvis": "mixamorig:Hips",
        "torso": "mixamorig:Spine",
        "head": "mixamorig:Head",
        "left_hand": "mixamorig:LeftHand",
        "left_foot": "mixamorig:LeftFoot",
    }
    assert pin.computeTotalMass(robot.model) == pytest.approx(70.0, rel=1e-4)
    q = robot.posture()
    data = robot.compute_kinematics(q)
    head = data.oMf[robot.frame_id("head")].translation
    foot = data.oMf[robot.frame_id("left_foot")].translation
    assert head[2] > 0 > foot[2]  # z up


def test_a_joint_that_translates_is_refused(bvh: Path, tmp_path: Path) -> None:
    path = tmp_path / "bad.bvh"
    path.write_text(
        BVH.replace(
            "CHANNELS 3 Zrotation Xrotation Yrotation\n    JOINT mixamorig:Left",
            "CHANNELS 3 Xposition Yposition Zposition\n    JOINT mixamorig:Left",
        )
    )
    with pytest.raises(MotionError, match="'mixamorig:Spine' has position channels"):
        load_bvh_motion(path)


def test_info_and_load_motion_read_a_bvh_as_its_own_robot(bvh: Path, capsys) -> None:
    from taskrec.apps.cli import main
    from taskrec.importers.load import import_motion

    imported = import_motion(bvh)
    assert imported.format == "bvh" and imported.robot is not None
    assert imported.motion.q.shape == (4, imported.robot.nq)
    assert main(["info", str(bvh)]) == 0
    assert "robot bvh:clip, 4 samples, 0.12 s, dt 40 ms, nq 23" in capsys.readouterr().out
    with pytest.raises(MotionError, match="its own skeleton, not 'talos'"):
        from taskrec.robots import load_robot

        import_motion(bvh, load_robot("talos"))


def test_the_skeleton_robot_of_a_bvh_file_is_the_one_its_motions_are_of(bvh: Path) -> None:
    """``skeleton_robot`` gives the robot a BVH file's motions are of (same name and joints);
    ``load_robot`` on that name or on the file points to it in one line."""
    from taskrec.errors import RobotError
    from taskrec.mocap.bvh_model import skeleton_robot
    from taskrec.robots import load_robot

    robot, motion = load_bvh_motion(bvh)
    loaded = skeleton_robot(bvh)
    assert loaded.name == robot.name == motion.robot == "bvh:clip"
    assert loaded.joint_names == robot.joint_names
    for name in ("bvh:clip", str(bvh)):
        with pytest.raises(RobotError, match=r"build it from that file \(clip.bvh"):
            load_robot(name)
