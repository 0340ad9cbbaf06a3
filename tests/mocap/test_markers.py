"""C3D marker files and BVH skeletons as named 3-D points over time."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

pybullet = pytest.importorskip("pybullet")
ezc3d = pytest.importorskip("ezc3d")

from taskrec.errors import MotionError, TaskrecError  # noqa: E402
from taskrec.mocap import (  # noqa: E402
    Y_UP_TO_Z_UP,
    MarkerTrajectories,
    read_bvh,
    read_c3d,
)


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
