"""Which capture points are which body part: built-in defaults, mapping files, gaps."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from _captures import Reach, capture

from taskrec.errors import MotionError
from taskrec.human.capture import capture_paths, filled_path, heading
from taskrec.human.point_mapping import PointMapping, load_point_mapping, resolve_mapping
from taskrec.mocap.markers import MarkerTrajectories

SMPL = [
    "pelvis", "left_hip", "right_hip", "spine1", "left_knee", "right_knee", "spine2",
    "left_ankle", "right_ankle", "spine3", "left_foot", "right_foot", "neck", "left_collar",
    "right_collar", "head", "left_shoulder", "right_shoulder", "left_elbow", "right_elbow",
    "left_wrist", "right_wrist", "left_hand", "right_hand",
]  # fmt: skip


def test_the_defaults_know_plug_in_gait_smpl_and_bvh_names() -> None:
    _, markers, _ = capture([])
    found = resolve_mapping(PointMapping(), markers, "trial.c3d")
    assert found["right_hand"] == ("RWRA", "RWRB") and found["left_foot"] == ("LTOE", "LHEE")
    assert found["pelvis"] == ("LASI", "RASI", "LPSI", "RPSI")
    assert found["pelvis_left"] == ("LASI", "LPSI") and found["head"][0] == "LFHD"
    smpl = resolve_mapping(PointMapping(), SMPL, "smpl.npz")
    assert smpl["right_hand"] == ("right_wrist",) and smpl["left_foot"] == ("left_ankle",)
    assert smpl["pelvis_right"] == ("right_hip",) and smpl["left_shoulder"] == ("left_shoulder",)
    bvh = ["mixamorig:Hips", "mixamorig:LeftHand", "mixamorig:RightHand", "mixamorig:Head"]
    found = resolve_mapping(PointMapping(), [*bvh, "mixamorig:LeftUpLeg", "RightUpLeg"], "a.bvh")
    assert found["pelvis"] == ("mixamorig:Hips",) and found["right_hand"] == (
        "mixamorig:RightHand",
    )
    assert found["pelvis_right"] == ("RightUpLeg",) and "right_foot" not in found


def test_a_capture_without_a_hand_is_refused_naming_the_file() -> None:
    with pytest.raises(MotionError, match=r"^walk.csv: no hand among its points \(LASI, RASI\)"):
        resolve_mapping(PointMapping(), ["LASI", "RASI"], "walk.csv")


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("- RWRA\n- LWRA\n", "must be a mapping of role: point(s), got list"),
        ("", "must be a mapping of role: point(s), got empty"),
        ("right_hand: RWRA\nwrist: LWRA\n", "unknown field 'wrist'"),
        ("right_hand: 3\n", "field 'right_hand' must be a point name or a list of names"),
        ("right_hand: []\n", "field 'right_hand' must be a point name or a list of names"),
        ("up: x\n", "field 'up' must be 'y' or 'z'"),
        ("max_gap: -1\n", "field 'max_gap' must be a time >= 0"),
        ("right_hand: [RWRA\n", "cannot read mapping file"),
    ],
)
def test_a_malformed_mapping_file_is_one_line_naming_the_file_and_field(
    tmp_path: Path, content: str, message: str
) -> None:
    path = tmp_path / "markers.yaml"
    path.write_text(content)
    with pytest.raises(MotionError) as info:
        load_point_mapping(path)
    assert message in str(info.value) and str(path) in str(info.value)
    assert "\n" not in str(info.value)


def test_a_mapping_file_averages_lists_and_leaves_out_nulls(tmp_path: Path) -> None:
    path = tmp_path / "markers.yaml"
    path.write_text("right_hand: [RWRA, RWRB]\nleft_hand: LWRA\nhead: null\nunits: mm\n")
    mapping = load_point_mapping(path)
    assert mapping.units == "mm" and mapping.source == str(path)
    found = resolve_mapping(mapping, capture([])[1], "trial")
    assert found["left_hand"] == ("LWRA",) and "head" not in found
    t, names, positions = capture([Reach("right", 0.5, 0.5, (0.2, 0.0, 0.0))], noise=0.0)
    paths = capture_paths(MarkerTrajectories(t, names, positions), mapping)
    a, b = names.index("RWRA"), names.index("RWRB")
    pelvis = positions[:, [names.index(n) for n in ("LASI", "RASI", "LPSI", "RPSI")]].mean(axis=1)
    expected = 0.5 * (positions[:, a] + positions[:, b]) - pelvis  # facing +x: no turn
    np.testing.assert_allclose(paths.hands["right_hand"], expected, atol=1e-12)


def test_short_gaps_are_filled_and_long_ones_refused_naming_the_point() -> None:
    t = np.arange(0.0, 1.0, 0.01)
    path = np.column_stack([np.sin(t), t**2, 0 * t + 1.0])
    gappy = path.copy()
    gappy[40:45] = np.nan  # 0.05 s
    gappy[:3] = np.nan  # before the first sample seen: held
    filled, count = filled_path(t, gappy, 0.1, "trial: point 'RWRA' (right_hand)")
    assert count == 8
    np.testing.assert_allclose(filled[40:45], path[40:45], atol=1e-6)
    np.testing.assert_array_equal(filled[:3], np.tile(path[3], (3, 1)))
    gappy[60:80] = np.nan  # 0.2 s
    with pytest.raises(
        MotionError,
        match=r"trial: point 'RWRA' \(right_hand\) is missing for 0.200 s from t = 0.600",
    ):
        filled_path(t, gappy, 0.1, "trial: point 'RWRA' (right_hand)")
    with pytest.raises(MotionError, match="is never seen"):
        filled_path(t, np.full((100, 3), np.nan), 0.1, "trial: point 'X' (head)")


def test_a_long_gap_in_a_capture_names_its_marker_and_role() -> None:
    t, names, positions = capture([])
    positions[100:150, names.index("RWRB")] = np.nan  # 0.5 s at 100 Hz
    points = MarkerTrajectories(t, names, positions)
    with pytest.raises(MotionError, match=r"^trial.c3d: point 'RWRB' \(right_hand\) is missing"):
        capture_paths(points, name="trial.c3d")
    # A longer max_gap fills it.
    paths = capture_paths(points, PointMapping(max_gap=0.6), "trial.c3d")
    assert paths.filled == {"RWRB": 50} and np.isfinite(paths.hands["right_hand"]).all()


def test_the_heading_frame_removes_the_pelvis_position_and_yaw() -> None:
    """A body turning about the vertical while its wrist stays put on the body: in the heading
    frame the wrist does not move."""
    t = np.linspace(0.0, 2.0, 201)
    yaw = 0.8 * t
    turn = np.stack(
        [np.column_stack([np.cos(yaw), -np.sin(yaw), 0 * t]),
         np.column_stack([np.sin(yaw), np.cos(yaw), 0 * t]),
         np.column_stack([0 * t, 0 * t, 1 + 0 * t])], axis=1
    )  # fmt: skip
    pelvis = np.column_stack([0.5 * t, 0.2 * t, 0 * t + 1.0])
    body = {"pelvis": (0, 0, 0), "LASI": (0, 0.12, 0), "RASI": (0, -0.12, 0),
            "RWRA": (0.3, -0.2, 0.1), "RWRB": (0.3, -0.2, 0.1)}  # fmt: skip
    names = list(body)
    positions = np.stack([pelvis + turn @ np.array(body[n]) for n in names], axis=1)
    np.testing.assert_allclose(heading(positions[:, 1], positions[:, 2], "x"), yaw, atol=1e-12)
    mapping = PointMapping({"pelvis_left": ("LASI",), "pelvis_right": ("RASI",)})
    paths = capture_paths(MarkerTrajectories(t, names, positions), mapping)
    assert paths.frame == "pelvis_heading"
    np.testing.assert_allclose(
        paths.hands["right_hand"], np.tile([0.3, -0.2, 0.1], (201, 1)), atol=1e-12
    )
