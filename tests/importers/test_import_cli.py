"""The command line reads foreign motion files with --format, --fps and --quaternion."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from taskrec.apps.cli import main
from taskrec.importers.load import export_motion
from taskrec.motion import Motion
from taskrec.robots import load_robot


def test_info_reads_a_retargeted_csv_and_prints_what_it_fixed(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    robot = load_robot("g1")
    q = np.tile(robot.posture(), (20, 1))
    q[:, 3:7] = [0.0, 0.0, np.sin(1.0), np.cos(1.0)]  # turned by 2 rad about z
    motion = Motion(np.arange(20) / 50.0, q, "g1", robot.joint_names)
    path = export_motion(motion, tmp_path / "clip.csv", robot, format="retargeted-csv")
    # A file that states no rate.
    path.write_text("\n".join(path.read_text().splitlines()[1:]) + "\n")
    assert main(["info", str(path)]) == 2
    assert "does not name its robot; pass the robot (--robot)" in capsys.readouterr().err
    assert main(["info", str(path), "--robot", "g1"]) == 2
    assert "states no sample rate; pass fps (--fps)" in capsys.readouterr().err
    assert main(["info", str(path), "--robot", "g1", "--fps", "50", "--quaternion", "wxyz"]) == 0
    out = capsys.readouterr()
    assert "robot g1, 20 samples, 0.38 s, dt 20 ms" in out.out
    warning = out.err.strip().splitlines()
    assert len(warning) == 1 and warning[0].startswith(f"taskrec: warning: {path}: root quat")


def _reaching_bvh(path: Path, frames: int = 60) -> Path:
    """A BVH clip of a hips-spine-arm skeleton whose arm swings 0.5 rad about x and settles
    (an exponential of rate 3 1/s), at 50 fps: a motion of its own skeleton."""
    hierarchy = """HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine
  {
    OFFSET 0 10 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT LeftHand
    {
      OFFSET 30 20 0
      CHANNELS 3 Zrotation Xrotation Yrotation
      End Site
      {
        OFFSET 8 0 0
      }
    }
  }
}
MOTION
"""
    t = np.arange(frames) / 50.0
    swing = 30.0 * (1.0 - np.exp(-3.0 * t))  # degrees
    rows = [f"0 90 0 0 0 0 0 0 0 0 {a:.6f} 0" for a in swing]
    path.write_text(hierarchy + f"Frames: {frames}\nFrame Time: 0.02\n" + "\n".join(rows) + "\n")
    return path


def test_a_result_of_a_bvh_clip_is_replayed_on_the_skeleton_its_motion_file_defines(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """``recognize`` on a BVH file names its robot ``bvh:<stem>``, which no registry holds;
    ``replay`` and ``report`` rebuild that skeleton from the ``--motion`` BVH file, or from a
    ``--robot`` BVH file; ``--robot bvh:<stem>`` alone is refused with the file to pass."""
    clip = _reaching_bvh(tmp_path / "reach.bvh")
    result = tmp_path / "reach.json"
    assert main(["recognize", str(clip), "--json", str(result), "--quiet"]) == 0
    assert '"robot": "bvh:reach"' in result.read_text()
    replayed = tmp_path / "replayed.npz"
    assert main(["replay", str(result), "--motion", str(clip), "--out", str(replayed)]) == 0
    assert replayed.is_file()
    page = tmp_path / "reach.html"
    assert main(["report", str(result), "--motion", str(clip), "--out", str(page), "--quiet"]) == 0
    assert page.is_file()
    capsys.readouterr()
    args = ["replay", str(result), "--motion", str(clip), "--robot", "bvh:reach"]
    assert main([*args, "--out", str(tmp_path / "again.npz")]) == 2
    assert "build it from that file (reach.bvh" in capsys.readouterr().err
    args[-1] = str(tmp_path / "missing.bvh")
    assert main([*args, "--out", str(tmp_path / "again.npz")]) == 2
    assert "BVH file not found" in capsys.readouterr().err
    args[-1] = str(clip)
    assert main([*args, "--out", str(tmp_path / "again.npz")]) == 0
