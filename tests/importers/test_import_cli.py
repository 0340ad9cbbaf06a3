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
