"""Point trajectories in CSV and npz files, and one reader for every capture format."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from taskrec.errors import MotionError
from taskrec.mocap.markers import Y_UP_TO_Z_UP
from taskrec.mocap.point_files import point_format, read_point_csv, read_point_npz, read_points

BVH = """HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 3 Xposition Yposition Zposition
  JOINT RightHand
  {
    OFFSET 10 50 20
    CHANNELS 3 Xposition Yposition Zposition
    End Site
    {
      OFFSET 0 5 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.5
0 100 0 0 0 0
0 100 0 0 30 0
"""


def test_a_point_csv_reads_names_units_and_gaps(tmp_path: Path) -> None:
    path = tmp_path / "points.csv"
    path.write_text(
        "# a comment\nt,RWRA_x,RWRA_y,RWRA_z,head_Z,head_X,head_Y\n"
        "0.0,1,2,3,30,10,20\n0.1,,2,3,31,11,21\n0.2,4,5,6,nan,12,22\n"
    )
    points = read_point_csv(path, units="mm")
    assert points.names == ["RWRA", "head"] and len(points) == 3
    np.testing.assert_allclose(points.times, [0.0, 0.1, 0.2])
    np.testing.assert_allclose(points.marker("head")[0], [0.010, 0.020, 0.030])
    assert np.isnan(points.marker("RWRA")[1, 0]) and np.isnan(points.marker("head")[2, 2])
    np.testing.assert_allclose(points.marker("RWRA")[2], [0.004, 0.005, 0.006])


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("time_s,a_x,a_y,a_z\n0,1,2,3\n", "the first column must be 't'"),
        ("t,a_x,a_y\n0,1,2\n", "point 'a' has no _z column"),
        ("t,a_x,a_y,a_z,a_x\n0,1,2,3,4\n", "column 'a_x' appears twice"),
        ("t,a_u,a_y,a_z\n0,1,2,3\n", "column 'a_u' is not <name>_x, _y or _z"),
        ("t,a_x,a_y,a_z\n0,1,2\n", "line 2: 3 values, the header has 4"),
        ("t,a_x,a_y,a_z\n0,1,two,3\n", "line 2: a value is not a number"),
        ("t,a_x,a_y,a_z\n0,1,2,3\n0,1,2,3\n", "times must be finite and strictly increasing"),
        ("t,a_x,a_y,a_z\n", "has no samples"),
    ],
)
def test_a_malformed_point_csv_is_one_line_naming_the_file(
    tmp_path: Path, text: str, message: str
) -> None:
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(MotionError) as info:
        read_point_csv(path)
    assert message in str(info.value) and str(path) in str(info.value)
    assert "\n" not in str(info.value)


def test_point_npz_in_both_layouts(tmp_path: Path) -> None:
    positions = np.arange(24, dtype=float).reshape(4, 2, 3)
    np.savez(tmp_path / "a.npz", t=np.arange(4) * 0.01, names=np.array(["p", "q"]),
             positions=positions)  # fmt: skip
    a = read_point_npz(tmp_path / "a.npz", units="cm")
    assert a.names == ["p", "q"]
    np.testing.assert_allclose(a.positions, positions / 100)
    np.savez(tmp_path / "b.npz", fps=np.array(50.0), p=positions[:, 0], q=positions[:, 1])
    b = read_point_npz(tmp_path / "b.npz")
    np.testing.assert_allclose(b.times, np.arange(4) / 50.0)
    np.testing.assert_allclose(b.marker("q"), positions[:, 1])
    np.savez(tmp_path / "c.npz", p=positions[:, 0])
    with pytest.raises(MotionError, match=r"neither 't' .* nor a scalar 'fps'"):
        read_point_npz(tmp_path / "c.npz")
    np.savez(tmp_path / "d.npz", fps=np.array(50.0), p=positions)
    with pytest.raises(MotionError, match=r"array 'p' is not \(T, 3\), got \(4, 2, 3\)"):
        read_point_npz(tmp_path / "d.npz")


def test_read_points_chooses_the_format_by_extension_and_turns_y_up_files(
    tmp_path: Path,
) -> None:
    path = tmp_path / "hand.bvh"
    path.write_text(BVH)
    points = read_points(path)  # centimetres, y up
    np.testing.assert_allclose(points.marker("RightHand"), [[0.1, -0.2, 1.5], [0.1, -0.2, 1.8]])
    same = read_points(path, up="z")
    np.testing.assert_allclose(same.transformed(Y_UP_TO_Z_UP).positions, points.positions)
    assert point_format("walk.C3D") == ".c3d" and point_format("humanoid3d_punch") is None
    with pytest.raises(MotionError, match="not a point capture"):
        read_points(tmp_path / "clip.txt")
    with pytest.raises(MotionError, match="'up' must be 'y' or 'z'"):
        read_points(path, up="x")


def test_c3d_files_keep_their_own_units(tmp_path: Path) -> None:
    ezc3d = pytest.importorskip("ezc3d")
    c3d = ezc3d.c3d()
    c3d["parameters"]["POINT"]["RATE"]["value"] = [100.0]
    c3d["parameters"]["POINT"]["LABELS"]["value"] = ("RWRA",)
    c3d.add_parameter("POINT", "UNITS", ["mm"])
    c3d["data"]["points"] = np.ones((4, 1, 3)) * np.array([1000.0, 0, 0, 1])[:, None, None]
    path = tmp_path / "t.c3d"
    c3d.write(str(path))
    np.testing.assert_allclose(read_points(path).marker("RWRA")[:, 0], 1.0, atol=1e-6)
    with pytest.raises(MotionError, match="'units' is not used for C3D files"):
        read_points(path, units="cm")
